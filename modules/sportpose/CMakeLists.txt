# Two ways in: as an OpenCV extra module (ocv_define_module exists) or as a plain CMake library.
if(COMMAND ocv_define_module)
  set(the_description "3D posing of sports players from uncalibrated monocular footage")
  ocv_define_module(sportpose opencv_core opencv_imgproc opencv_calib3d opencv_ml opencv_video opencv_videoio
                    WRAP python)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
  pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt_cxx)
  ocv_target_link_libraries(${the_module} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json PkgConfig::YAML
                                                  PkgConfig::NLOPT)
  return()
endif()

# nlohmann-json (header-only) parses scene files; it is a build-time dependency only.
find_package(nlohmann_json 3 REQUIRED)
# libyaml reads YAML scenes: an event parser that survives any input (OpenCV 4.6's YAML reader hangs on some).
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)

file(GLOB sportpose_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
                                               ${CMAKE_CURRENT_SOURCE_DIR}/src/fit/*.cpp
                                               ${CMAKE_CURRENT_SOURCE_DIR}/src/refinement/*.cpp)
file(GLOB sportpose_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/opencv2/sportpose/*.hpp)

# The objects once, for the shared library and for the unit tests, which reach the internal pieces (terms, stages)
# that the library hides.
add_library(sportpose_objects OBJECT ${sportpose_sources})
set_target_properties(sportpose_objects PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(sportpose_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
target_link_libraries(sportpose_objects PUBLIC opencv_core opencv_imgproc opencv_calib3d opencv_ml opencv_video
                                               opencv_videoio Eigen3::Eigen PkgConfig::NLOPT PkgConfig::YAML
                                               nlohmann_json::nlohmann_json)
# OpenCV's CV_EXPORTS marks symbols visible only while CVAPI_EXPORTS is defined, as in its own modules.
target_compile_definitions(sportpose_objects PRIVATE CVAPI_EXPORTS)
target_compile_options(sportpose_objects PRIVATE -Werror=return-type)

add_library(opencv_sportpose SHARED $<TARGET_OBJECTS:sportpose_objects>)
add_library(sportpose::opencv_sportpose ALIAS opencv_sportpose)
set_target_properties(opencv_sportpose PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
# Hidden by default: CV_EXPORTS (visibility "default" under CVAPI_EXPORTS) exports exactly the public API.
target_include_directories(opencv_sportpose PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include/opencv4>)
target_link_libraries(opencv_sportpose PUBLIC opencv_core opencv_imgproc opencv_calib3d opencv_ml
                                       PRIVATE opencv_video opencv_videoio Eigen3::Eigen PkgConfig::NLOPT
                                               PkgConfig::YAML nlohmann_json::nlohmann_json)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS opencv_sportpose EXPORT opencv_sportposeTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES include/opencv2/sportpose.hpp DESTINATION include/opencv4/opencv2)
install(FILES ${sportpose_headers} DESTINATION include/opencv4/opencv2/sportpose)
install(EXPORT opencv_sportposeTargets NAMESPACE sportpose::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/opencv_sportpose)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/opencv_sportposeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/opencv_sportposeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/opencv_sportpose)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/opencv_sportposeConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/opencv_sportposeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/opencv_sportposeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/opencv_sportpose)
