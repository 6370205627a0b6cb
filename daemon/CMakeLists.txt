include(${CMAKE_CURRENT_SOURCE_DIR}/status.cmake)

# Everything of the daemon but main(), so integration tests can link it.
add_library(rapport_daemon_core
  src/config.cpp
  src/config_detection.cpp
  src/link_thread.cpp
  src/links.cpp
  src/log.cpp
  src/notify.cpp
  src/people_setup.cpp
  src/pipeline.cpp
  src/sources.cpp)
target_include_directories(rapport_daemon_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_daemon_core
  PUBLIC rapport_hal rapport_realtime rapport_status rapport_frame
  PRIVATE rapport_recording tomlplusplus::tomlplusplus PkgConfig::SYSTEMD Threads::Threads)
# Every camera and link driver that is built (cmake/RapportDrivers.cmake).
rapport_link_drivers(rapport_daemon_core)
rapport_target_warnings(rapport_daemon_core)

add_executable(rapportd src/main.cpp)
# The counting operator new: STATUS reports allocations per frame from it.
target_link_libraries(rapportd PRIVATE rapport_daemon_core rapport_alloc_hook CLI11::CLI11)
target_compile_definitions(rapportd PRIVATE RAPPORT_VERSION="${PROJECT_VERSION}")
rapport_target_warnings(rapportd)
