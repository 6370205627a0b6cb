# Dc1394Source on a fake IIDC bus (fake_bus.hpp), and on libdc1394 itself.
if(NOT TARGET rapport_dc1394)
  return()
endif()
include(GoogleTest)
set_property(DIRECTORY APPEND PROPERTY LABELS dc1394)
add_library(rapport_dc1394_fake STATIC fake_bus.cpp)
target_include_directories(rapport_dc1394_fake PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rapport_dc1394_fake PUBLIC rapport_dc1394 opencv_core Threads::Threads)
rapport_target_warnings(rapport_dc1394_fake)

# The fake's cameras run a thread each: part of the TSan run.
add_executable(test_dc1394 test_raw_stereo.cpp test_dc1394_source.cpp)
target_link_libraries(test_dc1394 PRIVATE rapport_dc1394_fake rapport_synthetic rapport_realtime rapport_alloc_hook
  opencv_imgproc
  GTest::gtest_main)
rapport_target_warnings(test_dc1394)
gtest_discover_tests(test_dc1394 DISCOVERY_TIMEOUT 30 PROPERTIES LABELS concurrency TIMEOUT 120)

# The daemon's pipeline in-process on the fake Bumblebee2 (real threads,
# real time: RUN_SERIAL, as the other pipeline tests).
add_executable(test_dc1394_pipeline test_dc1394_pipeline.cpp)
target_link_libraries(test_dc1394_pipeline PRIVATE rapport_dc1394_fake rapport_daemon_core rapport_synthetic rapport_alloc_hook
  GTest::gtest_main)
target_compile_definitions(test_dc1394_pipeline PRIVATE RAPPORT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rapport_target_warnings(test_dc1394_pipeline)
gtest_discover_tests(test_dc1394_pipeline PROPERTIES LABELS daemon TIMEOUT 300 RUN_SERIAL TRUE)
