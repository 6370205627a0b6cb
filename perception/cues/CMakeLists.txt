# The cue interface and the table of cues (thesis chapters 4-5).
add_library(rapport_cues src/cue_table.cpp src/face_region.cpp)
target_include_directories(rapport_cues PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_cues PUBLIC rapport_hal rapport_people rapport_detection rapport_tracking)
rapport_target_warnings(rapport_cues)
