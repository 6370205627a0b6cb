# bench_fuzzy: rapport_fuzzy beside fuzzylite 6.0 (GPL, benchmark-only) on
# every FCL file of config/fuzzy and tests/fuzzy/data.
pkg_check_modules(FUZZYLITE_BENCH REQUIRED IMPORTED_TARGET fuzzylite)
add_executable(bench_fuzzy bench_fuzzy.cpp)
target_include_directories(bench_fuzzy PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzzy)
target_link_libraries(bench_fuzzy PRIVATE rapport_fuzzy PkgConfig::FUZZYLITE_BENCH benchmark::benchmark)
target_compile_definitions(bench_fuzzy PRIVATE RAPPORT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rapport_target_warnings(bench_fuzzy)
# GCC 12 false positive inside libstdc++ <regex> (the FCL adapter) in sanitizer builds.
target_compile_options(bench_fuzzy PRIVATE -Wno-maybe-uninitialized)
