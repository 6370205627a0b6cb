# Tests of the synthetic stereo world (drivers/camera/synthetic).
include(GoogleTest)
find_path(RAPPORT_HAAR_DIR haarcascade_frontalface_default.xml
  PATHS /usr/share/opencv4/haarcascades /usr/share/opencv/haarcascades NO_DEFAULT_PATH)

add_executable(test_synthetic
  test_geometry.cpp
  test_stereo.cpp
  test_occlusion.cpp
  test_faces.cpp
  test_determinism.cpp
  test_scenario.cpp
  test_source.cpp
  test_pan.cpp)
target_link_libraries(test_synthetic PRIVATE rapport_synthetic GTest::gtest_main GTest::gmock GTest::gmock
  opencv_calib3d opencv_objdetect opencv_imgproc)
target_compile_definitions(test_synthetic PRIVATE
  RAPPORT_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
  RAPPORT_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/tests/scenarios"
  RAPPORT_HAAR_DIR="${RAPPORT_HAAR_DIR}")
rapport_target_warnings(test_synthetic)
gtest_discover_tests(test_synthetic DISCOVERY_TIMEOUT 60)

# Viola-Jones finds rendered faces across 1-3 m, the premise of the face
# detection evaluation: its own binary under the `perception` label; prints
# the per-distance detection rates.
add_executable(test_synthetic_detection test_face_detection.cpp)
target_link_libraries(test_synthetic_detection PRIVATE rapport_synthetic GTest::gtest_main GTest::gmock
  opencv_objdetect opencv_imgproc)
target_compile_definitions(test_synthetic_detection PRIVATE
  RAPPORT_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
  RAPPORT_HAAR_DIR="${RAPPORT_HAAR_DIR}")
rapport_target_warnings(test_synthetic_detection)
gtest_discover_tests(test_synthetic_detection DISCOVERY_TIMEOUT 60 PROPERTIES LABELS perception TIMEOUT 300)

# Proof that grab() does not allocate after the first frame (needs the
# counting operator new from realtime/).
if(TARGET rapport_alloc_hook)
  add_executable(test_synthetic_alloc test_alloc.cpp)
  target_link_libraries(test_synthetic_alloc PRIVATE rapport_synthetic rapport_alloc_hook GTest::gtest_main)
  rapport_target_warnings(test_synthetic_alloc)
  gtest_discover_tests(test_synthetic_alloc DISCOVERY_TIMEOUT 60)
endif()

# rapport-synth end to end: render a scenario to a recording, read it back.
if(TARGET rapport-synth AND TARGET rapport_recording)
  add_executable(test_synthetic_recording test_recording.cpp)
  target_link_libraries(test_synthetic_recording PRIVATE rapport_synthetic rapport_recording GTest::gtest_main)
  target_compile_definitions(test_synthetic_recording PRIVATE
    RAPPORT_SYNTH_TOOL="$<TARGET_FILE:rapport-synth>"
    RAPPORT_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/tests/scenarios")
  add_dependencies(test_synthetic_recording rapport-synth)
  rapport_target_warnings(test_synthetic_recording)
  gtest_discover_tests(test_synthetic_recording DISCOVERY_TIMEOUT 60)
endif()
