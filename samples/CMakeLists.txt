# The command-line tool `sportpose`: one file per command, sharing the argument and output helpers.
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc videoio)  # videoio: `propose` reads the video
file(GLOB sportpose_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(sportpose ${sportpose_cli_sources})
target_link_libraries(sportpose PRIVATE opencv_sportpose opencv_videoio opencv_imgproc nlohmann_json::nlohmann_json)
install(TARGETS sportpose RUNTIME DESTINATION bin)

# Accuracy of FloorCalibrator on the real data in ../shared/data (doc/accuracy.md): the folder is an argument.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/eval_calibration.cpp)
  find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)
  add_executable(sportpose_eval_calibration eval_calibration.cpp)
  target_link_libraries(sportpose_eval_calibration PRIVATE opencv_sportpose opencv_calib3d nlohmann_json::nlohmann_json)
endif()

# The calibration demo of scripts/demo (a real chessboard view as the floor rectangle).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_executable(sportpose_demo_calibration demo_calibration.cpp)
target_link_libraries(sportpose_demo_calibration PRIVATE opencv_sportpose opencv_imgcodecs opencv_imgproc opencv_calib3d)

# Larger samples live in a folder of their own with its CMakeLists.txt (the libav overlay, the annotator);
# each adds its executable and its ctest entries there.
file(GLOB sportpose_sample_dirs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(sample_cmakelists IN LISTS sportpose_sample_dirs)
  get_filename_component(sample_dir "${sample_cmakelists}" DIRECTORY)
  add_subdirectory(${sample_dir})
endforeach()
