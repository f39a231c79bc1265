# Google Benchmark suite with OpenCV's file naming: perf/perf_<concept>.cpp, peers side by side in one binary.
find_package(benchmark REQUIRED)
file(GLOB sportpose_perf_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/perf_*.cpp)
add_executable(sportpose_perf ${sportpose_perf_sources})
target_link_libraries(sportpose_perf PRIVATE opencv_sportpose benchmark::benchmark benchmark::benchmark_main
                                             Eigen3::Eigen PkgConfig::NLOPT)
target_include_directories(sportpose_perf PRIVATE ${PROJECT_SOURCE_DIR}/modules/sportpose/src)
