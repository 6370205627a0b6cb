include(GoogleTest)
# Every test here carries the label "realtime" (ctest -L realtime).
set_property(DIRECTORY APPEND PROPERTY LABELS realtime)

# Unit tests: single-threaded behaviour of every realtime piece.
add_executable(test_realtime
  test_spsc_queue.cpp
  test_triple_buffer.cpp
  test_frame_ring.cpp
  test_latency_histogram.cpp
  test_budget_scheduler.cpp
  test_rt_setup.cpp)
# rapport_status for the daemon's FrameReport, a realistic queue payload.
target_link_libraries(test_realtime PRIVATE rapport_realtime rapport_status GTest::gtest_main Threads::Threads)
rapport_target_warnings(test_realtime)
gtest_discover_tests(test_realtime DISCOVERY_MODE PRE_TEST)

# Two-thread tests; CI runs these in the TSan build (ctest -L concurrency).
# RAPPORT_STRESS_FRAMES overrides the FrameRing stress length.
add_executable(test_realtime_concurrency test_concurrency.cpp)
target_link_libraries(test_realtime_concurrency PRIVATE rapport_realtime GTest::gtest_main Threads::Threads)
rapport_target_warnings(test_realtime_concurrency)
gtest_discover_tests(test_realtime_concurrency DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS concurrency TIMEOUT 300)

# Zero allocations per frame, measured with the counting operator new.
add_executable(test_realtime_alloc test_alloc_hook.cpp)
target_link_libraries(test_realtime_alloc PRIVATE rapport_realtime rapport_alloc_hook GTest::gtest_main
  Threads::Threads)
rapport_target_warnings(test_realtime_alloc)
gtest_discover_tests(test_realtime_alloc DISCOVERY_MODE PRE_TEST)
