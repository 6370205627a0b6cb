cmake_minimum_required(VERSION 3.25)
project(rapport VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

# Every executable in one place: scripts and tests find them in build/<variant>/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(RAPPORT_WERROR "Treat warnings as errors" OFF)
set(RAPPORT_SANITIZE "" CACHE STRING "Sanitizer build: '', 'asan' (ASan+UBSan) or 'tsan'")
option(RAPPORT_BUILD_TESTS "Build tests and benchmarks" ON)
# Sanitizer builds skip them: CI runs no benchmark there, and they are a fifth
# of the build.
option(RAPPORT_BUILD_BENCHMARKS "Build the benchmarks (tests/bench)" ON)

include(cmake/RapportWarnings.cmake)
include(cmake/RapportSubdirs.cmake)
include(cmake/RapportDrivers.cmake)
include(cmake/RapportCues.cmake)
include(cmake/RapportSanitizers.cmake)

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d objdetect video tracking dnn)
find_package(Threads REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# libsvm (Debian's libsvm-dev) has neither a CMake package nor a .pc file.
find_path(LIBSVM_INCLUDE_DIR svm.h PATH_SUFFIXES libsvm REQUIRED)
find_library(LIBSVM_LIBRARY svm REQUIRED)
add_library(libsvm::libsvm UNKNOWN IMPORTED)
set_target_properties(libsvm::libsvm PROPERTIES IMPORTED_LOCATION ${LIBSVM_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${LIBSVM_INCLUDE_DIR})
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# Where the daemon looks for its shipped data (FCL files, models) when
# nothing else is configured; the source tree is the fallback for a dev build.
set(RAPPORT_SOURCE_DIR "${CMAKE_SOURCE_DIR}")
set(RAPPORT_DATADIR "${CMAKE_INSTALL_PREFIX}/share/rapportd" CACHE PATH "Installed data directory")

add_subdirectory(hal)
add_subdirectory(realtime)
add_subdirectory(perception)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(config)
add_subdirectory(packaging)

if(RAPPORT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
endif()
