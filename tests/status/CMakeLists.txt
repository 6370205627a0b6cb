include(GoogleTest)

# Pure functions: no threads.
add_executable(test_status_json test_status_json.cpp)
target_link_libraries(test_status_json PRIVATE rapport_status GTest::gtest_main)
rapport_target_warnings(test_status_json)
gtest_discover_tests(test_status_json)

# The server runs in a thread beside the test: CI runs these under TSan.
add_executable(test_status_server test_status_server.cpp)
target_link_libraries(test_status_server PRIVATE rapport_status GTest::gtest_main Threads::Threads)
rapport_target_warnings(test_status_server)
gtest_discover_tests(test_status_server PROPERTIES LABELS concurrency)

add_executable(test_status_slots test_status_slots.cpp)
target_link_libraries(test_status_slots PRIVATE rapport_status GTest::gtest_main Threads::Threads)
rapport_target_warnings(test_status_slots)
gtest_discover_tests(test_status_slots PROPERTIES LABELS concurrency)

add_executable(test_status_requests test_status_requests.cpp)
target_link_libraries(test_status_requests PRIVATE rapport_status GTest::gtest_main Threads::Threads)
rapport_target_warnings(test_status_requests)
gtest_discover_tests(test_status_requests PROPERTIES LABELS concurrency)

add_executable(test_rapportctl test_rapportctl.cpp)
target_link_libraries(test_rapportctl PRIVATE rapport_status GTest::gtest_main Threads::Threads)
target_compile_definitions(test_rapportctl PRIVATE RAPPORTCTL_PATH="$<TARGET_FILE:rapportctl>")
add_dependencies(test_rapportctl rapportctl)
rapport_target_warnings(test_rapportctl)
gtest_discover_tests(test_rapportctl PROPERTIES LABELS concurrency)

# libFuzzer pass over the request parser (see fuzz/run_fuzz.sh).
set(RAPPORT_STATUS_FUZZ_SECONDS 30 CACHE STRING "Seconds the CTest fuzz pass of the status request parser runs")
rapport_fuzz_test(status.fuzz_requests ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${RAPPORT_STATUS_FUZZ_SECONDS} 600)
