# rapport-eval, end to end: detect and track.
if(TARGET rapport-eval)
  add_executable(test_eval test_eval_detect.cpp test_eval_track.cpp)
  target_link_libraries(test_eval PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(test_eval PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    RAPPORT_EVAL="$<TARGET_FILE:rapport-eval>")
  add_dependencies(test_eval rapport-eval)
  rapport_target_warnings(test_eval)
  gtest_discover_tests(test_eval DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "perception" TIMEOUT 900)
endif()

# The tracking scores on hand-made sequences (no rendering, no ../shared).
if(TARGET rapport_eval_core)
  add_executable(test_track_metrics test_track_metrics.cpp)
  target_link_libraries(test_track_metrics PRIVATE rapport_eval_core GTest::gtest_main)
  rapport_target_warnings(test_track_metrics)
  gtest_discover_tests(test_track_metrics PROPERTIES LABELS "perception")
endif()
