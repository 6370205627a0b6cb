# rapport_synthetic: the synthetic stereo world (default frame source, ground truth).

rapport_optimise_hot_loops()

# The default scenario is compiled in from default.toml (re-run on change).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/default.toml)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/default.toml RAPPORT_DEFAULT_SCENARIO)
configure_file(src/default_scenario.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp @ONLY)

add_library(rapport_synthetic
  src/scenario.cpp
  src/renderer.cpp
  src/shading.cpp
  src/boards.cpp
  src/rig.cpp
  src/mip.cpp
  src/textures.cpp
  src/faces.cpp
  src/synthetic_source.cpp
  src/driver.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp)
target_include_directories(rapport_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rapport_synthetic PUBLIC rapport_hal
  PRIVATE tomlplusplus::tomlplusplus opencv_imgproc opencv_imgcodecs)
rapport_target_warnings(rapport_synthetic)
rapport_register_driver(rapport_synthetic)
