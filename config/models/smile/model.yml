%YAML:1.0
---
task: smile
method: pca_svm
crop:
   width: 40
   height: 48
   scale: 1.
   normalisation: equalise
components: 100
angles: 0
manifest:
   data: "genki:../shared/data/faces/genki4k"
   command: "rapport-train smile ../shared/data/faces/genki4k --out config/models/smile --C 1,4,16,64 --gamma 0.25,0.5,1,2"
   citation: "http://mplab.ucsd.edu, The MPLab GENKI-4K Dataset."
   seed: 1
   folds: 5
   samples: 3200
   C: 4.
   gamma: 2.0000000000000000e-02
   cv_accuracy: 8.4750000000000003e-01
