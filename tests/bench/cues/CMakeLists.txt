# bench_cues: the Cues stage (every cue and score of the table) and the
# whole frame per frame, over a group scenario, as rapportd runs them.
add_executable(bench_cues bench_cues.cpp)
target_link_libraries(bench_cues PRIVATE rapport_daemon_core rapport_synthetic rapport_alloc_hook benchmark::benchmark)
target_compile_definitions(bench_cues PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(bench_cues)
