# Camera and link drivers register their library here; the daemon links every
# registered one and compiles its line of the driver table, guarded by
# RAPPORT_HAVE_<NAME> (NAME: the target without "rapport_", upper case). A
# driver that is not built (Aravis without libaravis-dev) never registers, so
# its line drops out and nothing else changes.
# rapport_register_driver(target)
function(rapport_register_driver target)
  set_property(GLOBAL APPEND PROPERTY RAPPORT_DRIVERS ${target})
endfunction()

# rapport_link_drivers(consumer): links every registered driver into `consumer`.
function(rapport_link_drivers consumer)
  get_property(_drivers GLOBAL PROPERTY RAPPORT_DRIVERS)
  foreach(_driver IN LISTS _drivers)
    string(REGEX REPLACE "^rapport_" "" _name ${_driver})
    string(TOUPPER ${_name} _name)
    target_link_libraries(${consumer} PRIVATE ${_driver})
    target_compile_definitions(${consumer} PRIVATE RAPPORT_HAVE_${_name}=1)
  endforeach()
endfunction()
