# rapport_learning: the evaluator of libsvm models against libsvm, the face
# crop, PCA and the model directory; no per-face allocation.
add_executable(test_learning test_svm_parity.cpp test_face_crop.cpp test_face_model.cpp
  test_shipped_models.cpp test_cnn.cpp)
target_link_libraries(test_learning PRIVATE rapport_learning rapport_train_core rapport_alloc_hook libsvm::libsvm
  opencv_imgproc opencv_dnn GTest::gtest_main)
target_compile_definitions(test_learning PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(test_learning)
gtest_discover_tests(test_learning DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "perception" TIMEOUT 900)
