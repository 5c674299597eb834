// The limits contract of every batch method, through a real in-process ikd
// (IkdServer) on ephemeral loopback ports, over gRPC and over the HTTP
// gateway: a batch of exactly its cap (--max-batch targets; for chains the
// smaller of --max-batch and --max-chains, each binding in turn) with every
// optional input (limits, stretch, soften, per-target poles; every optional
// field of a chain) and every answer array asked is answered in full; one
// more is refused RESOURCE_EXHAUSTED (HTTP 413) naming the flag that binds
// and the count, not by a transport's size check.
//
// The cap is 20,000 targets (2,000 chains): fast, yet large enough that the
// per-entry bytes, not the limits' 64 KiB of headroom, decide whether a
// message fits.
#include <cmath>
#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include "google/protobuf/descriptor.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "server/server_options.h"
#include "server/service/message_shapes.h"
#include "tests/in_process_service.h"
#include "tests/process_util.h"
#include "tests/service_requests.h"

namespace ik::testing {
namespace {

using google::protobuf::FieldDescriptor;

constexpr std::size_t kMaxBatch = 20'000;
// The cap of the SolveJointsBatch cases: 2,000 chains are 1.1 MB, so the
// per-chain bytes still decide, and the gateway's JSON of that many answers
// stays well within the test client's 10 s receive timeout.
constexpr std::size_t kMaxChains = 2'000;

enum class Method { kSolveBatch, kSolve3Batch, kSolveJointsBatch };
enum class Option { kNone, kLimits, kStretch, kSoften };
enum class Transport { kGrpc, kHttp };
// The flag that caps a SolveJointsBatch case at kMaxChains: --max-chains
// (with --max-batch at kMaxBatch), or --max-batch (with --max-chains at
// kMaxBatch). Target cases are capped by --max-batch.
enum class Binding { kBatchFlag, kChainsFlag };

struct LimitCase {
  Method method;
  Option option;
  bool per_target_poles;  // Solve3Batch only
  Transport transport;
  Binding binding = Binding::kBatchFlag;
};

std::string CaseName(const LimitCase& c) {
  std::string name = c.method == Method::kSolveBatch    ? "SolveBatch"
                     : c.method == Method::kSolve3Batch ? "Solve3Batch"
                                                        : "SolveJointsBatch";
  if (c.per_target_poles) name += "_PerTargetPoles";
  if (c.method == Method::kSolveJointsBatch) {
    name += c.binding == Binding::kChainsFlag ? "_MaxChainsBinds"
                                              : "_MaxBatchBinds";
  }
  switch (c.option) {
    case Option::kNone:
      break;
    case Option::kLimits:
      name += "_Limits";
      break;
    case Option::kStretch:
      name += "_Stretch";
      break;
    case Option::kSoften:
      name += "_Soften";
      break;
  }
  return name + (c.transport == Transport::kGrpc ? "_Grpc" : "_Http");
}

// gtest's name for a failing case, instead of the bytes of the struct.
void PrintTo(const LimitCase& c, std::ostream* out) { *out << CaseName(c); }

// Every batch method with each optional input it takes (limits only on the
// planar limb; stretch and soften exclude each other and limits; chains with
// every optional field but soften, which excludes their elbow_limits, capped
// by either flag), on both transports.
std::vector<LimitCase> AllCases() {
  std::vector<LimitCase> cases;
  for (const Transport transport : {Transport::kGrpc, Transport::kHttp}) {
    for (const Binding binding : {Binding::kBatchFlag, Binding::kChainsFlag}) {
      cases.push_back({Method::kSolveJointsBatch, Option::kNone, false,
                       transport, binding});
    }
    for (const Option option :
         {Option::kNone, Option::kLimits, Option::kStretch, Option::kSoften}) {
      cases.push_back({Method::kSolveBatch, option, false, transport});
      if (option == Option::kLimits) continue;
      for (const bool poles : {false, true}) {
        cases.push_back({Method::kSolve3Batch, option, poles, transport});
      }
    }
  }
  return cases;
}

// Targets of full-precision doubles (so that their JSON is long) on every
// side of the root, reached, too close and beyond reach.
v1::SolveBatchRequest PlanarBatch(std::size_t n, Option option) {
  v1::SolveBatchRequest batch;
  FillPlanarLimb(batch.mutable_limb());
  batch.set_bend(v1::BEND_NEGATIVE);
  batch.set_tolerance(1e-9);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 2.399963229728653 * static_cast<double>(i);
    const double r = 5.123456789 + static_cast<double>(i % 420);
    batch.add_target_x(1.5 + r * std::cos(t));
    batch.add_target_y(-2 + r * std::sin(t));
  }
  if (option == Option::kLimits) {
    v1::JointLimits* limits = batch.mutable_limits();
    limits->set_shoulder_min(-1.0);
    limits->set_shoulder_max(2.0);
    limits->set_elbow_min(-1.5);
    limits->set_elbow_max(0.5);
  }
  if (option == Option::kStretch) {
    batch.mutable_stretch()->set_enabled(true);
    batch.mutable_stretch()->set_max_ratio(1.6);
  }
  if (option == Option::kSoften) batch.set_soften(0.3);
  for (const v1::BatchAnswerField field :
       {v1::BATCH_ANSWER_FIELD_OUTCOME, v1::BATCH_ANSWER_FIELD_ANGLES,
        v1::BATCH_ANSWER_FIELD_END, v1::BATCH_ANSWER_FIELD_MISS_DISTANCE,
        v1::BATCH_ANSWER_FIELD_STRETCH_FACTOR,
        v1::BATCH_ANSWER_FIELD_SOFTEN_DISTANCE}) {
    batch.add_answer_fields(field);
  }
  return batch;
}

v1::Solve3BatchRequest SpatialBatch(std::size_t n, Option option,
                                    bool per_target_poles) {
  v1::Solve3BatchRequest batch = SpreadSolve3Batch(n, per_target_poles);
  batch.set_tolerance(1e-9);
  if (option == Option::kStretch) {
    batch.mutable_stretch()->set_enabled(true);
    batch.mutable_stretch()->set_max_ratio(1.6);
  }
  if (option == Option::kSoften) batch.set_soften(0.3);
  for (int field = v1::BatchAnswerField_MIN + 1;
       field <= v1::BatchAnswerField_MAX; ++field) {
    batch.add_answer_fields(static_cast<v1::BatchAnswerField>(field));
  }
  return batch;
}

// Every chain of `answer`'s `n` has an outcome ik.proto defines and finite
// numbers.
void ExpectChainsComplete(const v1::SolveJointsBatchResponse& answer,
                          std::size_t n) {
  ASSERT_EQ(static_cast<std::size_t>(answer.chains_size()), n);
  for (const v1::SolveJointsResponse& chain : answer.chains()) {
    ASSERT_TRUE(v1::Outcome_IsValid(chain.outcome()) &&
                chain.outcome() != v1::OUTCOME_UNSPECIFIED);
    ASSERT_TRUE(std::isfinite(chain.elbow_angle()) &&
                std::isfinite(chain.end().x()) &&
                std::isfinite(chain.root_correction().w()) &&
                std::isfinite(chain.end_joint().origin().z()));
  }
}

// Every array of `answer` holds `n` entries (stretch_factor only with
// stretch, soften_distance only with soften: empty otherwise, as ik.proto
// says), every outcome is one ik.proto defines and every number is finite.
void ExpectComplete(const google::protobuf::Message& answer, std::size_t n,
                    Option option) {
  const google::protobuf::Descriptor* descriptor = answer.GetDescriptor();
  const google::protobuf::Reflection* reflection = answer.GetReflection();
  for (int f = 0; f < descriptor->field_count(); ++f) {
    const FieldDescriptor* field = descriptor->field(f);
    std::size_t expected = n;
    if (field->name() == "stretch_factor" && option != Option::kStretch) {
      expected = 0;
    }
    if (field->name() == "soften_distance" && option != Option::kSoften) {
      expected = 0;
    }
    const int size = reflection->FieldSize(answer, field);
    ASSERT_EQ(static_cast<std::size_t>(size), expected) << field->name();
    for (int i = 0; i < size; ++i) {
      if (field->cpp_type() == FieldDescriptor::CPPTYPE_ENUM) {
        const int outcome = reflection->GetRepeatedEnumValue(answer, field, i);
        ASSERT_TRUE(v1::Outcome_IsValid(outcome) &&
                    outcome != v1::OUTCOME_UNSPECIFIED)
            << field->name() << "[" << i << "] = " << outcome;
      } else {
        ASSERT_TRUE(
            std::isfinite(reflection->GetRepeatedDouble(answer, field, i)))
            << field->name() << "[" << i << "]";
      }
    }
  }
}

std::string ToJson(const google::protobuf::Message& message) {
  std::string json;
  EXPECT_TRUE(google::protobuf::util::MessageToJsonString(message, &json).ok());
  return json;
}

class BatchLimitsTest : public InProcessServiceTest,
                        public ::testing::WithParamInterface<LimitCase> {
 protected:
  void SetUp() override {
    server::ServerOptions options;
    if (GetParam().method != Method::kSolveJointsBatch) {
      // The chains' cap set low, so that the target methods' own sizes
      // decide the message limits.
      options.max_batch = kMaxBatch;
      options.max_chains = 1;
    } else if (GetParam().binding == Binding::kChainsFlag) {
      options.max_batch = kMaxBatch;
      options.max_chains = kMaxChains;
    } else {
      options.max_batch = kMaxChains;
      options.max_chains = kMaxBatch;
    }
    options.http_listen = "127.0.0.1:0";
    StartServer(options);
  }

  // The most entries the case's batch may hold, and the flag that says so.
  std::size_t cap() const {
    return GetParam().method == Method::kSolveJointsBatch ? kMaxChains
                                                          : kMaxBatch;
  }
  std::string binding_flag() const {
    return GetParam().binding == Binding::kChainsFlag ? "--max-chains"
                                                      : "--max-batch";
  }

  // Sends `request` as the case's transport says: `method` over gRPC, or
  // its JSON to `route`. Returns the status (HTTP: the error body's code and
  // message, and the HTTP status in `http_status`) and fills `answer`.
  template <typename Request, typename Response>
  grpc::Status Send(const Request& request,
                    UnaryMethod<Request, Response> method,
                    const std::string& route, Response* answer,
                    int* http_status) {
    if (GetParam().transport == Transport::kGrpc) {
      *http_status = 0;
      return (stub_.get()->*method)(Context().get(), request, answer);
    }
    const HttpResponse http =
        HttpRequest(server_->http_address(), "POST", route, ToJson(request));
    *http_status = http.status;
    if (http.status == 200) {
      EXPECT_TRUE(
          google::protobuf::util::JsonStringToMessage(http.body, answer).ok())
          << http.body.substr(0, 200);
      return grpc::Status::OK;
    }
    const nlohmann::json error =
        nlohmann::json::parse(http.body, nullptr, false);
    if (!error.is_object() || !error.contains("code") ||
        !error.contains("message")) {
      return grpc::Status(grpc::StatusCode::UNKNOWN,
                          "not an error body: " + http.body.substr(0, 200));
    }
    const std::string code = error["code"].get<std::string>();
    return grpc::Status(code == "RESOURCE_EXHAUSTED"
                            ? grpc::StatusCode::RESOURCE_EXHAUSTED
                            : grpc::StatusCode::UNKNOWN,
                        code + ": " + error["message"].get<std::string>());
  }

  // The case's batch of `n` targets, sent; its status, its answer checked
  // complete when OK.
  grpc::Status SendBatch(std::size_t n, int* http_status) {
    const LimitCase& c = GetParam();
    if (c.method == Method::kSolveBatch) {
      v1::SolveBatchResponse answer;
      const grpc::Status status =
          Send(PlanarBatch(n, c.option), &v1::IkService::Stub::SolveBatch,
               std::string(server::kSolveBatchShape.http_route), &answer,
               http_status);
      if (status.ok()) ExpectComplete(answer, n, c.option);
      return status;
    }
    if (c.method == Method::kSolveJointsBatch) {
      v1::SolveJointsBatchResponse answer;
      const grpc::Status status =
          Send(SpreadSolveJointsBatch(n, /*every_option=*/true),
               &v1::IkService::Stub::SolveJointsBatch,
               std::string(server::kSolveJointsBatchShape.http_route), &answer,
               http_status);
      if (status.ok()) ExpectChainsComplete(answer, n);
      return status;
    }
    v1::Solve3BatchResponse answer;
    const grpc::Status status =
        Send(SpatialBatch(n, c.option, c.per_target_poles),
             &v1::IkService::Stub::Solve3Batch,
             std::string(server::kSolve3BatchShape.http_route), &answer,
             http_status);
    if (status.ok()) ExpectComplete(answer, n, c.option);
    return status;
  }
};

TEST_P(BatchLimitsTest, ExactlyTheCapWithEveryArrayIsAnsweredInFull) {
  int http_status = 0;
  const grpc::Status status = SendBatch(cap(), &http_status);
  ASSERT_TRUE(status.ok()) << status.error_code() << ": "
                           << status.error_message();
  if (GetParam().transport == Transport::kHttp) {
    EXPECT_EQ(http_status, 200);
  }
}

TEST_P(BatchLimitsTest, OneMoreIsRefusedNamingTheBindingFlagAndTheCount) {
  int http_status = 0;
  const grpc::Status status = SendBatch(cap() + 1, &http_status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  const std::string message =
      "batch of " + std::to_string(cap() + 1) +
      (GetParam().method == Method::kSolveJointsBatch ? " chains"
                                                      : " targets") +
      " exceeds the server's " + binding_flag() + " of " +
      std::to_string(cap());
  if (GetParam().transport == Transport::kGrpc) {
    EXPECT_EQ(status.error_message(), message);
  } else {
    EXPECT_EQ(http_status, 413);
    EXPECT_EQ(status.error_message(), "RESOURCE_EXHAUSTED: " + message);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryMethodAndOption, BatchLimitsTest,
                         ::testing::ValuesIn(AllCases()),
                         [](const auto& param_info) {
                           return CaseName(param_info.param);
                         });

// The receive limit is sized for the largest method's request at its cap
// (here a SolveJointsBatch of 10,000 chains, the default --max-chains, with
// every field set: 5.5 MB), so a planar batch several times --max-batch, or
// a batch of small chains, passes gRPC's size check: ikd counts its targets
// (the chains' records) on the wire and refuses it naming the flag that
// binds, before parsing it.
class WireCountTest : public InProcessServiceTest {
 protected:
  void SetUp() override {
    server::ServerOptions options;
    options.max_batch = kMaxBatch;
    StartServer(options);
  }
};

TEST_F(WireCountTest, PlanarBatchThreeTimesMaxBatchIsRefusedNamingTheCount) {
  const v1::SolveBatchRequest batch = PlanarBatch(3 * kMaxBatch, Option::kNone);
  v1::SolveBatchResponse answer;
  const grpc::Status status = SolveBatch(batch, &answer);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(status.error_message(),
            "batch of 60000 targets exceeds the server's --max-batch of 20000");
}

TEST_F(WireCountTest, BatchOfEmptyChainsOverTheCapIsRefusedNamingTheCount) {
  v1::SolveJointsBatchRequest batch;
  for (std::size_t i = 0; i < 2 * kMaxBatch; ++i) batch.add_chains();
  v1::SolveJointsBatchResponse answer;
  const grpc::Status status =
      stub_->SolveJointsBatch(Context().get(), batch, &answer);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(status.error_message(),
            "batch of 40000 chains exceeds the server's --max-chains of "
            "10000");
}

}  // namespace
}  // namespace ik::testing
