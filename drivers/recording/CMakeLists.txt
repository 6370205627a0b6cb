# Recording format: writer (rapport-synth, rapportd --record) and reader
# (replay source, tools). Format documented in FORMAT.md.
find_package(PNG REQUIRED)  # Debian libpng-dev: the reader decodes with it (src/png_decode.hpp says why)
add_library(rapport_recording src/format.cpp src/writer.cpp src/reader.cpp src/png_decode.cpp)
target_include_directories(rapport_recording PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_recording
  PUBLIC rapport_hal
  PRIVATE opencv_imgcodecs PNG::PNG nlohmann_json::nlohmann_json)
rapport_target_warnings(rapport_recording)
