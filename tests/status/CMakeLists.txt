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

add_executable(test_status_activity test_status_activity.cpp)
target_link_libraries(test_status_activity PRIVATE rapport_status GTest::gtest_main Threads::Threads)
rapport_target_warnings(test_status_activity)
gtest_discover_tests(test_status_activity PROPERTIES LABELS concurrency)

add_executable(test_rapportctl test_rapportctl.cpp)
target_link_libraries(test_rapportctl PRIVATE rapport_status GTest::gtest_main Threads::Threads)
target_compile_definitions(test_rapportctl PRIVATE RAPPORTCTL_PATH="$<TARGET_FILE:rapportctl>")
add_dependencies(test_rapportctl rapportctl)
rapport_target_warnings(test_rapportctl)
gtest_discover_tests(test_rapportctl PROPERTIES LABELS concurrency)
