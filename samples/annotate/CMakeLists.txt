# sportpose_annotate: the interactive annotator (OpenCV highgui). The program is a small static library of
# one-concept files (document, editor, live fit, views, replay, saving) so that its tests link the very same
# handlers, plus the short main in samples/sportpose_annotate.cpp.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui calib3d)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB annotate_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER annotate_sources EXCLUDE REGEX "/test_[^/]*\\.cpp$")
add_library(sportpose_annotate_lib STATIC ${annotate_sources})
target_include_directories(sportpose_annotate_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sportpose_annotate_lib PUBLIC opencv_sportpose opencv_highgui opencv_videoio opencv_imgcodecs
                                                    opencv_imgproc opencv_calib3d opencv_core
                                             PRIVATE nlohmann_json::nlohmann_json)

add_executable(sportpose_annotate ${CMAKE_CURRENT_SOURCE_DIR}/../sportpose_annotate.cpp)
target_link_libraries(sportpose_annotate PRIVATE sportpose_annotate_lib)
install(TARGETS sportpose_annotate RUNTIME DESTINATION bin)

if(NOT SPORTPOSE_BUILD_TESTS)
  return()
endif()
find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests of every interaction, through the replay (no window): in every build, sanitizers included.
file(GLOB annotate_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(sportpose_annotate_test ${annotate_test_sources})
target_link_libraries(sportpose_annotate_test PRIVATE sportpose_annotate_lib GTest::gtest GTest::gtest_main
                                                      nlohmann_json::nlohmann_json)
target_compile_definitions(sportpose_annotate_test PRIVATE
  SPORTPOSE_ANNOTATE_EXE="$<TARGET_FILE:sportpose_annotate>"
  SPORTPOSE_SAMPLE_IMAGE="${PROJECT_SOURCE_DIR}/samples/data/left12.jpg"
  SPORTPOSE_FIELDS_DIR="${PROJECT_SOURCE_DIR}/samples/data/fields")
add_dependencies(sportpose_annotate_test sportpose_annotate)

# The demo scene is made with this tool: replaying samples/data/vtest/marks.events.json (the clicks and keys that
# mark its floor and its two pedestrians) must give samples/data/vtest/scene.json. Not in the sanitizer build:
# the replay solves the key-frame after every one of its 200-odd events and the whole scene on the save (about
# 15 s in Release), and the handlers it drives are covered there by the unit tests above.
if(NOT SPORTPOSE_SANITIZE)
  add_test(NAME Sportpose_Annotate.vtest_marks_replay_reproduces_scene
           COMMAND ${CMAKE_COMMAND} -DANNOTATE=$<TARGET_FILE:sportpose_annotate>
                   -DVTEST_DIR=${PROJECT_SOURCE_DIR}/samples/data/vtest
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/vtest_marks_test
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/vtest_marks_test.cmake)
  set_tests_properties(Sportpose_Annotate.vtest_marks_replay_reproduces_scene PROPERTIES TIMEOUT 300)
endif()

find_program(XVFB_RUN xvfb-run)
find_program(XDOTOOL xdotool)
find_program(FFMPEG ffmpeg)

gtest_discover_tests(sportpose_annotate_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
# The real window under Xvfb, driven by xdotool: clicks the floor corners, types the rectangle size, drags a
# corner, marks a ball and a player, saves, and the saved scene is checked. Not in the sanitizer build: GTK/Qt
# allocate for the process's lifetime, which LeakSanitizer reports as leaks (the replay tests above cover the
# same handlers under the sanitizers).
if(NOT SPORTPOSE_SANITIZE)
  if(XVFB_RUN AND XDOTOOL AND FFMPEG)
    add_test(NAME Sportpose_Annotate.xvfb_window_clicks_and_saves
             COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x1024x24"
                     ${CMAKE_COMMAND} -DANNOTATE=$<TARGET_FILE:sportpose_annotate> -DFFMPEG=${FFMPEG}
                     -DXDOTOOL=${XDOTOOL} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/xvfb_test
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/xvfb_test.cmake)
    set_tests_properties(Sportpose_Annotate.xvfb_window_clicks_and_saves PROPERTIES TIMEOUT 240)
  else()
    message(STATUS "sportpose_annotate: xvfb-run, xdotool or ffmpeg missing, the window test is not registered")
  endif()
endif()
