# The Bumblebee2 conversion per frame, and our 2x2 area average beside
# cv::resize(INTER_AREA).
if(NOT TARGET rapport_dc1394)
  return()
endif()
add_executable(bench_dc1394 bench_dc1394.cpp)
target_link_libraries(bench_dc1394 PRIVATE rapport_dc1394 rapport_alloc_hook opencv_imgproc benchmark::benchmark)
rapport_target_warnings(bench_dc1394)
