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
file(GLOB IK_WEB_FILES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/client/web/*.html
     ${PROJECT_SOURCE_DIR}/client/web/*.js
     ${PROJECT_SOURCE_DIR}/client/web/*.css)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
          -DBASE_DIR=${PROJECT_SOURCE_DIR}/client/web
          "-DFILES=${IK_WEB_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${IK_WEB_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding client/web/ into ikd"
  VERBATIM)
