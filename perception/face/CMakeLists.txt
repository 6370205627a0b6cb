# The face cue (thesis Sec. 4.1.1, 5.1.1): head pose A/B/C with yaw and
# pitch, the smile, AverageFrontalFace and AverageSmile, by PCA + SVM or by
# the face-cue network ([cues] face_method).
add_library(rapport_face src/face_cue.cpp)
target_include_directories(rapport_face PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_face PUBLIC rapport_cues rapport_learning)
rapport_target_warnings(rapport_face)
rapport_register_cue(rapport_face)
