# The SocketCAN link (classic CAN frames on a raw PF_CAN socket) as a hal::RobotLink.
add_library(rapport_link_can src/can_link.cpp src/driver.cpp)
target_include_directories(rapport_link_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_link_can PUBLIC rapport_link_protocol rapport_hal)
rapport_target_warnings(rapport_link_can)
rapport_register_driver(rapport_link_can)
