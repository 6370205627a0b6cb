# FrameRing against boost::lockfree::spsc_queue and a mutex + condition
# variable queue, all cycling the same preallocated frame handles.
find_package(Boost REQUIRED)
add_executable(bench_frame_ring bench_frame_ring.cpp)
target_link_libraries(bench_frame_ring PRIVATE rapport_realtime rapport_status Boost::headers benchmark::benchmark
  Threads::Threads)
rapport_target_warnings(bench_frame_ring)
