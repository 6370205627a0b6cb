%YAML:1.0
---
# rapportd stereo calibration (OpenCV FileStorage YAML), read by
# hal::StereoCalibration::read_yaml. This default describes an ideal,
# already rectified Bumblebee-like pair at 320x240: replace it with the
# result of calibrating your camera (rapport-calibrate(1) writes this file).
# Distances in metres, the rest in pixels.
# For an unrectified pair add K_left, D_left, K_right, D_right, R and T.
image_width: 320
image_height: 240
fx: 400.
fy: 400.
cx: 159.5
cy: 119.5
baseline_m: 0.12
