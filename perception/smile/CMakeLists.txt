# The smile cue (thesis Sec. 5.1.1): PCA + SVM smiling / not, and AverageSmile.
add_library(rapport_smile src/smile_cue.cpp)
target_include_directories(rapport_smile PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_smile PUBLIC rapport_cues rapport_learning)
rapport_target_warnings(rapport_smile)
rapport_register_cue(rapport_smile)
