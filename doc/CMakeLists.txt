# API documentation: `cmake --build build --target doc`; any Doxygen warning fails the build.
find_package(Doxygen REQUIRED)
find_program(SPORTPOSE_BIBTEX bibtex REQUIRED)
set(SPORTPOSE_DOC_INPUT "${PROJECT_SOURCE_DIR}/modules/sportpose/include ${CMAKE_CURRENT_SOURCE_DIR}/mainpage.md")
configure_file(Doxyfile.in ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile @ONLY)
add_custom_target(doc
  COMMAND ${DOXYGEN_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  COMMENT "Doxygen: API documentation into ${CMAKE_CURRENT_BINARY_DIR}/html"
  VERBATIM)
