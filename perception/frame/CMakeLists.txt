# One frame of perception in the thesis' order (Fig. 3.8): detection, the
# trackers, the tests of new faces, the cues; and the frame budget it asks.
add_library(rapport_frame src/people_frame.cpp)
target_include_directories(rapport_frame PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_frame PUBLIC rapport_hal rapport_detection rapport_tracking rapport_cues)
rapport_target_warnings(rapport_frame)
