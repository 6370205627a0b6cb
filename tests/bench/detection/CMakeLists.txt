# bench_detection: the whole detection stage (stereo, background, faces,
# FST1/FST2) per frame at 320x240 and 640x480, beside the plain OpenCV way
# (StereoBM + MOG2 + CascadeClassifier), with p50/p99 and allocations; ours
# with and without the daemon's default window budget.
add_executable(bench_detection bench_detection.cpp)
target_link_libraries(bench_detection PRIVATE rapport_detection rapport_daemon_core rapport_synthetic rapport_alloc_hook
  opencv_objdetect opencv_video opencv_calib3d opencv_imgproc benchmark::benchmark)
target_compile_definitions(bench_detection PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(bench_detection)
