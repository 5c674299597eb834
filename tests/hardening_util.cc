// Test support for the hardening tests.
#include "tests/hardening_util.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <thread>

#include "ik/two_bone_solver.h"
#include "server/service/proto_convert.h"
#include "tests/process_util.h"

#ifndef IK_CERT_SCRIPT
#error "IK_CERT_SCRIPT must name tests/make_test_certs.sh"
#endif

namespace ik::testing {
namespace {

constexpr double kUpper = 104.0;
constexpr double kLower = 185.0;
constexpr double kRootX = 1.0;
constexpr double kRootY = -2.0;
// The batch kernel agrees with the scalar solver to this, relative to the
// limb's span (solver/batch_kernel_test.cc).
constexpr double kBatchAgreement = 1e-12;

// Target `index`: an R2 low-discrepancy spread over the disc of radius
// 1.25 * (upper + lower) around the root, so too close, reachable and too
// far all occur.
void TestTarget(std::size_t index, double* x, double* y) {
  constexpr double kG1 = 0.7548776662466927;
  constexpr double kG2 = 0.5698402909980532;
  const auto i = static_cast<double>(index % (std::size_t{1} << 22));
  const double radius =
      1.25 * (kUpper + kLower) * std::fmod(0.5 + kG1 * i, 1.0);
  const double angle = 2.0 * std::numbers::pi * std::fmod(0.5 + kG2 * i, 1.0);
  *x = kRootX + radius * std::cos(angle);
  *y = kRootY + radius * std::sin(angle);
}

}  // namespace

bool StreamRoundTripIsCorrect(
    grpc::ClientReaderWriter<v1::SolveRequest, v1::SolveResponse>* stream,
    std::size_t index) {
  const v1::SolveRequest request = TestSolveRequest(index);
  v1::SolveResponse response;
  return stream->Write(request) && stream->Read(&response) &&
         SolveIsCorrect(request, response);
}

std::string RequestsKey(const std::string& method, const std::string& code) {
  return "ik_rpc_requests_total{code=\"" + code + "\",method=\"" + method +
         "\"}";
}

long VmRssKib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

long MinorFaults(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return -1;
  // The command name (field 2) is parenthesised and may hold spaces; count
  // from the closing parenthesis: state is field 3, minflt field 10.
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream fields(text.substr(close + 1));
  std::string field;
  for (int i = 3; i < 10; ++i) fields >> field;
  long minor_faults = -1;
  fields >> minor_faults;
  return minor_faults;
}

std::shared_ptr<grpc::Channel> OwnChannel(const std::string& address) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(),
                                   args);
}

std::chrono::system_clock::time_point DeadlineIn(
    std::chrono::milliseconds timeout) {
  return std::chrono::system_clock::now() + timeout;
}

bool WaitUntil(const std::function<bool()>& done,
               std::chrono::milliseconds timeout,
               std::chrono::milliseconds interval) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (true) {
    if (done()) return true;
    if (std::chrono::steady_clock::now() >= give_up) return done();
    std::this_thread::sleep_for(interval);
  }
}

void FillTestLimb(v1::Limb2* limb) {
  limb->mutable_root()->set_x(kRootX);
  limb->mutable_root()->set_y(kRootY);
  limb->set_upper_length(kUpper);
  limb->set_lower_length(kLower);
}

v1::SolveRequest TestSolveRequest(std::size_t index) {
  v1::SolveRequest request;
  FillTestLimb(request.mutable_limb());
  request.set_bend(index % 2 == 0 ? v1::BEND_POSITIVE : v1::BEND_NEGATIVE);
  double x = 0.0;
  double y = 0.0;
  TestTarget(index, &x, &y);
  request.mutable_target()->set_x(x);
  request.mutable_target()->set_y(y);
  return request;
}

v1::SolveBatchRequest TestBatchRequest(std::size_t n, std::size_t first) {
  v1::SolveBatchRequest batch;
  FillTestLimb(batch.mutable_limb());
  batch.set_bend(v1::BEND_NEGATIVE);
  batch.mutable_target_x()->Reserve(static_cast<int>(n));
  batch.mutable_target_y()->Reserve(static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i) {
    double x = 0.0;
    double y = 0.0;
    TestTarget(first + i, &x, &y);
    batch.add_target_x(x);
    batch.add_target_y(y);
  }
  return batch;
}

::testing::AssertionResult SolveIsCorrect(const v1::SolveRequest& request,
                                          const v1::SolveResponse& response) {
  v1::SolveResponse expected;
  server::ToProto(SolveTwoBone(server::ToDomain(request.limb()),
                               server::ToDomain(request.target()),
                               server::ToSolveOptions(request)),
                  &expected);
  if (response.SerializeAsString() != expected.SerializeAsString()) {
    return ::testing::AssertionFailure()
           << "answer for target (" << request.target().x() << ", "
           << request.target().y() << ") differs from the solver's:\n"
           << response.DebugString() << "expected:\n"
           << expected.DebugString();
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult BatchIsCorrect(
    const v1::SolveBatchRequest& request,
    const v1::SolveBatchResponse& response, std::size_t stride) {
  const int n = request.target_x_size();
  for (int size : {response.outcome_size(), response.shoulder_angle_size(),
                   response.elbow_angle_size(), response.miss_distance_size(),
                   response.end_x_size(), response.end_y_size()}) {
    if (size != n) {
      return ::testing::AssertionFailure()
             << "an answer array has " << size << " entries for " << n
             << " targets";
    }
  }
  const Limb2 limb = server::ToDomain(request.limb());
  const SolveOptions options = server::ToSolveOptions(request);
  const double span = std::abs(request.limb().root().x()) +
                      std::abs(request.limb().root().y()) +
                      request.limb().upper_length() +
                      request.limb().lower_length();
  const auto near = [](double a, double b, double tolerance) {
    return std::abs(a - b) <= tolerance;
  };
  for (int i = 0; i < n;
       i += static_cast<int>(std::max<std::size_t>(1, stride))) {
    const Solution2 s =
        SolveTwoBone(limb, {request.target_x(i), request.target_y(i)}, options);
    const bool ok =
        response.outcome(i) == server::ToProto(s.outcome) &&
        near(response.shoulder_angle(i), s.pose.shoulder_angle_rad,
             kBatchAgreement * std::numbers::pi) &&
        near(response.elbow_angle(i), s.pose.elbow_angle_rad,
             kBatchAgreement * std::numbers::pi) &&
        near(response.miss_distance(i), s.miss_distance,
             kBatchAgreement * span) &&
        near(response.end_x(i), s.pose.end.x, kBatchAgreement * span) &&
        near(response.end_y(i), s.pose.end.y, kBatchAgreement * span);
    if (!ok) {
      return ::testing::AssertionFailure()
             << "target " << i << " (" << request.target_x(i) << ", "
             << request.target_y(i) << "): outcome " << response.outcome(i)
             << " shoulder " << response.shoulder_angle(i) << " differs from "
             << "the solver's outcome " << server::ToProto(s.outcome)
             << " shoulder " << s.pose.shoulder_angle_rad;
    }
  }
  return ::testing::AssertionSuccess();
}

std::string CertScriptPath() { return IK_CERT_SCRIPT; }

}  // namespace ik::testing
