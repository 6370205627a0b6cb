# GigE Vision stereo camera through Aravis 0.8. Optional: skipped with a
# message when Aravis is not installed.
#
# Not pkg_check_modules(aravis-0.8): its .pc lists libusb-1.0 as a private
# requirement, so pkg-config fails without libusb-1.0-0-dev even though
# nothing here needs it. Find the header and library directly instead.
find_path(RAPPORT_ARAVIS_INCLUDE_DIR arv.h PATH_SUFFIXES aravis-0.8)
find_library(RAPPORT_ARAVIS_LIBRARY aravis-0.8)
pkg_check_modules(RAPPORT_ARAVIS_GLIB QUIET IMPORTED_TARGET glib-2.0 gobject-2.0 gio-2.0)
if(NOT RAPPORT_ARAVIS_INCLUDE_DIR OR NOT RAPPORT_ARAVIS_LIBRARY OR NOT RAPPORT_ARAVIS_GLIB_FOUND)
  message(STATUS "rapport_aravis: Aravis 0.8 (libaravis-dev) not found; AravisSource not built")
  return()
endif()

add_library(rapport_aravis src/aravis_source.cpp src/stereo_unpack.cpp src/driver.cpp)
target_include_directories(rapport_aravis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(rapport_aravis SYSTEM PRIVATE ${RAPPORT_ARAVIS_INCLUDE_DIR})
target_link_libraries(rapport_aravis
  PUBLIC rapport_hal
  PRIVATE ${RAPPORT_ARAVIS_LIBRARY} PkgConfig::RAPPORT_ARAVIS_GLIB opencv_imgproc rapport_realtime)
rapport_target_warnings(rapport_aravis)
rapport_register_driver(rapport_aravis)
