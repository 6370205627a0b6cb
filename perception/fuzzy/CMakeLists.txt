# rapport_fuzzy: the fuzzy inference engine and FCL reader. Pure computation,
# no third-party dependency (fuzzylite is used only by tests and benchmarks).
add_library(rapport_fuzzy
  src/term.cpp
  src/engine.cpp
  src/evaluate.cpp
  src/defuzzify.cpp
  src/fcl_lexer.cpp
  src/fcl.cpp
  src/rule_base.cpp
  src/fcl_rules.cpp
  src/explain.cpp
  src/lookup_table.cpp
  src/blend.cpp)
target_include_directories(rapport_fuzzy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  # status.hpp only; rapport_hal itself (and OpenCV) is not needed.
  ${PROJECT_SOURCE_DIR}/hal/include)
target_link_libraries(rapport_fuzzy PRIVATE rapport_builtin_rules)
rapport_target_warnings(rapport_fuzzy)
# The per-evaluation loops (fuzzify, rules, sampled folds) vectorise at -O3.
set_source_files_properties(src/evaluate.cpp src/defuzzify.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
