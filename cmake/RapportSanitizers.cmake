if(RAPPORT_SANITIZE STREQUAL "asan")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Tests relax timing assertions (frame rate, deadline misses) under sanitizers.
  add_compile_definitions(RAPPORT_SANITIZER="asan")
elseif(RAPPORT_SANITIZE STREQUAL "tsan")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  add_compile_definitions(RAPPORT_SANITIZER="tsan")
elseif(NOT RAPPORT_SANITIZE STREQUAL "")
  message(FATAL_ERROR "RAPPORT_SANITIZE must be '', 'asan' or 'tsan'")
endif()

# Under ASan, scripts/build.sh compiles at -O1: it cuts the compile time of
# the template-heavy files (JSON, CLI11, GoogleTest) by a third. Per-pixel
# code (perception, the synthetic renderer) asks for -O2 back with this
# macro, as the sanitizer suite spends most of its time in those loops.
macro(rapport_optimise_hot_loops)
  if(RAPPORT_SANITIZE STREQUAL "asan")
    add_compile_options(-O2)
  endif()
endmacro()
