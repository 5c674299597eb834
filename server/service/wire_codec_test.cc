// CountRepeatedDoubles and CountRepeatedMessages (wire_codec.h) on bytes
// written by protobuf itself and by hand: packed and unpacked entries,
// records of messages, other fields around them, and bytes that do not
// parse.
#include "server/service/wire_codec.h"

#include <optional>
#include <string>
#include <vector>

#include "grpcpp/support/byte_buffer.h"
#include "grpcpp/support/slice.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.pb.h"

namespace ik::server {
namespace {

grpc::ByteBuffer Bytes(const std::string& bytes) {
  grpc::Slice slice(bytes);
  return grpc::ByteBuffer(&slice, 1);
}

// The same bytes in slices of `size` bytes: the count must not depend on
// where gRPC's slices end.
grpc::ByteBuffer Sliced(const std::string& bytes, std::size_t size) {
  std::vector<grpc::Slice> slices;
  for (std::size_t begin = 0; begin < bytes.size(); begin += size) {
    slices.emplace_back(bytes.substr(begin, size));
  }
  return grpc::ByteBuffer(slices.data(), slices.size());
}

constexpr int kTargetX = v1::SolveBatchRequest::kTargetXFieldNumber;

TEST(CountRepeatedDoublesTest, CountsWhatTheParserWouldHold) {
  for (const int n : {0, 1, 16, 1000}) {
    v1::SolveBatchRequest request;
    request.mutable_limb()->set_upper_length(104);
    request.set_tolerance(1e-9);
    for (int i = 0; i < n; ++i) {
      request.add_target_x(i * 0.5);
      request.add_target_y(-i);
    }
    request.add_answer_fields(v1::BATCH_ANSWER_FIELD_ANGLES);
    const std::string bytes = request.SerializeAsString();
    EXPECT_EQ(CountRepeatedDoubles(Bytes(bytes), kTargetX), n);
    EXPECT_EQ(CountRepeatedDoubles(Sliced(bytes, 7), kTargetX), n);
    EXPECT_EQ(CountRepeatedDoubles(Bytes(bytes),
                                   v1::SolveBatchRequest::kTargetYFieldNumber),
              n);
  }
}

TEST(CountRepeatedDoublesTest, AddsPackedRunsAndUnpackedEntries) {
  // target_x as two packed runs (2 and 1 entries) and one unpacked entry,
  // which proto3 parsers concatenate into 4 entries.
  std::string bytes;
  bytes += '\x22';  // field 4, length-delimited
  bytes += '\x10';  // 16 bytes
  bytes += std::string(16, '\0');
  bytes += '\x21';  // field 4, fixed64 (unpacked)
  bytes += std::string(8, '\0');
  bytes += '\x22';
  bytes += '\x08';
  bytes += std::string(8, '\0');
  v1::SolveBatchRequest parsed;
  ASSERT_TRUE(parsed.ParseFromString(bytes));
  ASSERT_EQ(parsed.target_x_size(), 4);
  EXPECT_EQ(CountRepeatedDoubles(Bytes(bytes), kTargetX), 4);
}

TEST(CountRepeatedDoublesTest, BytesThatDoNotParseGiveNoCount) {
  // A packed run of 7 bytes is not whole doubles; a length past the end; a
  // truncated tag.
  for (const std::string& bytes :
       {std::string("\x22\x07") + std::string(7, '\0'),
        std::string("\x22\x10") + std::string(8, '\0'), std::string("\x80")}) {
    EXPECT_EQ(CountRepeatedDoubles(Bytes(bytes), kTargetX), std::nullopt);
  }
}

constexpr int kChains = v1::SolveJointsBatchRequest::kChainsFieldNumber;

TEST(CountRepeatedMessagesTest, CountsWhatTheParserWouldHold) {
  for (const int n : {0, 1, 16, 300}) {
    v1::SolveJointsBatchRequest request;
    for (int i = 0; i < n; ++i) {
      v1::SolveJointsRequest* chain = request.add_chains();
      if (i % 3 == 0) continue;  // an empty chain is a record of 2 bytes
      chain->mutable_target()->set_x(i);
      chain->mutable_root_joint()->mutable_origin()->set_y(-i);
      chain->set_weight(0.5);
    }
    const std::string bytes = request.SerializeAsString();
    EXPECT_EQ(CountRepeatedMessages(Bytes(bytes), kChains), n);
    EXPECT_EQ(CountRepeatedMessages(Sliced(bytes, 5), kChains), n);
  }
}

TEST(CountRepeatedMessagesTest, OtherFieldsAndWireTypesAreNotCounted) {
  std::string bytes;
  bytes += '\x0a';  // field 1, length-delimited: a chain of 2 bytes
  bytes += '\x02';
  bytes += "\x38\x01";  // (its field 7, varint 1)
  bytes += '\x12';      // field 2 (unknown), length-delimited
  bytes += '\x01';
  bytes += '\0';
  bytes += '\x09';  // field 1 as fixed64: not a record
  bytes += std::string(8, '\0');
  bytes += '\x0a';  // another, empty chain
  bytes += '\x00';
  EXPECT_EQ(CountRepeatedMessages(Bytes(bytes), kChains), 2);
  // A record whose length runs past the end: no count.
  EXPECT_EQ(CountRepeatedMessages(Bytes(std::string("\x0a\x05\0")), kChains),
            std::nullopt);
}

}  // namespace
}  // namespace ik::server
