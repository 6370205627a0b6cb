# The robot link's framing and messages (pure functions, fast; the fuzz-style
# decoder test included, so ASan sees it too).
add_executable(test_link_protocol test_link_protocol.cpp)
target_link_libraries(test_link_protocol PRIVATE rapport_link_protocol GTest::gtest_main)
rapport_target_warnings(test_link_protocol)
gtest_discover_tests(test_link_protocol PROPERTIES LABELS link)

# The serial link on a pty through the daemon's link table and LinkThread:
# two threads, so part of the TSan run; RUN_SERIAL, since it checks rates.
add_executable(test_link_serial test_link_serial.cpp)
target_include_directories(test_link_serial PRIVATE ${CMAKE_SOURCE_DIR}/daemon/src)
target_link_libraries(test_link_serial PRIVATE rapport_daemon_core rapport_link_serial rapport_alloc_hook
  GTest::gtest_main Threads::Threads)
rapport_target_warnings(test_link_serial)
gtest_discover_tests(test_link_serial PROPERTIES LABELS concurrency TIMEOUT 120 RUN_SERIAL TRUE)

# rapportd with the serial link on a pty: the real binary, the real line
# (the controller's MOTION in a file of its own).
add_executable(test_link_rapportd test_link_rapportd.cpp test_link_rapportd_motion.cpp)
target_link_libraries(test_link_rapportd PRIVATE rapport_test_harness GTest::gtest_main)
target_compile_definitions(test_link_rapportd PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RAPPORTD_BIN="$<TARGET_FILE:rapportd>")
add_dependencies(test_link_rapportd rapportd)
rapport_target_warnings(test_link_rapportd)
gtest_discover_tests(test_link_rapportd PROPERTIES LABELS daemon TIMEOUT 120 RUN_SERIAL TRUE)

# The SocketCAN link over a socket pair of can_frame records, through the
# daemon's link table and LinkThread (two threads: part of the TSan run).
add_executable(test_link_can test_link_can.cpp)
target_include_directories(test_link_can PRIVATE ${CMAKE_SOURCE_DIR}/daemon/src)
target_link_libraries(test_link_can PRIVATE rapport_daemon_core rapport_link_can rapport_alloc_hook
  GTest::gtest_main Threads::Threads)
rapport_target_warnings(test_link_can)
gtest_discover_tests(test_link_can PROPERTIES LABELS concurrency TIMEOUT 120 RUN_SERIAL TRUE)

# config/rapport.dbc against the C++ layout, and the frames the link writes
# decoded by the npm package candied from the DBC alone. npm installs it
# into the build tree once; without node/npm the test fails unless
# RAPPORT_ALLOW_SKIP_NPM is set.
add_executable(test_link_can_dbc test_link_can_dbc.cpp)
target_link_libraries(test_link_can_dbc PRIVATE rapport_link_can nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_link_can_dbc PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RAPPORT_NPM_PREFIX="${CMAKE_BINARY_DIR}/npm")
rapport_target_warnings(test_link_can_dbc)
# GCC 12 false positive inside libstdc++ <regex> (the test's DBC reader) in sanitizer builds.
target_compile_options(test_link_can_dbc PRIVATE -Wno-maybe-uninitialized)
gtest_discover_tests(test_link_can_dbc PROPERTIES LABELS link TIMEOUT 300)

# libFuzzer pass over the link's receive side (see fuzz/run_fuzz.sh).
set(RAPPORT_LINK_FUZZ_SECONDS 30 CACHE STRING "Seconds the CTest fuzz pass of the link decoder runs")
rapport_fuzz_test(link.fuzz_link ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${RAPPORT_LINK_FUZZ_SECONDS} 600)
