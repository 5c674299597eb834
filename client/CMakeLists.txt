# The `ik` command-line client: a library of commands (ik::client, no CLI11)
# and the executable, whose cli/ files each declare one subcommand's flags
# and help and whose main only assembles them.

add_library(ik_client_lib
  batch.cc
  batch_3d.cc
  batch_io.cc
  channel.cc
  format.cc
  health.cc
  joints.cc
  load.cc
  options.cc
  reach_shaping_flags.cc
  solve.cc
  solve_3d.cc)
add_library(ik::client ALIAS ik_client_lib)
target_include_directories(ik_client_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ik_client_lib
  PUBLIC ik::proto gRPC::grpc++ protobuf::libprotobuf Threads::Threads
         absl::status absl::statusor
  PRIVATE nlohmann_json::nlohmann_json)

add_executable(ik
  ik_main.cc
  cli/batch.cc
  cli/health.cc
  cli/joints.cc
  cli/load.cc
  cli/shared_flags.cc
  cli/solve.cc
  cli/solve_3d.cc)
target_link_libraries(ik PRIVATE ik::client ik::common ik::version CLI11::CLI11)
