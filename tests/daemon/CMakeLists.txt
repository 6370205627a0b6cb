add_library(rapport_test_harness STATIC harness.cpp)
target_include_directories(rapport_test_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rapport_test_harness PUBLIC nlohmann_json::nlohmann_json)
rapport_target_warnings(rapport_test_harness)

add_executable(test_daemon_config test_config.cpp test_config_integers.cpp)
target_link_libraries(test_daemon_config PRIVATE rapport_daemon_core rapport_synthetic rapport_replay rapport_link_serial
  tomlplusplus::tomlplusplus
  GTest::gtest_main)
target_compile_definitions(test_daemon_config PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(test_daemon_config)
gtest_discover_tests(test_daemon_config)

add_executable(test_rapportd test_rapportd.cpp)
target_link_libraries(test_rapportd PRIVATE rapport_test_harness GTest::gtest_main)
target_compile_definitions(test_rapportd PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RAPPORTD_BIN="$<TARGET_FILE:rapportd>")
add_dependencies(test_rapportd rapportd)
rapport_target_warnings(test_rapportd)
# Multi-threaded daemon under real signals and sockets: part of the TSan run.
# RUN_SERIAL: they check real-time behaviour (frame rate, watchdog timing), which
# other tests loading both cores would disturb.
gtest_discover_tests(test_rapportd PROPERTIES LABELS concurrency TIMEOUT 120 RUN_SERIAL TRUE)

# The Cues stage with test tables (in-process pipeline, real threads).
add_executable(test_cues_stage test_cues_stage.cpp)
target_link_libraries(test_cues_stage PRIVATE rapport_daemon_core rapport_synthetic rapport_alloc_hook GTest::gtest_main)
target_compile_definitions(test_cues_stage PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(test_cues_stage)
gtest_discover_tests(test_cues_stage PROPERTIES LABELS "daemon" TIMEOUT 300 RUN_SERIAL TRUE)

# LinkThread: the pipeline's side never waits on the link. Two threads, so
# part of the TSan run.
add_executable(test_link_thread test_link_thread.cpp)
target_include_directories(test_link_thread PRIVATE ${CMAKE_SOURCE_DIR}/daemon/src)
target_link_libraries(test_link_thread PRIVATE rapport_daemon_core rapport_alloc_hook GTest::gtest_main Threads::Threads)
rapport_target_warnings(test_link_thread)
gtest_discover_tests(test_link_thread PROPERTIES LABELS concurrency TIMEOUT 120)

# The robot's motion from ?MOTION and from the link's MOTION (pure functions).
add_executable(test_motion_request test_motion_request.cpp)
target_include_directories(test_motion_request PRIVATE ${CMAKE_SOURCE_DIR}/daemon/src)
target_link_libraries(test_motion_request PRIVATE rapport_status GTest::gtest_main)
rapport_target_warnings(test_motion_request)
gtest_discover_tests(test_motion_request PROPERTIES LABELS daemon)

# rapportd over damaged and short recordings: the run's end and exit code.
add_executable(test_rapportd_replay test_rapportd_replay.cpp)
target_link_libraries(test_rapportd_replay PRIVATE rapport_test_harness rapport_recording GTest::gtest_main
  Threads::Threads)
target_compile_definitions(test_rapportd_replay PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RAPPORTD_BIN="$<TARGET_FILE:rapportd>")
add_dependencies(test_rapportd_replay rapportd)
rapport_target_warnings(test_rapportd_replay)
# RUN_SERIAL: one test loads both cores on purpose.
gtest_discover_tests(test_rapportd_replay PROPERTIES LABELS daemon TIMEOUT 300 RUN_SERIAL TRUE)

# rapportd with a hostile load on its status socket, the pipeline's rate and
# an operator's rapportctl measured through it. RUN_SERIAL: it checks the
# frame rate.
add_executable(test_rapportd_load test_rapportd_load.cpp)
target_link_libraries(test_rapportd_load PRIVATE rapport_test_harness GTest::gtest_main Threads::Threads)
target_compile_definitions(test_rapportd_load PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RAPPORTD_BIN="$<TARGET_FILE:rapportd>" RAPPORTCTL_BIN="$<TARGET_FILE:rapportctl>")
add_dependencies(test_rapportd_load rapportd rapportctl)
rapport_target_warnings(test_rapportd_load)
gtest_discover_tests(test_rapportd_load PROPERTIES LABELS daemon TIMEOUT 120 RUN_SERIAL TRUE)

# rapportd --check-config against start-up, one bad configuration at a time.
add_executable(test_check_config test_check_config.cpp)
target_link_libraries(test_check_config PRIVATE rapport_test_harness GTest::gtest_main)
target_compile_definitions(test_check_config PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RAPPORTD_BIN="$<TARGET_FILE:rapportd>")
add_dependencies(test_check_config rapportd)
rapport_target_warnings(test_check_config)
gtest_discover_tests(test_check_config PROPERTIES LABELS daemon TIMEOUT 120)
