// The batch message tables (message_shapes.h) against ik.proto and against
// real messages: each table lists every array of its messages; the largest
// request and answer of each method, built through reflection
// (tests/largest_messages.h), are exactly the table's size and fit the gRPC
// limits and the HTTP body limits, one target (chain) over its cap included;
// each method is sized at the cap of its own flag (--max-batch for targets,
// min(--max-batch, --max-chains) for chains).
#include "server/service/message_shapes.h"

#include <algorithm>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <set>
#include <string>

#include "google/protobuf/descriptor.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "server/gateway/http_gateway.h"
#include "server/server_limits.h"
#include "tests/largest_messages.h"

namespace ik::server {
namespace {

using google::protobuf::FieldDescriptor;

// Limits under which every method's cap is `n` entries.
constexpr BatchLimits EveryCapAt(std::size_t n) {
  return {.max_batch = n, .max_chains = n};
}

// Batch sizes to check: empty, one, either side of a length varint's first
// byte boundary (16 doubles = 128 bytes), the tests' --max-batch values and
// one large enough that the per-target bytes dwarf the headroom.
constexpr std::size_t kTargetCounts[] = {0,  1,     15,     16,
                                         64, 1'000, 20'000, 1 << 18};

// The most chains of a SolveJointsBatch message built for real here (a
// chain takes ~1.5 KB in memory): beyond it the size is that many times one
// chain's record, exactly, since the message is nothing but identical
// records (FillLargest fills every chain alike).
constexpr std::size_t kLargestChainsBuilt = 20'000;

// Whether `message` is a batch of records (a repeated message and nothing
// else), as SolveJointsBatchRequest and its answer are.
bool IsBatchOfRecords(std::string_view message) {
  const google::protobuf::Descriptor* descriptor =
      google::protobuf::DescriptorPool::generated_pool()->FindMessageTypeByName(
          std::string(message));
  return descriptor != nullptr && descriptor->field_count() == 1 &&
         descriptor->field(0)->is_repeated() &&
         descriptor->field(0)->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE;
}

std::size_t LargestBytes(std::string_view message, std::size_t targets) {
  if (targets > kLargestChainsBuilt && IsBatchOfRecords(message)) {
    return targets * LargestBytes(message, 1);
  }
  const std::unique_ptr<google::protobuf::Message> largest =
      testing::LargestMessage(message, targets);
  EXPECT_NE(largest, nullptr) << message;
  return largest == nullptr ? 0 : largest->ByteSizeLong();
}

class MessageShapesTest : public ::testing::TestWithParam<const BatchShape*> {
 protected:
  const BatchShape& shape() const { return *GetParam(); }
};

// The repeated fields of `message`, but answer_fields (a request's list of
// BatchAnswerField, not one entry per target), as "name=number".
std::set<std::string> PerTargetFieldsInProto(std::string_view message) {
  const google::protobuf::Descriptor* descriptor =
      google::protobuf::DescriptorPool::generated_pool()->FindMessageTypeByName(
          std::string(message));
  EXPECT_NE(descriptor, nullptr) << message;
  std::set<std::string> fields;
  if (descriptor == nullptr) return fields;
  for (int f = 0; f < descriptor->field_count(); ++f) {
    const FieldDescriptor* field = descriptor->field(f);
    if (!field->is_repeated() ||
        field->enum_type() == v1::BatchAnswerField_descriptor()) {
      continue;
    }
    fields.insert(field->name() + "=" + std::to_string(field->number()));
  }
  return fields;
}

std::set<std::string> PerTargetFieldsInTable(const MessageShape& message) {
  std::set<std::string> fields;
  for (const PerTargetArray& array : message.arrays) {
    fields.insert(std::string(array.name) + "=" +
                  std::to_string(array.field_number));
  }
  return fields;
}

TEST_P(MessageShapesTest, TablesListEveryPerTargetArrayOfTheProto) {
  EXPECT_EQ(PerTargetFieldsInTable(shape().request),
            PerTargetFieldsInProto(shape().request.name));
  EXPECT_EQ(PerTargetFieldsInTable(shape().answer),
            PerTargetFieldsInProto(shape().answer.name));
  // The service names each method as ik.proto does.
  const google::protobuf::ServiceDescriptor* service =
      google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(
          "ik.v1.IkService");
  ASSERT_NE(service, nullptr);
  const google::protobuf::MethodDescriptor* method =
      service->FindMethodByName(std::string(shape().method));
  ASSERT_NE(method, nullptr) << shape().method;
  EXPECT_EQ(method->input_type()->full_name(), shape().request.name);
  EXPECT_EQ(method->output_type()->full_name(), shape().answer.name);
}

TEST_P(MessageShapesTest, LargestRequestIsTheTablesSizeAndFitsTheReceiveLimit) {
  for (const std::size_t n : kTargetCounts) {
    SCOPED_TRACE(n);
    const std::size_t bytes = LargestBytes(shape().request.name, n);
    EXPECT_EQ(bytes, MaxMessageBytes(shape().request, n));
    EXPECT_LE(bytes, MaxReceiveMessageBytes(EveryCapAt(n)));
    // One target over its cap still reaches ikd, to be refused naming the
    // flag rather than by gRPC's message-size check.
    EXPECT_LE(LargestBytes(shape().request.name, n + 1),
              MaxReceiveMessageBytes(EveryCapAt(n)));
  }
}

TEST_P(MessageShapesTest, LargestAnswerIsTheTablesSizeAndFitsTheSendLimit) {
  for (const std::size_t n : kTargetCounts) {
    SCOPED_TRACE(n);
    const std::size_t bytes = LargestBytes(shape().answer.name, n);
    EXPECT_EQ(bytes, MaxMessageBytes(shape().answer, n));
    EXPECT_LE(bytes, MaxSendMessageBytes(EveryCapAt(n)));
  }
}

// A chain's JSON bound (kSolveJointsRequestJsonBytes) holds the real
// largest chain's JSON, with little to spare.
TEST(JsonBoundsTest, TheLargestChainFitsItsJsonBound) {
  const std::unique_ptr<google::protobuf::Message> largest =
      testing::LargestMessage("ik.v1.SolveJointsRequest", 0);
  ASSERT_NE(largest, nullptr);
  std::string json;
  ASSERT_TRUE(
      google::protobuf::util::MessageToJsonString(*largest, &json).ok());
  EXPECT_LE(json.size(), kSolveJointsRequestJsonBytes);
  EXPECT_GE(json.size(), kSolveJointsRequestJsonBytes * 3 / 4) << json;
}

TEST_P(MessageShapesTest, LargestJsonRequestFitsTheHttpBodyLimit) {
  for (const std::size_t n : {std::size_t{0}, std::size_t{1},
                              std::size_t{1'000}, std::size_t{20'000}}) {
    SCOPED_TRACE(n);
    for (const std::size_t targets : {n, n + 1}) {
      const std::unique_ptr<google::protobuf::Message> largest =
          testing::LargestMessage(shape().request.name, targets);
      ASSERT_NE(largest, nullptr);
      std::string json;
      ASSERT_TRUE(
          google::protobuf::util::MessageToJsonString(*largest, &json).ok());
      EXPECT_LE(json.size(), HttpBodyLimit(shape().http_route, EveryCapAt(n)))
          << targets;
    }
  }
}

// The gateway finds a route's limit by its path: the batch route and its
// single-call twin ("/v1/solve3" for "/v1/solve3:batch") share it.
TEST_P(MessageShapesTest, BothRoutesOfTheMethodHaveItsBodyLimit) {
  const std::string_view route = shape().http_route;
  ASSERT_TRUE(route.ends_with(":batch")) << route;
  const std::string_view single = route.substr(0, route.size() - 6);
  for (const std::size_t n : {std::size_t{1}, std::size_t{20'000}}) {
    EXPECT_EQ(HttpBodyLimit(route, EveryCapAt(n)),
              MaxHttpBodyBytes(shape(), n));
    EXPECT_EQ(HttpBodyLimit(single, EveryCapAt(n)),
              MaxHttpBodyBytes(shape(), n));
  }
}

// A target method's routes follow --max-batch alone; the chains' routes the
// smaller of --max-batch and --max-chains.
TEST_P(MessageShapesTest, BodyLimitIsAtTheMethodsOwnCap) {
  const bool chains = shape().cap == EntryCap::kMaxChains;
  EXPECT_EQ(
      HttpBodyLimit(shape().http_route, {.max_batch = 1'000, .max_chains = 10}),
      MaxHttpBodyBytes(shape(), chains ? 10 : 1'000));
  EXPECT_EQ(
      HttpBodyLimit(shape().http_route, {.max_batch = 10, .max_chains = 1'000}),
      MaxHttpBodyBytes(shape(), 10));
}

// A path outside the API reads no body: the limit is the headroom alone.
TEST(HttpBodyLimitTest, OtherPathsGetTheHeadroomOnly) {
  for (const std::string_view path :
       {"/", "/healthz", "/v1/", "/v1/solve:batchx", "/v1/solve3:", "/nope"}) {
    EXPECT_EQ(HttpBodyLimit(path, BatchLimits{}), 64u * 1024) << path;
  }
}

INSTANTIATE_TEST_SUITE_P(BatchMethods, MessageShapesTest,
                         ::testing::ValuesIn(kBatchShapes),
                         [](const auto& param_info) {
                           return std::string(param_info.param->method);
                         });

// The largest answer of any method, built for real with every array, fits the
// send limit, which is sized for it (not "unlimited"): the slack is the
// headroom. The same for requests and the receive limit.
TEST(MessageLimitsTest, LimitsHoldTheLargestMessagesWithLittleToSpare) {
  for (const std::size_t n : kTargetCounts) {
    SCOPED_TRACE(n);
    std::size_t request_bytes = 0;
    std::size_t answer_bytes = 0;
    for (const BatchShape* shape : kBatchShapes) {
      request_bytes =
          std::max(request_bytes, LargestBytes(shape->request.name, n));
      answer_bytes =
          std::max(answer_bytes, LargestBytes(shape->answer.name, n));
    }
    const BatchLimits limits = EveryCapAt(n);
    EXPECT_LE(answer_bytes, MaxSendMessageBytes(limits));
    EXPECT_LE(MaxSendMessageBytes(limits) - answer_bytes,
              kMessageHeadroomBytes);
    EXPECT_LE(request_bytes, MaxReceiveMessageBytes(limits));
    EXPECT_LE(MaxReceiveMessageBytes(limits) - request_bytes,
              kMessageHeadroomBytes);
  }
  // At the largest --max-batch (with the default --max-chains), and at the
  // largest --max-chains (with --max-batch as large), both limits still fit
  // gRPC's int.
  for (const BatchLimits limits : {BatchLimits{.max_batch = MaxBatchLimit()},
                                   BatchLimits{.max_batch = MaxChainsLimit(),
                                   .max_chains = MaxChainsLimit()}}) {
    EXPECT_LE(MaxSendMessageBytes(limits), static_cast<std::size_t>(INT_MAX));
    EXPECT_LE(MaxReceiveMessageBytes(limits),
              static_cast<std::size_t>(INT_MAX));
  }
}

// Target methods are capped by --max-batch alone; SolveJointsBatch by the
// smaller of --max-batch and --max-chains, named as the flag that binds
// (--max-chains when they are equal).
TEST(BindingCapTest, EachMethodNamesTheFlagThatBinds) {
  const BatchLimits chains_smaller{.max_batch = 1'000, .max_chains = 10};
  const BatchLimits batch_smaller{.max_batch = 10, .max_chains = 1'000};
  const BatchLimits equal{.max_batch = 10, .max_chains = 10};
  for (const BatchShape* shape : {&kSolveBatchShape, &kSolve3BatchShape}) {
    EXPECT_EQ(shape->cap, EntryCap::kMaxBatch);
    EXPECT_EQ(BindingCapOf(*shape, chains_smaller).entries, 1'000u);
    EXPECT_EQ(BindingCapOf(*shape, chains_smaller).flag, "--max-batch");
    EXPECT_EQ(BindingCapOf(*shape, batch_smaller).entries, 10u);
  }
  EXPECT_EQ(kSolveJointsBatchShape.cap, EntryCap::kMaxChains);
  EXPECT_EQ(BindingCapOf(kSolveJointsBatchShape, chains_smaller).entries, 10u);
  EXPECT_EQ(BindingCapOf(kSolveJointsBatchShape, chains_smaller).flag,
            "--max-chains");
  EXPECT_EQ(BindingCapOf(kSolveJointsBatchShape, batch_smaller).entries, 10u);
  EXPECT_EQ(BindingCapOf(kSolveJointsBatchShape, batch_smaller).flag,
            "--max-batch");
  EXPECT_EQ(BindingCapOf(kSolveJointsBatchShape, equal).flag, "--max-chains");
}

// At the defaults (1,000,000 targets, 10,000 chains) the largest request and
// answer are a Solve3Batch's (48 B and 81 B per target): the chains' 547 B
// and 567 B are counted at 10,000 entries only.
TEST(MessageLimitsTest, DefaultLimitsAreSizedByTheSpatialTargets) {
  const BatchLimits defaults;
  EXPECT_EQ(MaxReceiveMessageBytes(defaults),
            MaxMessageBytes(kSolve3BatchShape.request, 1'000'000) +
                kMessageHeadroomBytes);
  EXPECT_EQ(MaxSendMessageBytes(defaults),
            MaxMessageBytes(kSolve3BatchShape.answer, 1'000'000) +
                kMessageHeadroomBytes);
  EXPECT_GT(MaxReceiveMessageBytes(defaults),
            MaxMessageBytes(kSolveJointsBatchShape.request, 10'000));
  EXPECT_EQ(LargestRequestBytesPerEntry(EntryCap::kMaxBatch), 48u);
  EXPECT_EQ(LargestAnswerBytesPerEntry(EntryCap::kMaxBatch), 81u);
  EXPECT_EQ(LargestRequestBytesPerEntry(EntryCap::kMaxChains),
            BytesPerTarget(kSolveJointsBatchShape.request));
  EXPECT_EQ(LargestAnswerBytesPerEntry(EntryCap::kMaxChains),
            BytesPerTarget(kSolveJointsBatchShape.answer));
  // --max-chains larger than --max-batch: the chains are capped at
  // --max-batch, and the limits with them.
  EXPECT_EQ(MaxReceiveMessageBytes({.max_batch = 100, .max_chains = 1'000}),
            MaxMessageBytes(kSolveJointsBatchShape.request, 100) +
                kMessageHeadroomBytes);
}

TEST(WireBytesTest, VarintAndTagBytesAreTheWireFormats) {
  EXPECT_EQ(VarintBytes(0), 1u);
  EXPECT_EQ(VarintBytes(127), 1u);
  EXPECT_EQ(VarintBytes(128), 2u);
  EXPECT_EQ(VarintBytes(std::size_t{1} << 28), 5u);
  EXPECT_EQ(VarintBytes(static_cast<std::uint64_t>(-1)), 10u);
  EXPECT_EQ(TagBytes(15), 1u);
  EXPECT_EQ(TagBytes(16), 2u);
}

}  // namespace
}  // namespace ik::server
