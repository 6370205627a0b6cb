# Projection of a person, occlusion map, FST1/FST2 and the detection stage.
add_executable(test_people test_projection.cpp test_occlusion_map.cpp test_person_tests.cpp)
target_link_libraries(test_people PRIVATE rapport_people rapport_synthetic rapport_alloc_hook opencv_imgcodecs GTest::gtest_main)
target_compile_definitions(test_people PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(test_people)
gtest_discover_tests(test_people PROPERTIES LABELS "perception")

# Detection while the robot turns (the near field; PeopleDetector::set_moving).
add_executable(test_moving_detector test_moving_detector.cpp)
target_link_libraries(test_moving_detector PRIVATE rapport_detection rapport_synthetic GTest::gtest_main)
target_compile_definitions(test_moving_detector PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(test_moving_detector)
gtest_discover_tests(test_moving_detector PROPERTIES LABELS "perception")
