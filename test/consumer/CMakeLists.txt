# A tiny outside project: what an OpenCV user writes to use the installed module.
cmake_minimum_required(VERSION 3.16)
project(sportpose_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(opencv_sportpose REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sportpose::opencv_sportpose)
