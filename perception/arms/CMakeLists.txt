# The arms cue (thesis Sec. 4.2.1, 5.1.1): raised, extended and moving arms
# from the person's silhouette and depth, RAP and RAM, the attention demand
# and AI.
add_library(rapport_arms src/arm_regions.cpp src/arms_cue.cpp)
target_include_directories(rapport_arms PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_arms PUBLIC rapport_cues rapport_scores)
rapport_target_warnings(rapport_arms)
rapport_register_cue(rapport_arms)
