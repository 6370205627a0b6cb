# The PeopleBot serial link (ARCOS framing on a termios tty) as a hal::RobotLink.
add_library(rapport_link_serial src/serial_link.cpp src/driver.cpp)
target_include_directories(rapport_link_serial PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_link_serial PUBLIC rapport_link_protocol rapport_hal)
rapport_target_warnings(rapport_link_serial)
rapport_register_driver(rapport_link_serial)
