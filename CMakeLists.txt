# sportpose: standalone build against the system OpenCV (Debian 12: OpenCV 4.6).
# Inside an OpenCV build the module is picked up from modules/ via OPENCV_EXTRA_MODULES_PATH instead.
cmake_minimum_required(VERSION 3.16)
project(sportpose VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPORTPOSE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SPORTPOSE_BUILD_PERF "Build the Google Benchmark suite" ON)
option(SPORTPOSE_BUILD_SAMPLES "Build the command-line tools and samples" ON)
option(SPORTPOSE_BUILD_DOCS "Build the Doxygen API documentation" OFF)
option(SPORTPOSE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPORTPOSE_FUZZ "With clang: instrument for libFuzzer and build the fuzz targets (scripts/fuzz)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra)
if(SPORTPOSE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(SPORTPOSE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPORTPOSE_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# video: the floor tracking's optical flow; videoio: reading the scene's video to track it.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d ml video videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
# Debian ships two NLopt CMake configs and find_package(NLopt) picks the C one: use pkg-config's C++ library.
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt_cxx)

add_subdirectory(modules/sportpose)

# Before samples/: the samples register their own ctest entries (the overlay's, the annotator's), and add_test
# counts only in a folder below one that enabled testing before adding it.
if(SPORTPOSE_BUILD_TESTS)
  enable_testing()
endif()
if(SPORTPOSE_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(SPORTPOSE_BUILD_TESTS)
  add_subdirectory(test)
endif()
if(SPORTPOSE_BUILD_PERF)
  add_subdirectory(perf)
endif()
if(SPORTPOSE_BUILD_DOCS)
  add_subdirectory(doc)
endif()
