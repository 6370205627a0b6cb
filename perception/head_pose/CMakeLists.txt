# The head-pose cue (thesis Sec. 4.1.1): PCA + SVM classes A/B/C, yaw and
# pitch, and AverageFrontalFace.
add_library(rapport_head_pose src/head_pose_cue.cpp)
target_include_directories(rapport_head_pose PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_head_pose PUBLIC rapport_cues rapport_learning)
rapport_target_warnings(rapport_head_pose)
rapport_register_cue(rapport_head_pose)
