# Prints ikd's version, as set by project(ikd VERSION ...) in CMakeLists.txt,
# to stdout; for scripts that need it without configuring a build:
#   cmake -P cmake/print_version.cmake        ->  0.1.0
file(STRINGS "${CMAKE_CURRENT_LIST_DIR}/../CMakeLists.txt" project_line
     REGEX "^project\\(ikd VERSION ")
if(NOT project_line MATCHES "VERSION ([0-9]+\\.[0-9]+\\.[0-9]+)")
  message(FATAL_ERROR "no 'project(ikd VERSION X.Y.Z' line in CMakeLists.txt")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E echo "${CMAKE_MATCH_1}")
