# Per-target update time of the baseline trackers (Nummiaro PF, CamShift,
# CSRT, KCF) beside the FLPF on the same synthetic walk at 320x240: ms per
# target per frame, allocations per update, and the head error as a check
# that each benchmarked tracker is still on the person.
add_executable(bench_baselines bench_baselines.cpp)
target_include_directories(bench_baselines PRIVATE ${CMAKE_SOURCE_DIR}/tests/baselines)
target_link_libraries(bench_baselines PRIVATE rapport_baselines rapport_tracking rapport_synthetic
  rapport_alloc_hook benchmark::benchmark)
target_compile_definitions(bench_baselines PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(bench_baselines)
