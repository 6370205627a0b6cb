# IIDC (FireWire) stereo cameras through libdc1394 2.2: the Bumblebee2 and
# camera pairs. Optional: skipped with a message without libdc1394-dev.
pkg_check_modules(RAPPORT_DC1394 QUIET IMPORTED_TARGET libdc1394-2)
if(NOT RAPPORT_DC1394_FOUND)
  message(STATUS "rapport_dc1394: libdc1394 2 (libdc1394-dev) not found; Dc1394Source not built")
  return()
endif()

add_library(rapport_dc1394 src/dc1394_source.cpp src/dc1394_options.cpp src/dc1394_calls.cpp src/raw_stereo.cpp src/driver.cpp)
target_include_directories(rapport_dc1394 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Public: the seam's table (dc1394_calls.hpp) is in libdc1394's types.
target_link_libraries(rapport_dc1394 PUBLIC rapport_hal PkgConfig::RAPPORT_DC1394 PRIVATE opencv_imgproc rapport_realtime)
rapport_target_warnings(rapport_dc1394)
rapport_register_driver(rapport_dc1394)
