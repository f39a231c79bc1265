# The command-line tool `sportpose`: one file per command, sharing the argument and output helpers.
find_package(nlohmann_json 3 REQUIRED)
file(GLOB sportpose_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(sportpose ${sportpose_cli_sources})
target_link_libraries(sportpose PRIVATE opencv_sportpose nlohmann_json::nlohmann_json)
install(TARGETS sportpose RUNTIME DESTINATION bin)
