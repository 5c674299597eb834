# Small pieces the programs share that belong to no layer (no gRPC, no
# solver): process-wide settings a main() applies.
add_library(ik_common allocator_tuning.cc)
add_library(ik::common ALIAS ik_common)
target_include_directories(ik_common PUBLIC ${PROJECT_SOURCE_DIR})
