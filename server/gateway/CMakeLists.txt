# The HTTP front ends: the JSON gateway with the embedded playground, and
# the Prometheus /metrics endpoint, both on the transport's HttpServer,
# answering through the service's handlers. Links the service and the
# transport.
add_library(ik_gateway
  http_gateway.cc
  metrics_endpoint.cc
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc)
add_library(ik::gateway ALIAS ik_gateway)
target_include_directories(ik_gateway PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_gateway
  PUBLIC ik::service ik::transport prometheus-cpp::core absl::status
         absl::statusor)

# The playground (client/web/) compiled into ikd, so it needs no files at run
# time: web_assets.cc holds every file's bytes (server/gateway/web_assets.h).
# The rig page's three.js comes from Debian's libjs-three (r111), embedded
# the same way and served under /three/.
set(IK_THREE_DIR /usr/share/javascript/three CACHE PATH
    "Debian libjs-three's files (three.min.js, examples/js/controls/)")
set(IK_THREE_FILES
    ${IK_THREE_DIR}/three.min.js
    ${IK_THREE_DIR}/examples/js/controls/OrbitControls.js)
foreach(three_file IN LISTS IK_THREE_FILES)
  if(NOT EXISTS ${three_file})
    message(FATAL_ERROR "${three_file} is missing: apt-get install libjs-three "
                        "(scripts/setup.sh build installs it)")
  endif()
endforeach()
set(IK_THREE_EMBEDDED
    "/three/three.min.js=${IK_THREE_DIR}/three.min.js"
    "/three/OrbitControls.js=${IK_THREE_DIR}/examples/js/controls/OrbitControls.js")
file(GLOB IK_WEB_FILES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/client/web/*.html
     ${PROJECT_SOURCE_DIR}/client/web/*.js
     ${PROJECT_SOURCE_DIR}/client/web/*.css)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
          -DBASE_DIR=${PROJECT_SOURCE_DIR}/client/web
          "-DFILES=${IK_WEB_FILES}" "-DEXTRA_FILES=${IK_THREE_EMBEDDED}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${IK_WEB_FILES} ${IK_THREE_FILES}
          ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding client/web/ and three.js into ikd"
  VERBATIM)
