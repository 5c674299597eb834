// Request bytes -> message and message -> answer bytes, for the service's raw
// (ByteBuffer) methods.
//
// ikd parses requests itself instead of letting gRPC do it, because gRPC
// 1.51's callback API answers a request that does not parse with
// UNIMPLEMENTED and an empty message, and on a stream reports it to the
// reactor as the client's half-close, so the stream would end OK with the
// bad message and everything after it silently dropped. Parsing here turns
// both into INVALID_ARGUMENT naming the message type.
#ifndef IK_SERVER_WIRE_CODEC_H_
#define IK_SERVER_WIRE_CODEC_H_

#include <cstddef>
#include <optional>

#include "google/protobuf/message.h"
#include "grpcpp/support/byte_buffer.h"
#include "grpcpp/support/status.h"

namespace ik::server {

// Parses `bytes` into `message` (cleared first). OK, or INVALID_ARGUMENT
// "request is not a valid ik.v1.SolveRequest (the bytes do not parse as
// protobuf)". Unknown fields are kept and ignored, as proto3 requires.
grpc::Status ParseRequest(const grpc::ByteBuffer& bytes,
                          google::protobuf::Message* message);

// The number of entries of the repeated double field `field_number` in the
// message `bytes` hold, read from the wire without parsing the message: a
// packed run of L bytes holds L / 8, an unpacked entry one (entries of
// another wire type are unknown fields to the parser, and not counted).
// Nothing is copied; the other fields are skipped. std::nullopt when the
// bytes are not a well-formed message as far as that goes (ParseRequest
// then reports them).
std::optional<std::size_t> CountRepeatedDoubles(const grpc::ByteBuffer& bytes,
                                                int field_number);

// The number of entries of the repeated message field `field_number` in the
// message `bytes` hold, read as CountRepeatedDoubles reads a double array:
// each length-delimited record of that field is one entry (its contents
// skipped, not parsed); entries of another wire type are not counted.
std::optional<std::size_t> CountRepeatedMessages(const grpc::ByteBuffer& bytes,
                                                 int field_number);

// Serializes `message` into `bytes` (replacing what they held). OK, or
// INTERNAL when serialization fails (a message over 2 GiB).
grpc::Status SerializeAnswer(const google::protobuf::Message& message,
                             grpc::ByteBuffer* bytes);

}  // namespace ik::server

#endif  // IK_SERVER_WIRE_CODEC_H_
