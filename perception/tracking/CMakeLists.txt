# Colour models of the trackers (thesis Sec. 2.2.2, 3.2.1): the per-frame HSV
# bin image, ellipse histograms with occlusion/foreground masks, Bhattacharyya
# and the model update; the FLPF, the probabilistic (Condensation) tracker,
# and the people tracker's life cycle.
add_library(rapport_tracking
  src/hsv_quantiser.cpp
  src/colour_histogram.cpp
  src/flpf.cpp
  src/flpf_rule_bases.cpp
  src/silhouette_head.cpp
  src/condensation.cpp
  src/condensation_cues.cpp
  src/people_tracker.cpp)
target_include_directories(rapport_tracking PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_tracking PUBLIC rapport_people rapport_detection opencv_core opencv_imgproc)
rapport_target_warnings(rapport_tracking)
