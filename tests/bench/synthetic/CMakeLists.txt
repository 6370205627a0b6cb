# Render time of the synthetic stereo world (budget: 66.7 ms per frame at
# 15 fps; target < 15 ms per 320x240 pair on one core).
add_executable(bench_synthetic bench_synthetic.cpp)
target_link_libraries(bench_synthetic PRIVATE rapport_synthetic benchmark::benchmark)
rapport_target_warnings(bench_synthetic)
