# bench_learning: the face cues' SVM evaluator beside libsvm's svm_predict on
# the shipped models, crop + PCA + SVMs per face for pose and smile, and the
# face-cue CNN beside OpenCV DNN.
add_executable(bench_learning bench_learning.cpp)
target_include_directories(bench_learning PRIVATE ${PROJECT_SOURCE_DIR}/tests/learning)
target_link_libraries(bench_learning PRIVATE rapport_learning rapport_alloc_hook libsvm::libsvm opencv_imgcodecs opencv_dnn
  benchmark::benchmark)
target_compile_definitions(bench_learning PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(bench_learning)
