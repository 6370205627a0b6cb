# Warnings for our own targets only; system headers (OpenCV, Eigen) are
# included as SYSTEM so they never trip -Werror.
function(rapport_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wnull-dereference
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
  if(RAPPORT_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
