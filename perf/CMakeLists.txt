# Google Benchmark suite with OpenCV's file naming: perf/perf_<concept>.cpp, peers side by side in one binary.
find_package(benchmark REQUIRED)
file(GLOB sportpose_perf_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/perf_*.cpp)
add_executable(sportpose_perf ${sportpose_perf_sources})
target_link_libraries(sportpose_perf PRIVATE opencv_sportpose benchmark::benchmark benchmark::benchmark_main
                                             Eigen3::Eigen PkgConfig::NLOPT)
# The library's internal headers, and the synthetic video the propagation benchmark shares with the tests.
target_include_directories(sportpose_perf PRIVATE ${PROJECT_SOURCE_DIR}/modules/sportpose/src ${PROJECT_SOURCE_DIR}/test)
# The benchmark scenes' folder goes to perf_fit.cpp alone, so that the other files hit the compiler cache in a new
# clone.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/perf_fit.cpp PROPERTIES COMPILE_DEFINITIONS
  "SPORTPOSE_PERF_DATA_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/data\"")
