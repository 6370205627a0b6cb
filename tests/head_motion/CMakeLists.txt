# The head nod/shake cue (perception/head_motion): Eq. 4.3-4.5 on synthetic
# textures, the cue's life cycle, HeadMotion.fcl's degrees.
add_executable(test_head_motion test_head_motion.cpp)
target_link_libraries(test_head_motion PRIVATE rapport_head_motion rapport_builtin_rules rapport_alloc_hook
  opencv_imgproc GTest::gtest_main)
rapport_target_warnings(test_head_motion)
gtest_discover_tests(test_head_motion PROPERTIES LABELS "perception")
