// Parsing and serialization for the raw service methods; see wire_codec.h.
#include "server/wire_codec.h"

#include <string>

#include "grpcpp/impl/codegen/proto_utils.h"
#include "grpcpp/support/proto_buffer_reader.h"
#include "grpcpp/support/proto_buffer_writer.h"

namespace ik::server {

grpc::Status ParseRequest(const grpc::ByteBuffer& bytes,
                          google::protobuf::Message* message) {
  message->Clear();
  // The reader consumes its buffer; the copy shares the slices (no bytes are
  // copied).
  grpc::ByteBuffer view(bytes);
  grpc::ProtoBufferReader reader(&view);
  if (!reader.status().ok() || !message->ParseFromZeroCopyStream(&reader)) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "request is not a valid " +
                            std::string(message->GetTypeName()) +
                            " (the bytes do not parse as protobuf)");
  }
  return grpc::Status::OK;
}

grpc::Status SerializeAnswer(const google::protobuf::Message& message,
                             grpc::ByteBuffer* bytes) {
  bytes->Clear();  // the writer appends to an empty buffer only
  bool own_buffer = false;
  const grpc::Status status = grpc::GenericSerialize<grpc::ProtoBufferWriter,
                                                     google::protobuf::Message>(
      message, bytes, &own_buffer);
  return status;
}

}  // namespace ik::server
