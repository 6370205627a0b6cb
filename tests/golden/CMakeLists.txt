# The golden regression test (README.md): one CTest test per scenario, each
# rendering its recording, replaying it through rapportd and comparing the
# status protocol's output with scenarios/NAME.chk.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "tests/golden: no Python 3 interpreter; the golden tests are not registered")
  return()
endif()
file(GLOB golden_scenarios CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.toml)
foreach(path IN LISTS golden_scenarios)
  get_filename_component(name ${path} NAME_WE)
  add_test(NAME golden_${name}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/golden.py
                   --rapportd $<TARGET_FILE:rapportd> --synth $<TARGET_FILE:rapport-synth> ${name})
  # Generous: the sanitizer builds replay several times slower. The result
  # does not depend on speed (rapportd.toml), so no RUN_SERIAL.
  set_tests_properties(golden_${name} PROPERTIES LABELS golden TIMEOUT 900)
endforeach()
