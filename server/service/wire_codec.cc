// Parsing and serialization for the raw service methods; see wire_codec.h.
#include "server/service/wire_codec.h"

#include <cstdint>
#include <string>

#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/wire_format_lite.h"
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

namespace {

// What the entries of a counted repeated field are.
enum class Entries { kDoubles, kMessages };

// CountRepeatedDoubles and CountRepeatedMessages: one walk over the fields.
std::optional<std::size_t> CountEntries(const grpc::ByteBuffer& bytes,
                                        int field_number, Entries entries) {
  using google::protobuf::internal::WireFormatLite;
  grpc::ByteBuffer view(bytes);  // shares the slices, as in ParseRequest
  grpc::ProtoBufferReader reader(&view);
  if (!reader.status().ok()) return std::nullopt;
  google::protobuf::io::CodedInputStream input(&reader);
  const bool doubles = entries == Entries::kDoubles;
  std::size_t count = 0;
  // ReadTag returns 0 at the end of the bytes, or when they are malformed.
  while (const std::uint32_t tag = input.ReadTag()) {
    if (WireFormatLite::GetTagFieldNumber(tag) == field_number) {
      const WireFormatLite::WireType type = WireFormatLite::GetTagWireType(tag);
      if (type == WireFormatLite::WIRETYPE_LENGTH_DELIMITED) {
        std::uint32_t length = 0;
        if (!input.ReadVarint32(&length) ||
            (doubles && length % sizeof(double) != 0) ||
            !input.Skip(static_cast<int>(length))) {
          return std::nullopt;
        }
        count += doubles ? length / sizeof(double) : 1;
        continue;
      }
      if (doubles && type == WireFormatLite::WIRETYPE_FIXED64) ++count;
    }
    if (!WireFormatLite::SkipField(&input, tag)) return std::nullopt;
  }
  if (!input.ConsumedEntireMessage()) return std::nullopt;
  return count;
}

}  // namespace

std::optional<std::size_t> CountRepeatedDoubles(const grpc::ByteBuffer& bytes,
                                                int field_number) {
  return CountEntries(bytes, field_number, Entries::kDoubles);
}

std::optional<std::size_t> CountRepeatedMessages(const grpc::ByteBuffer& bytes,
                                                 int field_number) {
  return CountEntries(bytes, field_number, Entries::kMessages);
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
