# AravisSource against Aravis' fake GigE Vision camera on loopback.
if(NOT TARGET rapport_aravis)
  return()
endif()
include(GoogleTest)
add_executable(rapport_aravis_tests aravis_test.cpp unpack_test.cpp)
target_link_libraries(rapport_aravis_tests PRIVATE rapport_aravis GTest::gtest_main Threads::Threads)
rapport_target_warnings(rapport_aravis_tests)
# One fake camera at a time: it owns the fixed GVCP port 3956.
gtest_discover_tests(rapport_aravis_tests DISCOVERY_TIMEOUT 30
  PROPERTIES LABELS aravis RESOURCE_LOCK arv_fake_gv_camera TIMEOUT 120)
