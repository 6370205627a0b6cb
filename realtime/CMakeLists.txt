# Real-time plumbing: frame ring, SPSC queue, triple buffer, budget scheduler,
# RT thread setup. Header-only pieces (spsc_queue, triple_buffer,
# latency_histogram) come with the library's include path.
add_library(rapport_realtime
  src/frame_ring.cpp
  src/budget_scheduler.cpp
  src/rt_setup.cpp)
target_include_directories(rapport_realtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_realtime PUBLIC rapport_hal Threads::Threads)
rapport_target_warnings(rapport_realtime)

# Counting replacement of the global operator new/delete. An OBJECT library so
# that linking it into an executable always links the replacement (a plain
# static archive member would only be pulled in if something referenced it).
# Link it directly into each executable that wants counting; object files do
# not propagate through other libraries' link interfaces.
add_library(rapport_alloc_hook OBJECT src/alloc_counter.cpp)
target_include_directories(rapport_alloc_hook PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_alloc_hook PUBLIC Threads::Threads)
set_target_properties(rapport_alloc_hook PROPERTIES POSITION_INDEPENDENT_CODE ON)
rapport_target_warnings(rapport_alloc_hook)
