# Replay of a recording (drivers/recording) as a hal::FrameSource.
add_library(rapport_replay src/replay_source.cpp src/driver.cpp)
target_include_directories(rapport_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_replay PUBLIC rapport_recording rapport_hal)
rapport_target_warnings(rapport_replay)
rapport_register_driver(rapport_replay)
