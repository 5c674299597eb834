# Generates C++ messages and gRPC stubs once per .proto file.
#
# ik_proto_library(TARGET ROOT FILES...) compiles FILES (relative to ROOT) into
# a library whose generated headers are included as "ik/v1/ik.pb.h" etc.
function(ik_proto_library target root)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${target}_gen)
  set(generated)
  set(sources)
  foreach(file ${ARGN})
    string(REGEX REPLACE "\\.proto$" "" stem ${file})
    list(APPEND generated ${out}/${stem}.pb.cc ${out}/${stem}.pb.h
         ${out}/${stem}.grpc.pb.cc ${out}/${stem}.grpc.pb.h)
    list(APPEND sources ${root}/${file})
  endforeach()
  add_custom_command(
    OUTPUT ${generated}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND protobuf::protoc --proto_path=${root} --cpp_out=${out}
            --grpc_out=${out}
            --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
            ${ARGN}
    WORKING_DIRECTORY ${root}
    DEPENDS ${sources} protobuf::protoc gRPC::grpc_cpp_plugin
    COMMENT "Generating C++ and gRPC code for ${target}")
  add_library(${target} ${generated})
  # protoc's output is not ours to warn about (ik_project_warnings).
  set_target_properties(${target} PROPERTIES IK_GENERATED_CODE TRUE)
  target_include_directories(${target} PUBLIC ${out})
  target_link_libraries(${target} PUBLIC protobuf::libprotobuf gRPC::grpc++)
endfunction()

# The ikd API and the standard health protocol's client stubs.
ik_proto_library(ik_proto ${CMAKE_CURRENT_SOURCE_DIR}
                 ik/v1/ik.proto grpc/health/v1/health.proto)
add_library(ik::proto ALIAS ik_proto)
