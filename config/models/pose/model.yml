%YAML:1.0
---
task: pose
method: pca_svm
crop:
   width: 40
   height: 48
   scale: 1.
   normalisation: equalise
components: 50
angles: 1
manifest:
   data: "genki:../shared/data/faces/genki4k"
   command: "rapport-train pose ../shared/data/faces/genki4k --out config/models/pose --C 1,4,16 --gamma 0.5,1,2 --epsilon 3"
   citation: "http://mplab.ucsd.edu, The MPLab GENKI-4K Dataset."
   seed: 1
   folds: 5
   samples: 3200
   C: 1.
   gamma: 2.0000000000000000e-02
   cv_accuracy: 6.1593749999999992e-01
   yaw_C: 16.
   yaw_gamma: 1.0000000000000000e-02
   pitch_C: 4.
   pitch_gamma: 2.0000000000000000e-02
   cv_yaw_mae_deg: 6.0356294840129197e+00
   cv_pitch_mae_deg: 4.7193968359948943e+00
