# Engagement (beyond the thesis): the REP-155 / ROS4HRI engagement level
# from the interest, with hysteresis.
add_library(rapport_engagement src/engagement_cue.cpp)
target_include_directories(rapport_engagement PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_engagement PUBLIC rapport_cues)
rapport_target_warnings(rapport_engagement)
rapport_register_cue(rapport_engagement)
