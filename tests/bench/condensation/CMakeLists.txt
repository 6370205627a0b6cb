# The probabilistic tracker's step beside the FLPF's, 50 particles, 320x240.
add_executable(bench_condensation bench_condensation.cpp)
target_include_directories(bench_condensation PRIVATE ${CMAKE_SOURCE_DIR}/tests/tracking)
target_link_libraries(bench_condensation PRIVATE rapport_tracking rapport_synthetic rapport_alloc_hook
  opencv_imgproc benchmark::benchmark)
target_compile_definitions(bench_condensation PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(bench_condensation)
