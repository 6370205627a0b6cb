# Colour models of the trackers: HSV bin image, ellipse histograms, Bhattacharyya.
add_executable(test_tracking test_quantiser.cpp test_colour_histogram.cpp test_flpf.cpp test_people_tracker.cpp test_condensation.cpp
  test_silhouette_head.cpp)
target_link_libraries(test_tracking PRIVATE rapport_tracking rapport_synthetic rapport_alloc_hook
  opencv_imgproc GTest::gtest_main)
# test_silhouette_head tests an internal of perception/tracking.
target_include_directories(test_tracking PRIVATE ${CMAKE_SOURCE_DIR}/perception/tracking/src)
target_compile_definitions(test_tracking PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(test_tracking)
gtest_discover_tests(test_tracking PROPERTIES LABELS "perception")
