%YAML:1.0
---
task: smile
method: pca_svm
crop:
   width: 40
   height: 48
   scale: 1.
   normalisation: equalise
components: 50
angles: 0
manifest:
   data: "genki:../shared/data/faces/genki4k"
   command: "rapport-train smile ../shared/data/faces/genki4k --out config/models/smile --components 50 --C 4,16 --gamma 1,2"
   citation: "http://mplab.ucsd.edu, The MPLab GENKI-4K Dataset."
   seed: 1
   folds: 5
   samples: 3200
   C: 16.
   gamma: 4.0000000000000001e-02
   cv_accuracy: 8.3875000000000000e-01
