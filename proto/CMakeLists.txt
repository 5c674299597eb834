# Generates the C++ messages and gRPC stubs of proto/ik/v1/ik.proto once, as
# the ik_proto library every layer above the solver links.
set(IK_PROTO_SRC ${CMAKE_CURRENT_SOURCE_DIR}/ik/v1/ik.proto)
set(IK_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(IK_PROTO_GENERATED
    ${IK_PROTO_OUT}/ik/v1/ik.pb.cc ${IK_PROTO_OUT}/ik/v1/ik.pb.h
    ${IK_PROTO_OUT}/ik/v1/ik.grpc.pb.cc ${IK_PROTO_OUT}/ik/v1/ik.grpc.pb.h)

add_custom_command(
  OUTPUT ${IK_PROTO_GENERATED}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${IK_PROTO_OUT}
  COMMAND protobuf::protoc
    --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
    --cpp_out=${IK_PROTO_OUT}
    --grpc_out=${IK_PROTO_OUT}
    --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
    ${IK_PROTO_SRC}
  DEPENDS ${IK_PROTO_SRC} protobuf::protoc gRPC::grpc_cpp_plugin
  COMMENT "Generating C++ and gRPC code from ik/v1/ik.proto")

add_library(ik_proto ${IK_PROTO_GENERATED})
add_library(ik::proto ALIAS ik_proto)
target_include_directories(ik_proto PUBLIC ${IK_PROTO_OUT})
target_link_libraries(ik_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
