# GoogleTest suite (Debian ships no opencv_ts): one binary from every test/test_<concept>.cpp.
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS imgcodecs videoio)  # the synthetic clips some tests write
include(GoogleTest)

file(GLOB sportpose_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# Built from the library's objects rather than linked to it: the tests reach the internal pieces it hides.
add_executable(sportpose_test ${sportpose_test_sources})
# imgcodecs and videoio: the propagation's and the floor tracking's tests write their synthetic clips.
target_link_libraries(sportpose_test PRIVATE sportpose_objects opencv_imgcodecs opencv_videoio GTest::gtest
                                             GTest::gtest_main Eigen3::Eigen PkgConfig::NLOPT
                                             nlohmann_json::nlohmann_json)
target_include_directories(sportpose_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                  ${PROJECT_SOURCE_DIR}/modules/sportpose/src)
get_filename_component(sportpose_shared_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
# The clone's paths go to test_paths.cpp alone, so that the other test files hit the compiler cache in a new clone.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/test_paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "SPORTPOSE_TEST_DATA_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/data\";SPORTPOSE_SHARED_DATA_DIR=\"${sportpose_shared_data}\";$<$<TARGET_EXISTS:sportpose>:SPORTPOSE_CLI=\"$<TARGET_FILE:sportpose>\">")
target_compile_definitions(sportpose_test PRIVATE $<$<TARGET_EXISTS:sportpose>:SPORTPOSE_HAVE_CLI>)
if(TARGET sportpose)
  add_dependencies(sportpose_test sportpose)
endif()
# One ctest entry per TEST, so that `ctest -j` spreads them over the cores.
gtest_discover_tests(sportpose_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# A consumer project built against the installed tree: find_package(opencv_sportpose) must work.
# (Not in the sanitizer build: an uninstrumented consumer cannot load an instrumented library.)
if(NOT SPORTPOSE_SANITIZE)
add_test(NAME Sportpose_Install.consumer_project
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(Sportpose_Install.consumer_project PROPERTIES TIMEOUT 600)
endif()

# The scene fuzz target, replayed over its corpus in every build (scripts/fuzz runs it under libFuzzer).
add_executable(sportpose_fuzz_scene_replay fuzz_scene.cpp fuzz_replay_main.cpp)
target_link_libraries(sportpose_fuzz_scene_replay PRIVATE opencv_sportpose)
add_test(NAME Sportpose_Fuzz.scene_corpus_replay
         COMMAND sportpose_fuzz_scene_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus/scene)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND SPORTPOSE_FUZZ)
  add_executable(sportpose_fuzz_scene fuzz_scene.cpp)
  target_compile_options(sportpose_fuzz_scene PRIVATE -fsanitize=fuzzer)
  target_link_libraries(sportpose_fuzz_scene PRIVATE opencv_sportpose -fsanitize=fuzzer)
endif()

# How well marks are carried by optical flow (doc/annotator.md): synthetic clips with truth, or a scene's marks.
find_package(OpenCV 4 REQUIRED COMPONENTS videoio imgcodecs)
add_executable(sportpose_eval_propagation eval_propagation.cpp)
target_include_directories(sportpose_eval_propagation PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sportpose_eval_propagation PRIVATE opencv_sportpose opencv_videoio opencv_imgcodecs
                                                         opencv_imgproc)
