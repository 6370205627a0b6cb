# Recording format: writer (rapport-synth, rapportd --record) and reader
# (replay source, tools). Format documented in FORMAT.md.
add_library(rapport_recording src/format.cpp src/writer.cpp src/reader.cpp)
target_include_directories(rapport_recording PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_recording
  PUBLIC rapport_hal
  PRIVATE opencv_imgcodecs nlohmann_json::nlohmann_json)
rapport_target_warnings(rapport_recording)
