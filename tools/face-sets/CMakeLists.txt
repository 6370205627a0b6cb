# The labelled face sets (GENKI-4K, CMU Face Images, smile crops) that
# rapport-train learns from and rapport-eval faces scores on.
add_library(rapport_face_sets STATIC face_sets.cpp)
target_include_directories(rapport_face_sets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rapport_face_sets PUBLIC rapport_hal opencv_core PRIVATE opencv_imgcodecs opencv_imgproc)
rapport_target_warnings(rapport_face_sets)
