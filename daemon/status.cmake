# The status socket server (daemon/PROTOCOL.md). Included from
# daemon/CMakeLists.txt; kept apart so it builds and tests on its own.
# The protocol's vocabulary (protocol.hpp), header-only: rapportctl uses it
# without the daemon.
add_library(rapport_protocol INTERFACE)
target_include_directories(rapport_protocol INTERFACE ${CMAKE_CURRENT_LIST_DIR}/include)

add_library(rapport_status
  ${CMAKE_CURRENT_LIST_DIR}/src/status_server.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/status_clients.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/status_request.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/status_socket.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/status_json.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/activity_request.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/motion_request.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/explain_request.cpp)
target_include_directories(rapport_status PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(rapport_status
  PUBLIC rapport_protocol rapport_hal rapport_realtime rapport_frame rapport_scores rapport_head_motion
  nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::SYSTEMD Threads::Threads)
rapport_target_warnings(rapport_status)
