# rapport-train: the face cues' classifiers from labelled face sets.
add_library(rapport_train_core STATIC train.cpp crops.cpp)
target_include_directories(rapport_train_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rapport_train_core PUBLIC rapport_learning rapport_face_sets PRIVATE libsvm::libsvm opencv_imgproc)
rapport_target_warnings(rapport_train_core)

add_executable(rapport-train main.cpp)
target_link_libraries(rapport-train PRIVATE rapport_train_core CLI11::CLI11)
rapport_target_warnings(rapport-train)
