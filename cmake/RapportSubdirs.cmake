# Adds every subfolder of the calling folder that has a CMakeLists.txt, in
# name order, so a new component never needs an edit of a shared file.
# A subfolder without one is a group (drivers/camera, drivers/link): its own
# subfolders are searched the same way, so a new driver is one new folder.
# rapport_add_component_subdirectories([EXCLUDE name...])
function(rapport_add_component_subdirectories)
  cmake_parse_arguments(_arg "" "" "EXCLUDE" ${ARGN})
  _rapport_add_components("" "${_arg_EXCLUDE}")
endfunction()

# `prefix` is the group's path below the calling folder ("" or "camera/").
function(_rapport_add_components prefix exclude)
  file(GLOB _children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${prefix}
       ${CMAKE_CURRENT_SOURCE_DIR}/${prefix}*)
  list(SORT _children)
  foreach(_child IN LISTS _children)
    set(_path ${prefix}${_child})
    if(_path IN_LIST exclude OR NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_path})
      continue()
    endif()
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_path}/CMakeLists.txt)
      add_subdirectory(${_path})
    else()
      _rapport_add_components(${_path}/ "${exclude}")
    endif()
  endforeach()
endfunction()
