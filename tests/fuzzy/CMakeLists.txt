# Fuzzy engine tests. fuzzylite (GPL) is linked here only, never into rapport_fuzzy.
# Every test here is labelled fuzzy (ctest -L fuzzy), besides its own labels.
set_property(DIRECTORY APPEND PROPERTY LABELS fuzzy)
pkg_check_modules(FUZZYLITE REQUIRED IMPORTED_TARGET fuzzylite)

add_executable(test_fuzzy
  test_terms.cpp
  test_engine.cpp
  test_fcl.cpp
  test_malformed.cpp
  test_explain_blend.cpp
  test_lookup_table.cpp)
target_link_libraries(test_fuzzy PRIVATE rapport_fuzzy rapport_builtin_rules GTest::gtest_main)
target_compile_definitions(test_fuzzy PRIVATE RAPPORT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rapport_target_warnings(test_fuzzy)
# The multi-threaded tests (*SharedAcrossThreads) are their own CTest entry,
# labelled concurrency so they also run under TSan.
add_test(NAME fuzzy.unit COMMAND test_fuzzy --gtest_filter=-*SharedAcrossThreads*)
add_test(NAME fuzzy.concurrency COMMAND test_fuzzy --gtest_filter=*SharedAcrossThreads*)
set_tests_properties(fuzzy.concurrency PROPERTIES LABELS concurrency)

# Its own executable: the project's allocation hook replaces the global
# operator new to count.
add_executable(test_fuzzy_alloc test_alloc.cpp)
target_link_libraries(test_fuzzy_alloc PRIVATE rapport_fuzzy rapport_alloc_hook GTest::gtest_main)
target_compile_definitions(test_fuzzy_alloc PRIVATE RAPPORT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rapport_target_warnings(test_fuzzy_alloc)
add_test(NAME fuzzy.alloc COMMAND test_fuzzy_alloc)

add_executable(test_fuzzy_parity test_fuzzy_parity.cpp)
target_link_libraries(test_fuzzy_parity PRIVATE rapport_fuzzy PkgConfig::FUZZYLITE GTest::gtest_main)
target_compile_definitions(test_fuzzy_parity PRIVATE RAPPORT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rapport_target_warnings(test_fuzzy_parity)
# GCC 12 false positive inside libstdc++ <regex> (used by the FCL adapter) in sanitizer builds.
target_compile_options(test_fuzzy_parity PRIVATE -Wno-maybe-uninitialized)
add_test(NAME fuzzy.parity COMMAND test_fuzzy_parity)
set_tests_properties(fuzzy.parity PROPERTIES TIMEOUT 600)

# libFuzzer pass over the FCL reader (see run_fuzz.sh).
set(RAPPORT_FUZZ_SECONDS 45 CACHE STRING "Seconds the CTest fuzz pass of the FCL reader runs")
rapport_fuzz_test(fuzzy.fuzz_fcl ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${RAPPORT_FUZZ_SECONDS} 900)
