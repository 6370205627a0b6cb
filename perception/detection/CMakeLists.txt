# The detection stage (thesis Sec. 3.2.1): stereo, background and faces
# composed with the projection of a person, the occlusion map and
# FST1/FST2; and the detection frame it reports, which the trackers read.
add_library(rapport_detection src/people_detector.cpp src/background_faces.cpp src/moving.cpp)
target_include_directories(rapport_detection PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_detection PUBLIC rapport_people rapport_stereo rapport_background
  rapport_faces PRIVATE opencv_imgproc)
rapport_target_warnings(rapport_detection)
