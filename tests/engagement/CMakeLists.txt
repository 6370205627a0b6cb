# Engagement (perception/engagement): the level's transitions and hysteresis.
add_executable(test_engagement test_engagement.cpp)
target_link_libraries(test_engagement PRIVATE rapport_engagement rapport_alloc_hook GTest::gtest_main)
rapport_target_warnings(test_engagement)
gtest_discover_tests(test_engagement PROPERTIES LABELS "perception")
