# rapport-robot: the robot controller's end of the link (drivers/link/PROTOCOL.md),
# for integrators, as gpsmon or candump are.
add_library(rapport_robot_core STATIC src/controller.cpp src/render.cpp)
target_include_directories(rapport_robot_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rapport_robot_core PUBLIC rapport_link_protocol rapport_link_can rapport_link_serial
  nlohmann_json::nlohmann_json)
rapport_target_warnings(rapport_robot_core)

add_executable(rapport-robot src/main.cpp)
target_link_libraries(rapport-robot PRIVATE rapport_robot_core CLI11::CLI11)
rapport_target_warnings(rapport-robot)
