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

# The trained models of config/models (rapport-train's output), the same way.
file(GLOB _model_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/models/*/*)
list(SORT _model_files)
# Each file is an array of its own, so the table's lengths come from sizeof
# rather than a constexpr strlen over megabytes.
set(RAPPORT_BUILTIN_MODEL_ARRAYS "")
set(RAPPORT_BUILTIN_MODEL_ENTRIES "")
set(_i 0)
foreach(_f IN LISTS _model_files)
  file(RELATIVE_PATH _name ${CMAKE_CURRENT_SOURCE_DIR}/models ${_f})
  # reference.yml is the trainer's outputs for the parity test, not a model.
  if(_name MATCHES "README|/reference\\.yml$")
    continue()
  endif()
  file(READ ${_f} _text)
  string(APPEND RAPPORT_BUILTIN_MODEL_ARRAYS "constexpr char kFile${_i}[] = R\"RAPPORT_MODEL(${_text})RAPPORT_MODEL\";\n")
  string(APPEND RAPPORT_BUILTIN_MODEL_ENTRIES "    {\"${_name}\", std::string_view(kFile${_i}, sizeof kFile${_i} - 1)},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_f})
  math(EXPR _i "${_i} + 1")
endforeach()
configure_file(src/builtin_models.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cpp @ONLY)
add_library(rapport_builtin_models ${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cpp)
target_include_directories(rapport_builtin_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# A few MB of text: no optimiser work to speak of, but keep debug info out.
target_compile_options(rapport_builtin_models PRIVATE -g0)
rapport_target_warnings(rapport_builtin_models)
