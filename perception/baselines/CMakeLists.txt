# Baseline trackers for the evaluation (thesis Table 3.4): a Nummiaro colour
# particle filter on the tracking component's colour model, and OpenCV's
# CamShift, CSRT and KCF, all behind one interface.
add_library(rapport_baselines src/baseline_tracker.cpp src/nummiaro_tracker.cpp src/camshift_tracker.cpp
  src/opencv_trackers.cpp)
target_include_directories(rapport_baselines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_baselines PUBLIC rapport_tracking opencv_core
  PRIVATE opencv_imgproc opencv_video opencv_tracking)
rapport_target_warnings(rapport_baselines)
