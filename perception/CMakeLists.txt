# Each subfolder with a CMakeLists.txt is one component.

# The TSan build leaves perception uninstrumented. It is single-threaded
# computation (no thread, lock or atomic: the pipeline thread owns every
# object), so TSan has nothing to check in it, and instrumented it runs ~100x
# slower, which starves the daemon tests TSan is there for. The threads,
# rings and hand-offs around it (realtime/, daemon/, drivers/) stay
# instrumented; uninstrumented code can hide a race but never invent one.
if(RAPPORT_SANITIZE STREQUAL "tsan")
  get_directory_property(_opts COMPILE_OPTIONS)
  list(REMOVE_ITEM _opts -fsanitize=thread)
  set_directory_properties(PROPERTIES COMPILE_OPTIONS "${_opts}")
endif()
rapport_optimise_hot_loops()
rapport_add_component_subdirectories()
# Every cue folder has registered its library by now.
rapport_link_cues(rapport_cues)
