# Warnings for our own targets only; system headers (OpenCV, Eigen) are
# included as SYSTEM so they never trip -Werror.
function(rapport_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
    # No -Wnull-dereference: GCC 12 reports false positives inside libstdc++ at -O2.
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
  if(RAPPORT_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
