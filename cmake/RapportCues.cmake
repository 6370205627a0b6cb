# Cue libraries (perception/<cue>/) register here; perception/CMakeLists.txt
# links every registered one into rapport_cues once all its folders are
# read, so the table in perception/cues/src/cue_table.cpp sees their headers.
# A new cue is its folder (ending in rapport_register_cue(target)) plus its
# line in that table.
# rapport_register_cue(target)
function(rapport_register_cue target)
  set_property(GLOBAL APPEND PROPERTY RAPPORT_CUES ${target})
endfunction()

# rapport_link_cues(consumer): links every registered cue into `consumer`.
function(rapport_link_cues consumer)
  get_property(_cues GLOBAL PROPERTY RAPPORT_CUES)
  foreach(_cue IN LISTS _cues)
    target_link_libraries(${consumer} PUBLIC ${_cue})
  endforeach()
endfunction()
