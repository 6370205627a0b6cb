# The score systems (perception/scores): the formulas around the rule bases.
add_executable(test_scores test_score_systems.cpp test_activity.cpp)
target_link_libraries(test_scores PRIVATE rapport_scores rapport_builtin_rules rapport_alloc_hook GTest::gtest_main)
target_compile_definitions(test_scores PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(test_scores)
gtest_discover_tests(test_scores PROPERTIES LABELS "perception")
