# A libFuzzer pass as a CTest test labelled fuzz: SCRIPT builds its target
# with clang++-14 itself (-fsanitize=fuzzer) and runs it SECONDS; skipped
# where clang++-14 is missing.
find_program(RAPPORT_CLANGXX14 clang++-14)
function(rapport_fuzz_test name script seconds timeout)
  if(RAPPORT_CLANGXX14)
    add_test(NAME ${name} COMMAND ${script} ${seconds} ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
    set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout})
  endif()
endfunction()

# gtest_discover_tests(... PROPERTIES LABELS x ...): one label per call.
# The generated set_tests_properties flattens a list value into the
# name/value pairs, so LABELS "a;b" TIMEOUT 120 RUN_SERIAL TRUE set label a,
# a property named b, and dropped TIMEOUT and RUN_SERIAL without a word. A
# second label goes on the folder (set_property(DIRECTORY ... LABELS)).

# Each subfolder with a CMakeLists.txt is one component.
if(RAPPORT_BUILD_BENCHMARKS)
  rapport_add_component_subdirectories()
else()
  rapport_add_component_subdirectories(EXCLUDE bench)
endif()
