# rapport-calibrate: stereo calibration from chessboard views, from any of
# rapportd's sources. The view collection and the calibration are a library
# for tests/calibrate.
add_library(rapport_calibration STATIC board_views.cpp stereo_calibration.cpp)
target_include_directories(rapport_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rapport_calibration PUBLIC rapport_hal opencv_calib3d opencv_imgproc)
rapport_target_warnings(rapport_calibration)

add_executable(rapport-calibrate main.cpp)
target_link_libraries(rapport-calibrate PRIVATE rapport_calibration rapport_daemon_core nlohmann_json::nlohmann_json
  CLI11::CLI11)
rapport_target_warnings(rapport-calibrate)
