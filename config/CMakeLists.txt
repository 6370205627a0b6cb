# The shipped data compiled into the binaries, so the built-in defaults run
# from a build tree and from the package alike: the FCL rule bases of
# config/fuzzy (thesis chapters 3-5). A configured [detection] fuzzy_dir
# still overrides them. The files stay the one source: the table is
# generated from them at configure time and regenerated when one changes.
file(GLOB _fcl_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzzy/*.fcl)
list(SORT _fcl_files)
set(RAPPORT_BUILTIN_FCL_ENTRIES "")
foreach(_f IN LISTS _fcl_files)
  get_filename_component(_name ${_f} NAME_WE)
  file(READ ${_f} _text)
  string(APPEND RAPPORT_BUILTIN_FCL_ENTRIES "    {\"${_name}\", R\"RAPPORT_FCL(${_text})RAPPORT_FCL\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_f})
endforeach()
configure_file(src/builtin_rules.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_rules.cpp @ONLY)

add_library(rapport_builtin_rules ${CMAKE_CURRENT_BINARY_DIR}/builtin_rules.cpp)
target_include_directories(rapport_builtin_rules PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
rapport_target_warnings(rapport_builtin_rules)
