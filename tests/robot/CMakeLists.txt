# rapport-robot, the controller's end of the link: its decoders and request
# encoding (fast, pure), and the tool itself against rapportd on a pty and
# against a robot played by the test.
add_executable(test_robot test_robot.cpp)
target_link_libraries(test_robot PRIVATE rapport_robot_core GTest::gtest_main)
rapport_target_warnings(test_robot)
gtest_discover_tests(test_robot PROPERTIES LABELS link)

add_executable(test_robot_tool test_robot_tool.cpp)
target_include_directories(test_robot_tool PRIVATE ${CMAKE_SOURCE_DIR}/tests/link)
target_link_libraries(test_robot_tool PRIVATE rapport_test_harness GTest::gtest_main)
target_compile_definitions(test_robot_tool PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RAPPORTD_BIN="$<TARGET_FILE:rapportd>" RAPPORT_ROBOT_BIN="$<TARGET_FILE:rapport-robot>")
add_dependencies(test_robot_tool rapportd rapport-robot)
rapport_target_warnings(test_robot_tool)
gtest_discover_tests(test_robot_tool PROPERTIES LABELS daemon TIMEOUT 120 RUN_SERIAL TRUE)
