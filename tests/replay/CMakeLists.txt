# Recording format and replay source.
include(GoogleTest)
find_package(ZLIB REQUIRED)  # the huge-header test writes a PNG chunk CRC
add_executable(rapport_replay_tests recording_test.cpp replay_test.cpp replay_fuzz_test.cpp)
target_link_libraries(rapport_replay_tests PRIVATE rapport_replay rapport_recording
  opencv_imgcodecs nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads ZLIB::ZLIB)
rapport_target_warnings(rapport_replay_tests)
gtest_discover_tests(rapport_replay_tests DISCOVERY_TIMEOUT 30 PROPERTIES LABELS replay)
