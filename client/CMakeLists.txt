# The `ik` command-line client: a library of commands (ik::client) and a main
# that only parses flags.
add_library(ik_client_lib
  batch.cc
  batch_io.cc
  channel.cc
  format.cc
  health.cc
  load.cc
  options.cc
  reach_options.cc
  solve.cc)
add_library(ik::client ALIAS ik_client_lib)
target_include_directories(ik_client_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_client_lib
  PUBLIC ik::proto gRPC::grpc++ protobuf::libprotobuf Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)

# The spatial limb commands (ik solve3, ik batch --3d).
target_sources(ik_client_lib PRIVATE solve3.cc)

add_executable(ik ik_main.cc)
target_link_libraries(ik PRIVATE ik::client ik::common ik::version CLI11::CLI11)
