# The head nod/shake cue (thesis Sec. 4.2.2, Eq. 4.3-4.5): the face's Sobel
# gradient compared with the previous frame's shifted in the four main
# directions, HM(t) smoothed, HeadMotion.fcl's Shaking / Still / Nodding.
add_library(rapport_head_motion src/head_motion.cpp)
target_include_directories(rapport_head_motion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_head_motion PUBLIC rapport_cues rapport_fuzzy)
rapport_target_warnings(rapport_head_motion)
rapport_register_cue(rapport_head_motion)
