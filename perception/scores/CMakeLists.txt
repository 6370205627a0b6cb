# The scores (thesis chapters 4-5): interest (Sec. 4.1) and human response
# (chapter 5: FLFS1, FLFS2, SLFS), as cues after the cues they read, and the
# score systems themselves, which rapport-eval's oracle runs on the truth.
add_library(rapport_scores src/score_systems.cpp src/score_cues.cpp src/activity.cpp)
target_include_directories(rapport_scores PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_scores PUBLIC rapport_cues rapport_fuzzy)
rapport_target_warnings(rapport_scores)
rapport_register_cue(rapport_scores)
