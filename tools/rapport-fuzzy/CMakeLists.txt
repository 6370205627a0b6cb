add_executable(rapport-fuzzy main.cpp)
target_link_libraries(rapport-fuzzy PRIVATE rapport_fuzzy CLI11::CLI11)
rapport_target_warnings(rapport-fuzzy)
# GCC 12 reports a false -Wnull-dereference inside CLI11's header-only
# StringTools (vector<string> relocation), attributed to this TU.
target_compile_options(rapport-fuzzy PRIVATE -Wno-null-dereference)
