# rapportctl: the status socket client (daemon/PROTOCOL.md).
add_library(rapportctl_core STATIC src/client.cpp src/render.cpp)
target_include_directories(rapportctl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rapportctl_core PUBLIC rapport_protocol nlohmann_json::nlohmann_json)
rapport_target_warnings(rapportctl_core)

add_executable(rapportctl src/main.cpp)
target_link_libraries(rapportctl PRIVATE rapportctl_core CLI11::CLI11)
target_compile_definitions(rapportctl PRIVATE RAPPORTCTL_VERSION="${PROJECT_VERSION}")
rapport_target_warnings(rapportctl)
