# Small pieces the programs share that belong to no layer (no gRPC, no
# solver): process-wide settings a main() applies.
add_library(ik_common allocator_tuning.cc)
add_library(ik::common ALIAS ik_common)
target_include_directories(ik_common PUBLIC ${PROJECT_SOURCE_DIR})

# The release version (common/version.h, generated from project(VERSION)):
# link ik::version to include "common/version.h".
configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/common/version.h
               @ONLY)
add_library(ik_version INTERFACE)
add_library(ik::version ALIAS ik_version)
target_include_directories(ik_version INTERFACE ${PROJECT_BINARY_DIR}/generated)
