# rapport-calibrate on the synthetic world's chessboard (board.toml), and the
# tool itself on a recording of it.
include(GoogleTest)
add_executable(test_calibrate test_calibrate.cpp)
target_link_libraries(test_calibrate PRIVATE rapport_calibration rapport_synthetic nlohmann_json::nlohmann_json
  GTest::gtest_main)
target_compile_definitions(test_calibrate PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RAPPORT_CALIBRATE_BIN="$<TARGET_FILE:rapport-calibrate>" RAPPORT_SYNTH_BIN="$<TARGET_FILE:rapport-synth>")
add_dependencies(test_calibrate rapport-calibrate rapport-synth)
rapport_target_warnings(test_calibrate)
gtest_discover_tests(test_calibrate PROPERTIES LABELS calibrate TIMEOUT 300)
