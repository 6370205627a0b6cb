# The baseline trackers (Nummiaro PF, CamShift, CSRT, KCF) on a synthetic walk.
add_executable(test_baselines test_baselines.cpp)
target_link_libraries(test_baselines PRIVATE rapport_baselines rapport_synthetic rapport_alloc_hook GTest::gtest_main)
rapport_target_warnings(test_baselines)
gtest_discover_tests(test_baselines PROPERTIES LABELS "perception")
