# rapport-synth: renders a synthetic scenario into a recording (drivers/recording).
if(TARGET rapport_recording)
  add_executable(rapport-synth main.cpp)
  target_link_libraries(rapport-synth PRIVATE rapport_synthetic rapport_recording CLI11::CLI11)
  rapport_target_warnings(rapport-synth)
else()
  message(STATUS "rapport-synth: rapport_recording not available, tool not built")
endif()
