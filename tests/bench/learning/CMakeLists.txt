# bench_learning: the face cues' SVM evaluator beside libsvm's svm_predict on
# the shipped models, and crop + PCA + SVMs per face for pose and smile.
add_executable(bench_learning bench_learning.cpp)
target_link_libraries(bench_learning PRIVATE rapport_learning rapport_alloc_hook libsvm::libsvm opencv_imgcodecs
  benchmark::benchmark)
target_compile_definitions(bench_learning PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(bench_learning)
