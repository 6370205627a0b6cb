# rapport-eval: perception scored against the synthetic world's truth.
add_executable(rapport-eval main.cpp truth.cpp detect_eval.cpp track_eval.cpp faces_eval.cpp cues_eval.cpp
  score_oracle.cpp arms_eval.cpp head_motion_eval.cpp)
target_link_libraries(rapport-eval PRIVATE rapport_detection rapport_tracking rapport_baselines rapport_daemon_core
  rapport_synthetic rapport_faces rapport_learning rapport_face_sets opencv_imgcodecs
  nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(rapport-eval PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(rapport-eval)

# The scoring, apart from the executable so the unit tests link it without main.cpp.
add_library(rapport_eval_core STATIC track_metrics.cpp)
target_include_directories(rapport_eval_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rapport_eval_core PUBLIC opencv_core nlohmann_json::nlohmann_json)
rapport_target_warnings(rapport_eval_core)
target_link_libraries(rapport-eval PRIVATE rapport_eval_core)
