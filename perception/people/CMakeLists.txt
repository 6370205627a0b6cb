# The projection of a person, the occlusion map and the fuzzy tests FST1/FST2
# (thesis Sec. 3.2.1); perception/detection composes them into the stage.
add_library(rapport_people src/projection.cpp src/occlusion_map.cpp src/person_tests.cpp)
target_include_directories(rapport_people PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_people PUBLIC rapport_hal rapport_fuzzy opencv_core)
rapport_target_warnings(rapport_people)
