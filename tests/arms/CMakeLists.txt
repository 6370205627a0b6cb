# The arms cue (perception/arms): regions, the moving test, the cue itself.
add_executable(test_arms test_arms.cpp)
target_link_libraries(test_arms PRIVATE rapport_arms rapport_people rapport_builtin_rules rapport_alloc_hook
  opencv_imgproc GTest::gtest_main)
rapport_target_warnings(test_arms)
gtest_discover_tests(test_arms PROPERTIES LABELS "perception")
