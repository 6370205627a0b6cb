# The learning machinery of the face cues (thesis Sec. 2.3): the face crop,
# PCA, and an allocation-free evaluator of libsvm models, with the model
# directory that rapport-train writes and the cues load.
add_library(rapport_learning src/pca.cpp src/svm.cpp src/svm_predict.cpp src/face_crop.cpp src/face_model.cpp
  src/builtin_models.cpp src/cnn.cpp src/cnn_face_model.cpp src/face_estimator.cpp)
target_include_directories(rapport_learning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_learning PUBLIC rapport_hal Eigen3::Eigen opencv_core PRIVATE opencv_imgproc rapport_builtin_models)
# The kernel and projection loops vectorise at -O3.
set_source_files_properties(src/svm_predict.cpp src/pca.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
rapport_target_warnings(rapport_learning)
# The CNN kernels' vector helpers are inlined into both builds of each
# kernel (x86-64-v3 and baseline); GCC's note that a vector return would
# change the ABI between them concerns calls that never happen.
set_source_files_properties(src/cnn.cpp PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>;-Wno-psabi")
