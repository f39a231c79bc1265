# sportpose_overlay (doc/overlay.md): the libav sample, built from samples/sportpose_overlay.cpp and the pieces here.
find_package(PkgConfig REQUIRED)
# libavfilter: bwdif deinterlaces interlaced (legacy TV) streams on decode.
pkg_check_modules(LIBAV IMPORTED_TARGET libavformat libavcodec libavfilter libavutil libswscale)
if(NOT LIBAV_FOUND)
  message(WARNING "libavformat/libavcodec/libavfilter/libavutil/libswscale not found: sportpose_overlay is not built")
  return()
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_executable(sportpose_overlay
  ${CMAKE_CURRENT_SOURCE_DIR}/../sportpose_overlay.cpp
  clipped_projection.cpp
  deinterlacer.cpp
  interrupt.cpp
  overlay_error.cpp
  overlay_options.cpp
  overlay_painter.cpp
  progress_bar.cpp
  stderr_capture.cpp
  video_input.cpp
  video_output.cpp
  yuv_canvas.cpp)
target_link_libraries(sportpose_overlay PRIVATE opencv_sportpose opencv_imgproc PkgConfig::LIBAV)
install(TARGETS sportpose_overlay RUNTIME DESTINATION bin)

# Test and benchmark helpers: a synthetic reconstruction and scene that match a generated clip, and a checker
# that decodes an overlay output and compares it with its input.
find_package(nlohmann_json 3 REQUIRED)
add_executable(sportpose_overlay_fixture test/overlay_fixture.cpp)
target_link_libraries(sportpose_overlay_fixture PRIVATE opencv_sportpose nlohmann_json::nlohmann_json)
add_executable(sportpose_overlay_check test/overlay_check.cpp clipped_projection.cpp)
target_link_libraries(sportpose_overlay_check PRIVATE opencv_sportpose opencv_imgproc opencv_imgcodecs PkgConfig::LIBAV)

if(SPORTPOSE_BUILD_TESTS)
  find_program(SPORTPOSE_FFMPEG ffmpeg)
  if(NOT SPORTPOSE_FFMPEG)
    message(WARNING "ffmpeg not found: the Sportpose_Overlay tests are not added")
    return()
  endif()
  set(work ${CMAKE_CURRENT_BINARY_DIR}/overlay_test)
  set(script ${CMAKE_CURRENT_SOURCE_DIR}/test/overlay_test.sh)
  find_program(SPORTPOSE_FFPROBE ffprobe)
  set(env "OVERLAY=$<TARGET_FILE:sportpose_overlay>" "FIXTURE=$<TARGET_FILE:sportpose_overlay_fixture>"
          "CHECK=$<TARGET_FILE:sportpose_overlay_check>" "FFMPEG=${SPORTPOSE_FFMPEG}" "FFPROBE=${SPORTPOSE_FFPROBE}"
          "WORK=${work}")
  foreach(name IN ITEMS setup drawsAndKeepsFramesAudioAndTimestamps clipsTheGridBehindTheCamera drawsSceneMarks
                        deinterlacesAnInterlacedStream warnsWhenThePixelsAreNotTheCameras
                        missingVideoIsAnError sizeMismatchIsAnError corruptVideoIsAnError
                        badReconstructionIsAnError badUsageIsAnError truncatedVideoGivesAShorterValidFile
                        interruptGivesAShorterValidFile)
    add_test(NAME Sportpose_Overlay.${name} COMMAND sh ${script} ${name})
    set_tests_properties(Sportpose_Overlay.${name} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 300)
    if(name STREQUAL "setup")
      set_tests_properties(Sportpose_Overlay.${name} PROPERTIES FIXTURES_SETUP sportpose_overlay_clips)
    else()
      set_tests_properties(Sportpose_Overlay.${name} PROPERTIES FIXTURES_REQUIRED sportpose_overlay_clips)
    endif()
  endforeach()
endif()
