# bench_head_motion: the head nod/shake cue's process() per person and frame.
add_executable(bench_head_motion bench_head_motion.cpp)
target_link_libraries(bench_head_motion PRIVATE rapport_head_motion rapport_builtin_rules opencv_imgproc
  benchmark::benchmark)
rapport_target_warnings(bench_head_motion)
