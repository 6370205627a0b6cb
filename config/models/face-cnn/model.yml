%YAML:1.0
---
task: "face"
method: "cnn"
crop:
   width: 40
   height: 40
   scale_x: 1.18099999
   scale_y: 0.95599997
   shift_y: -0.0810000002
   normalisation: "standardise"
angle_scale: 10
outputs: "smile_not smile_yes yaw pitch pose_a pose_b pose_c"
manifest:
   data: "genki:../shared/data/faces/genki4k, cut by: rapport-train crops ../shared/data/faces/genki4k --out crops --crop 40x40 --scale-x 1.181 --scale-y 0.956 --shift-y -0.081 --normalisation standardise --context 1.5"
   command: "train_cnn.py crops --out config/models/face-cnn"
   citation: "http://mplab.ucsd.edu, The MPLab GENKI-4K Dataset."
   seed: 20240601
   folds: 5
   samples: 3200
   epochs: 40
   cv_smile_accuracy: 0.893125
   cv_yaw_mae_deg: 4.71442556
   cv_pitch_mae_deg: 4.38481712
   cv_pose_accuracy: 0.713125
