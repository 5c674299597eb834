// libFuzzer target: arbitrary bytes as ik.v1 requests through HandleSolve,
// HandleSolveBatch, HandleSolve3, HandleSolve3Batch, HandleSolveJoints and
// HandleSolveJointsBatch, the validate -> solve -> respond path every gRPC
// call takes, checking each answer against the API's promises (docs/api.md,
// "Outcomes" and "Bad input"; ik.proto) rather than against the solver's own
// arithmetic.
//
// Input: byte 0 selects the method and, for a batch, the server's limit;
// the rest is the serialized request. A batch with answer_fields is also
// solved without them: its asked arrays must equal that full answer's and
// the others be empty; the full answer then meets every other check.
//   byte0 & 1 == 0: SolveRequest.
//   byte0 & 1 == 1: SolveBatchRequest with max_batch = byte0 >> 1, or
//                   kMaxBatch when that is 0.
// for byte0 below 0xF0, and for the spatial methods
//   byte0 == 0xF0:  Solve3Request through HandleSolve3;
//   byte0 == 0xF2:  SolveJointsRequest through HandleSolveJoints;
//   byte0 odd:      Solve3BatchRequest through HandleSolve3Batch with
//                   max_batch = (byte0 - 0xF0) >> 1 (0xF3 is 1, 0xFF is 7),
//                   or kMaxBatch for 0xF1; checked as FuzzSolveBatch is,
//                   each target as one Solve3 answer (no bend_normal);
//   byte0 even from 0xF4: SolveJointsBatchRequest through
//                   HandleSolveJointsBatch with max_batch = (byte0 - 0xF4)
//                   >> 1 (0xF6 is 1, 0xFE is 5), or kMaxBatch for 0xF4;
//                   refused exactly when over the limit or when a chain
//                   alone is, each chain's answer SolveJoints' own.
// So a planar batch's max_batch is at most 119; every seed written before
// the spatial modes keeps its meaning (none used a byte of 0xF0 or more).
// Bytes that do not parse are skipped: gRPC refuses them before any handler.
//
// A broken promise prints what broke and the request, then traps, so
// libFuzzer saves the input as a crash file.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "grpcpp/support/status.h"
#include "ik/two_bone_solver.h"
#include "ik/v1/ik.pb.h"
#include "server/service/solve_3d_handlers.h"
#include "server/service/solve_handlers.h"
#include "server/service/solve_joints_handlers.h"

namespace ik::fuzz {
namespace {

// The fuzzer's batch limit: big enough for many chunks of the kernel's
// 256-target loops, small enough that no input allocates much.
constexpr std::size_t kMaxBatch = 4096;

// The spatial methods' selector bytes (see the file comment): 0xF0 and up,
// which no planar seed uses; the odd ones are Solve3Batch, the even ones
// from 0xF4 SolveJointsBatch.
constexpr std::uint8_t kSelectSpatialFirst = 0xF0;
constexpr std::uint8_t kSelectSolve3 = 0xF0;
constexpr std::uint8_t kSelectSolveJoints = 0xF2;
constexpr std::uint8_t kSelectSolveJointsBatch = 0xF4;

constexpr double kPi = std::numbers::pi;
constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
// Rounding allowance in units of epsilon times the problem's size. The
// solver's error is a few epsilon (reached ends land within ~1e-15 of the
// limb length); 64 leaves room for libm and libmvec differences
// without hiding a real mistake, which is at least ~1e-9 of the size.
constexpr double kSlackUlps = 64;

// The rounding allowance for positions of a problem of `size` (|root| +
// bone lengths): kSlackUlps epsilons of it, and as many steps of the double
// grid below the smallest normal, whose spacing is denorm_min whatever the
// size (a subnormal limb's closed-form end and its forward kinematics differ
// by such a step).
double PoseSlack(double size) {
  return kSlackUlps *
         (kEpsilon * size + std::numeric_limits<double>::denorm_min());
}

// The request being checked, printed when a check fails.
const google::protobuf::Message* g_request = nullptr;

[[noreturn]] void Fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "\nsolve_request_fuzzer: broken promise: %s\n%s\n", what,
               detail.c_str());
  if (g_request != nullptr) {
    std::fprintf(stderr, "request:\n%s\n", g_request->DebugString().c_str());
  }
  std::fflush(stderr);
  __builtin_trap();
}

std::string Show(std::initializer_list<std::pair<const char*, double>> values) {
  std::string text;
  char buffer[64];
  for (const auto& [name, value] : values) {
    std::snprintf(buffer, sizeof buffer, "%s=%.17g ", name, value);
    text += buffer;
  }
  return text;
}

#define IK_FUZZ_CHECK(condition, ...)        \
  do {                                       \
    if (!(condition)) {                      \
      Fail(#condition, Show({__VA_ARGS__})); \
    }                                        \
  } while (false)

bool IsBounded(double value) {
  return std::isfinite(value) && std::abs(value) <= kMaxMagnitude;
}

// Validity as docs/api.md "Bad input" states it, written independently of
// request_validation.cc so the two can disagree.
bool IsValidLimb(const v1::Limb2& limb) {
  return IsBounded(limb.root().x()) && IsBounded(limb.root().y()) &&
         limb.upper_length() > 0 && IsBounded(limb.upper_length()) &&
         limb.lower_length() > 0 && IsBounded(limb.lower_length());
}

bool IsValidCommon(const v1::Limb2& limb, int bend, double tolerance) {
  return IsValidLimb(limb) && v1::Bend_IsValid(bend) && tolerance >= 0 &&
         IsBounded(tolerance);
}

// Stretch and soften each on its own, as ik.proto states them for every
// method that has them: max_ratio finite and >= 1 when enabled, soften in
// [0, 1].
template <typename Request>
bool IsValidStretchAndSoften(const Request& request) {
  if (request.stretch().enabled() &&
      !(std::isfinite(request.stretch().max_ratio()) &&
        request.stretch().max_ratio() >= 1)) {
    return false;
  }
  return request.soften() >= 0 && request.soften() <= 1;
}

// Joint limits, stretch and soften as ik.proto states them: bounds finite in
// [-pi, pi] with min <= max; max_ratio finite and >= 1 when enabled; soften
// in [0, 1]; at most one of the three in effect.
template <typename Request>
bool IsValidShaping(const Request& request) {
  const bool limited = request.has_limits();
  if (limited) {
    const v1::JointLimits& l = request.limits();
    for (double bound :
         {l.shoulder_min(), l.shoulder_max(), l.elbow_min(), l.elbow_max()}) {
      if (!(bound >= -kPi && bound <= kPi)) return false;
    }
    if (!(l.shoulder_min() <= l.shoulder_max()) ||
        !(l.elbow_min() <= l.elbow_max())) {
      return false;
    }
  }
  if (!IsValidStretchAndSoften(request)) return false;
  const bool stretched = request.stretch().enabled();
  const bool softened = request.soften() != 0;
  return int(limited) + int(stretched) + int(softened) <= 1;
}

// The outcome table of docs/api.md "Outcomes" in unscaled units; the first
// matching row wins.
v1::Outcome Rule(double d, double s, double f, double tol) {
  if (d <= tol) return v1::TARGET_AT_ROOT;
  if (d > s + tol) return v1::TOO_FAR;
  if (d < f - tol) return v1::TOO_CLOSE;
  if (std::min(std::abs(d - s), std::abs(d - f)) <= tol) {
    return v1::REACHED_SINGULAR;
  }
  return v1::REACHED;
}

// True when `outcome` is the table's answer for some distance within `slack`
// of `d`: every zone is an interval of d, so the ends of the window and the
// zone boundaries inside it (and their neighbours) cover every answer.
bool OutcomeFits(v1::Outcome outcome, double d, double s, double f, double tol,
                 double slack) {
  const double lo = d - slack, hi = d + slack;
  double points[] = {lo, d, hi, tol, s + tol, f - tol, s - tol, f + tol, s, f};
  for (double p : points) {
    if (p < lo || p > hi) continue;
    for (double q :
         {std::nextafter(p, -INFINITY), p, std::nextafter(p, INFINITY)}) {
      if (Rule(q, s, f, tol) == outcome) return true;
    }
  }
  return false;
}

// Distance between two angles on the circle.
double AngleGap(double a, double b) {
  return std::abs(std::remainder(a - b, 2 * kPi));
}

// One answer (a Solve pose or one batch entry) against the promises.
struct Answer {
  v1::Outcome outcome;
  double shoulder, elbow;
  double end_x, end_y;
  double miss;
  double stretch_factor = 1;
  double soften_distance = 0;
};

struct Problem {
  double root_x = 0, root_y = 0, upper = 0, lower = 0;
  double target_x = 0, target_y = 0;  // per target in a batch
  double tolerance = 0;               // as requested; 0 = default
  double bend_sign = 1;
  double reference_rad = 0;  // shoulder of TARGET_AT_ROOT
  // Reach shaping (validated: at most one in effect).
  const v1::JointLimits* limits = nullptr;  // null = none
  double max_ratio = 0;                     // 0 = stretch off
  double soften = 0;                        // 0 = off
};

// The soft-IK aim distance of ik.proto's SolveRequest.soften, written from
// its formula (not from solver/reach_shaping.cc).
double SoftAim(double d, double s, double soften) {
  const double da = soften * s, ds = s - da;
  if (soften == 0 || d <= ds) return d;
  return ds + da * (1 - std::exp(-(d - ds) / da));
}

// Within [lo, hi] allowing the API's 1e-12 rad slack; shoulders wrap.
bool WithinBounds(double angle, double lo, double hi, bool wraps) {
  constexpr double kSlack = 1e-12;
  if (angle >= lo - kSlack && angle <= hi + kSlack) return true;
  return wraps && (angle - 2 * kPi >= lo - kSlack) &&
         (angle - 2 * kPi <= hi + kSlack);
}

// bend_sign 0: either bend may come back (joint limits may pick the other).
void CheckAngles(double shoulder, double elbow, double bend_sign) {
  IK_FUZZ_CHECK(shoulder > -kPi && shoulder <= kPi, {"shoulder", shoulder});
  IK_FUZZ_CHECK(elbow >= -kPi && elbow <= kPi, {"elbow", elbow});
  // Every pose but the opposite-bend one keeps the requested bend's sign.
  IK_FUZZ_CHECK(elbow * bend_sign >= 0, {"elbow", elbow},
                {"bend_sign", bend_sign});
}

// An answer to a request with limits, stretch or soften: the promises that
// hold whatever the shaping, plus each option's own.
void CheckShapedAnswer(const Problem& p, const Answer& a);

void CheckAnswer(const Problem& p, const Answer& a) {
  if (p.limits != nullptr || p.max_ratio != 0 || p.soften != 0) {
    CheckShapedAnswer(p, a);
    return;
  }
  IK_FUZZ_CHECK(a.stretch_factor == 1 && a.soften_distance == 0,
                {"stretch_factor", a.stretch_factor},
                {"soften_distance", a.soften_distance});
  IK_FUZZ_CHECK(a.outcome != v1::LIMITED, {"outcome", a.outcome});
  IK_FUZZ_CHECK(
      v1::Outcome_IsValid(a.outcome) && a.outcome != v1::OUTCOME_UNSPECIFIED,
      {"outcome", a.outcome});
  IK_FUZZ_CHECK(std::isfinite(a.shoulder) && std::isfinite(a.elbow) &&
                    std::isfinite(a.end_x) && std::isfinite(a.end_y) &&
                    std::isfinite(a.miss),
                {"shoulder", a.shoulder}, {"elbow", a.elbow},
                {"end_x", a.end_x}, {"end_y", a.end_y}, {"miss", a.miss});
  CheckAngles(a.shoulder, a.elbow, p.bend_sign);

  // miss_distance is |end - target| of the returned pose.
  const double miss = std::hypot(a.end_x - p.target_x, a.end_y - p.target_y);
  IK_FUZZ_CHECK(std::abs(a.miss - miss) <= 16 * kEpsilon * miss + 1e-300,
                {"miss", a.miss}, {"|end - target|", miss});

  // The end is forward kinematics of the angles.
  const double root_size = std::abs(p.root_x) + std::abs(p.root_y);
  const double s = p.upper + p.lower;
  const double pose_slack = PoseSlack(root_size + s);
  const double fk_x = p.root_x + p.upper * std::cos(a.shoulder) +
                      p.lower * std::cos(a.shoulder + a.elbow);
  const double fk_y = p.root_y + p.upper * std::sin(a.shoulder) +
                      p.lower * std::sin(a.shoulder + a.elbow);
  IK_FUZZ_CHECK(std::hypot(a.end_x - fk_x, a.end_y - fk_y) <= pose_slack,
                {"end_x", a.end_x}, {"fk_x", fk_x}, {"end_y", a.end_y},
                {"fk_y", fk_y}, {"slack", pose_slack});

  // The outcome fits the distance, and the miss fits the outcome.
  const double f = std::abs(p.upper - p.lower);
  const double tol =
      p.tolerance > 0 ? p.tolerance : kDefaultRelativeTolerance * s;
  const double d = std::hypot(p.target_x - p.root_x, p.target_y - p.root_y);
  const double slack = PoseSlack(root_size + std::abs(p.target_x) +
                                 std::abs(p.target_y) + s + tol);
  IK_FUZZ_CHECK(OutcomeFits(a.outcome, d, s, f, tol, slack),
                {"outcome", a.outcome}, {"d", d}, {"s", s}, {"f", f},
                {"tol", tol}, {"slack", slack});
  switch (a.outcome) {
    case v1::REACHED:
      // Rounding only: the tolerance is no licence to miss.
      IK_FUZZ_CHECK(a.miss <= pose_slack, {"miss", a.miss},
                    {"slack", pose_slack});
      break;
    case v1::REACHED_SINGULAR:
      IK_FUZZ_CHECK(a.miss <= tol + pose_slack + slack, {"miss", a.miss},
                    {"tol", tol}, {"slack", pose_slack + slack});
      IK_FUZZ_CHECK(a.elbow == 0 || a.elbow == p.bend_sign * kPi,
                    {"elbow", a.elbow});
      break;
    case v1::TOO_FAR:
      IK_FUZZ_CHECK(std::abs(a.miss - (d - s)) <= slack, {"miss", a.miss},
                    {"d - s", d - s}, {"slack", slack});
      IK_FUZZ_CHECK(a.elbow == 0, {"elbow", a.elbow});
      break;
    case v1::TOO_CLOSE:
      IK_FUZZ_CHECK(std::abs(a.miss - (f - d)) <= slack, {"miss", a.miss},
                    {"f - d", f - d}, {"slack", slack});
      IK_FUZZ_CHECK(a.elbow == p.bend_sign * kPi, {"elbow", a.elbow});
      break;
    case v1::TARGET_AT_ROOT:
      IK_FUZZ_CHECK(a.miss >= f - d - slack && a.miss <= f + d + slack,
                    {"miss", a.miss}, {"f", f}, {"d", d}, {"slack", slack});
      IK_FUZZ_CHECK(a.elbow == p.bend_sign * kPi, {"elbow", a.elbow});
      IK_FUZZ_CHECK(AngleGap(a.shoulder, p.reference_rad) <= 8 * kEpsilon * kPi,
                    {"shoulder", a.shoulder}, {"reference", p.reference_rad});
      break;
    default:
      break;
  }
}

void CheckShapedAnswer(const Problem& p, const Answer& a) {
  IK_FUZZ_CHECK(
      v1::Outcome_IsValid(a.outcome) && a.outcome != v1::OUTCOME_UNSPECIFIED,
      {"outcome", a.outcome});
  IK_FUZZ_CHECK(a.outcome != v1::LIMITED || p.limits != nullptr,
                {"outcome", a.outcome});
  IK_FUZZ_CHECK(std::isfinite(a.shoulder) && std::isfinite(a.elbow) &&
                    std::isfinite(a.end_x) && std::isfinite(a.end_y) &&
                    std::isfinite(a.miss) && std::isfinite(a.stretch_factor) &&
                    std::isfinite(a.soften_distance),
                {"shoulder", a.shoulder}, {"elbow", a.elbow},
                {"end_x", a.end_x}, {"end_y", a.end_y}, {"miss", a.miss},
                {"stretch_factor", a.stretch_factor},
                {"soften_distance", a.soften_distance});
  CheckAngles(a.shoulder, a.elbow, p.limits != nullptr ? 0.0 : p.bend_sign);
  const double miss = std::hypot(a.end_x - p.target_x, a.end_y - p.target_y);
  IK_FUZZ_CHECK(std::abs(a.miss - miss) <= 16 * kEpsilon * miss + 1e-300,
                {"miss", a.miss}, {"|end - target|", miss});

  // Positions are forward kinematics with the bones scaled by the stretch.
  const double k = a.stretch_factor;
  IK_FUZZ_CHECK(k >= 1 && (p.max_ratio == 0 ? k == 1 : k <= p.max_ratio),
                {"stretch_factor", k}, {"max_ratio", p.max_ratio});
  const double root_size = std::abs(p.root_x) + std::abs(p.root_y);
  const double s = p.upper + p.lower;
  const double f = std::abs(p.upper - p.lower);
  const double pose_slack = PoseSlack(root_size + k * s);
  const double fk_x = p.root_x + k * p.upper * std::cos(a.shoulder) +
                      k * p.lower * std::cos(a.shoulder + a.elbow);
  const double fk_y = p.root_y + k * p.upper * std::sin(a.shoulder) +
                      k * p.lower * std::sin(a.shoulder + a.elbow);
  IK_FUZZ_CHECK(std::hypot(a.end_x - fk_x, a.end_y - fk_y) <= pose_slack,
                {"end_x", a.end_x}, {"fk_x", fk_x}, {"end_y", a.end_y},
                {"fk_y", fk_y}, {"slack", pose_slack});
  const double tol =
      p.tolerance > 0 ? p.tolerance : kDefaultRelativeTolerance * s;
  const double d = std::hypot(p.target_x - p.root_x, p.target_y - p.root_y);
  const double slack = PoseSlack(root_size + std::abs(p.target_x) +
                                 std::abs(p.target_y) + k * s + tol);
  if (k > 1) {
    IK_FUZZ_CHECK(a.elbow == 0 && (a.outcome == v1::REACHED_SINGULAR ||
                                   a.outcome == v1::TOO_FAR),
                  {"elbow", a.elbow}, {"outcome", a.outcome});
  }
  if (p.soften != 0) {
    // The outcome is the table's for the softened target.
    const double aim = SoftAim(d, s, p.soften);
    IK_FUZZ_CHECK(std::abs(a.soften_distance - (d - aim)) <= slack,
                  {"soften_distance", a.soften_distance}, {"d - aim", d - aim},
                  {"slack", slack});
    IK_FUZZ_CHECK(OutcomeFits(a.outcome, aim, s, f, tol, slack),
                  {"outcome", a.outcome}, {"aim", aim}, {"s", s}, {"f", f},
                  {"tol", tol});
  } else {
    IK_FUZZ_CHECK(a.soften_distance == 0,
                  {"soften_distance", a.soften_distance});
  }
  if (p.limits != nullptr) {
    const v1::JointLimits& l = *p.limits;
    IK_FUZZ_CHECK(
        WithinBounds(a.shoulder, l.shoulder_min(), l.shoulder_max(), true) &&
            WithinBounds(a.elbow, l.elbow_min(), l.elbow_max(), false),
        {"shoulder", a.shoulder}, {"elbow", a.elbow});
    // No pose, limited or not, beats the unlimited optimum.
    const double best_miss = std::max({0.0, d - s, f - d});
    IK_FUZZ_CHECK(a.miss >= best_miss - slack, {"miss", a.miss},
                  {"best", best_miss});
    if (a.outcome != v1::LIMITED) {
      IK_FUZZ_CHECK(OutcomeFits(a.outcome, d, s, f, tol, slack),
                    {"outcome", a.outcome}, {"d", d});
    }
  }
}

void CheckError(const grpc::Status& status, bool batch) {
  const grpc::StatusCode code = status.error_code();
  IK_FUZZ_CHECK(code == grpc::StatusCode::INVALID_ARGUMENT ||
                    (batch && code == grpc::StatusCode::RESOURCE_EXHAUSTED),
                {"code", code});
  IK_FUZZ_CHECK(!status.error_message().empty(), {"code", code});
}

// True for a refused single request, after checking the refusal: an
// INVALID_ARGUMENT with a message and nothing answered.
bool Refused(const grpc::Status& status,
             const google::protobuf::Message& response) {
  if (status.ok()) return false;
  CheckError(status, /*batch=*/false);
  IK_FUZZ_CHECK(response.ByteSizeLong() == 0,
                {"bytes", static_cast<double>(response.ByteSizeLong())});
  return true;
}

// A spatial answer's outcome: a named one, LIMITED only with elbow_limits.
void CheckSpatialOutcome(v1::Outcome outcome, bool limited) {
  IK_FUZZ_CHECK(
      v1::Outcome_IsValid(outcome) && outcome != v1::OUTCOME_UNSPECIFIED,
      {"outcome", outcome});
  IK_FUZZ_CHECK(outcome != v1::LIMITED || limited, {"outcome", outcome});
}

double BendSign(int bend) { return bend == v1::BEND_NEGATIVE ? -1.0 : 1.0; }

void FuzzSolve(const v1::SolveRequest& request) {
  v1::SolveResponse response;
  const grpc::Status status = server::HandleSolve(request, &response);
  const auto& t = request.target();
  const auto& ref = request.reference_direction();
  const bool valid =
      IsValidCommon(request.limb(), request.bend(), request.tolerance()) &&
      IsBounded(t.x()) && IsBounded(t.y()) && IsBounded(ref.x()) &&
      IsBounded(ref.y()) && IsValidShaping(request);
  IK_FUZZ_CHECK(status.ok() == valid, {"status_ok", status.ok()},
                {"valid", valid});
  if (Refused(status, response)) return;
  const auto& limb = request.limb();
  const Problem p{
      .root_x = limb.root().x(),
      .root_y = limb.root().y(),
      .upper = limb.upper_length(),
      .lower = limb.lower_length(),
      .target_x = t.x(),
      .target_y = t.y(),
      .tolerance = request.tolerance(),
      .bend_sign = BendSign(request.bend()),
      .reference_rad =
          (ref.x() == 0 && ref.y() == 0) ? 0.0 : std::atan2(ref.y(), ref.x()),
      .limits = request.has_limits() ? &request.limits() : nullptr,
      .max_ratio =
          request.stretch().enabled() ? request.stretch().max_ratio() : 0.0,
      .soften = request.soften()};
  const v1::Pose2& pose = response.pose();
  CheckAnswer(p, {response.outcome(), pose.shoulder_angle(), pose.elbow_angle(),
                  pose.end().x(), pose.end().y(), response.miss_distance(),
                  response.stretch_factor(), response.soften_distance()});

  // The elbow position is the upper bone's end.
  const double k = response.stretch_factor();
  const double pose_slack = PoseSlack(std::abs(p.root_x) + std::abs(p.root_y) +
                                      k * (p.upper + p.lower));
  for (const v1::Pose2* q : {&pose, &response.other_pose()}) {
    IK_FUZZ_CHECK(
        std::isfinite(q->elbow().x()) && std::isfinite(q->elbow().y()),
        {"elbow.x", q->elbow().x()}, {"elbow.y", q->elbow().y()});
    if (q == &response.other_pose() && !response.has_other_pose()) continue;
    const double ex = p.root_x + k * p.upper * std::cos(q->shoulder_angle());
    const double ey = p.root_y + k * p.upper * std::sin(q->shoulder_angle());
    IK_FUZZ_CHECK(
        std::hypot(q->elbow().x() - ex, q->elbow().y() - ey) <= pose_slack,
        {"elbow.x", q->elbow().x()}, {"fk_x", ex}, {"elbow.y", q->elbow().y()},
        {"fk_y", ey});
  }

  // other_pose: REACHED only, the opposite bend, also on the target; never
  // with limits, nor when softening moved the aim.
  const bool other_expected = response.outcome() == v1::REACHED &&
                              p.limits == nullptr &&
                              response.soften_distance() == 0;
  IK_FUZZ_CHECK(response.has_other_pose() == other_expected,
                {"outcome", response.outcome()},
                {"has_other_pose", response.has_other_pose()});
  if (response.has_other_pose()) {
    const v1::Pose2& other = response.other_pose();
    CheckAngles(other.shoulder_angle(), -other.elbow_angle(), p.bend_sign);
    IK_FUZZ_CHECK(
        std::isfinite(other.end().x()) && std::isfinite(other.end().y()),
        {"end.x", other.end().x()}, {"end.y", other.end().y()});
    const double miss =
        std::hypot(other.end().x() - p.target_x, other.end().y() - p.target_y);
    IK_FUZZ_CHECK(miss <= pose_slack, {"other_miss", miss},
                  {"slack", pose_slack});
  }
}

// A batch's status: OK exactly when the request is valid and within the
// limit; when it is neither, either refusal may be reported first. True
// when refused.
bool BatchRefused(const grpc::Status& status, bool valid, bool over_limit,
                  int n) {
  IK_FUZZ_CHECK(status.ok() == (valid && !over_limit),
                {"status_ok", status.ok()}, {"valid", valid},
                {"over_limit", over_limit});
  if (status.ok()) return false;
  CheckError(status, /*batch=*/true);
  const bool exhausted =
      status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED;
  IK_FUZZ_CHECK(!exhausted || over_limit, {"n", n});
  IK_FUZZ_CHECK(exhausted || !valid, {"code", status.error_code()});
  return true;
}

// The same batch solved again without answer_fields: OK, with the same
// outcome counts as the answer that had them.
template <typename Request, typename Response>
Response FullAnswer(grpc::Status (*handle)(const Request&,
                                           const server::BatchLimits&,
                                           const std::function<bool()>&,
                                           Response*, server::OutcomeCounts*),
                    const Request& request, std::size_t max_batch,
                    const server::OutcomeCounts& counts) {
  Request full_request = request;
  full_request.clear_answer_fields();
  Response full;
  server::OutcomeCounts full_counts{};
  const grpc::Status status = handle(
      full_request, {.max_batch = max_batch}, [] { return false; }, &full,
      &full_counts);
  IK_FUZZ_CHECK(status.ok(), {"full_code", status.error_code()});
  IK_FUZZ_CHECK(full_counts == counts, {"n", request.target_x_size()});
  return full;
}

// Bitwise equality of two answer arrays: the same computation gives the
// same bits (NaN never appears). An empty array has no data pointer, which
// memcmp may not be given.
bool SameBits(const google::protobuf::RepeatedField<double>& a,
              const google::protobuf::RepeatedField<double>& b) {
  return a.size() == b.size() &&
         (a.empty() ||
          std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}

// docs/api.md: every answer_fields entry names an array of the planar
// answer (not UNSPECIFIED, not ELBOW, no unknown value).
bool IsValidAnswerFields(const v1::SolveBatchRequest& request) {
  return std::all_of(request.answer_fields().begin(),
                     request.answer_fields().end(), [](int field) {
                       return v1::BatchAnswerField_IsValid(field) &&
                              field != v1::BATCH_ANSWER_FIELD_UNSPECIFIED &&
                              field != v1::BATCH_ANSWER_FIELD_ELBOW;
                     });
}

// The promise of answer_fields: the outcome and every asked array equal the
// full answer's bit for bit, every other array is empty.
void CheckAskedArrays(const v1::SolveBatchRequest& request,
                      const v1::SolveBatchResponse& part,
                      const v1::SolveBatchResponse& full) {
  const auto asked = [&request](v1::BatchAnswerField field) {
    return std::find(request.answer_fields().begin(),
                     request.answer_fields().end(),
                     field) != request.answer_fields().end();
  };
  IK_FUZZ_CHECK(std::equal(part.outcome().begin(), part.outcome().end(),
                           full.outcome().begin(), full.outcome().end()),
                {"outcome_size", part.outcome_size()});
  using Array = google::protobuf::RepeatedField<double>;
  const std::pair<v1::BatchAnswerField,
                  const Array* (*)(const v1::SolveBatchResponse&)>
      arrays[] = {
          {v1::BATCH_ANSWER_FIELD_ANGLES,
           [](const v1::SolveBatchResponse& r) { return &r.shoulder_angle(); }},
          {v1::BATCH_ANSWER_FIELD_ANGLES,
           [](const v1::SolveBatchResponse& r) { return &r.elbow_angle(); }},
          {v1::BATCH_ANSWER_FIELD_MISS_DISTANCE,
           [](const v1::SolveBatchResponse& r) { return &r.miss_distance(); }},
          {v1::BATCH_ANSWER_FIELD_END,
           [](const v1::SolveBatchResponse& r) { return &r.end_x(); }},
          {v1::BATCH_ANSWER_FIELD_END,
           [](const v1::SolveBatchResponse& r) { return &r.end_y(); }},
          {v1::BATCH_ANSWER_FIELD_STRETCH_FACTOR,
           [](const v1::SolveBatchResponse& r) { return &r.stretch_factor(); }},
          {v1::BATCH_ANSWER_FIELD_SOFTEN_DISTANCE,
           [](const v1::SolveBatchResponse& r) {
             return &r.soften_distance();
           }},
      };
  for (const auto& [field, get] : arrays) {
    const Array& got = *get(part);
    const Array& all = *get(full);
    if (!asked(field)) {
      IK_FUZZ_CHECK(got.empty(), {"field", field}, {"size", got.size()});
      continue;
    }
    IK_FUZZ_CHECK(SameBits(got, all), {"field", field}, {"size", got.size()},
                  {"full_size", all.size()});
  }
}

void FuzzSolveBatch(const v1::SolveBatchRequest& request,
                    std::size_t max_batch) {
  v1::SolveBatchResponse response;
  server::OutcomeCounts counts{};
  const grpc::Status status = server::HandleSolveBatch(
      request, {.max_batch = max_batch}, [] { return false; }, &response,
      &counts);
  const int n = request.target_x_size();
  bool valid =
      IsValidCommon(request.limb(), request.bend(), request.tolerance()) &&
      request.target_y_size() == n && IsValidShaping(request) &&
      IsValidAnswerFields(request);
  const bool over_limit = static_cast<std::size_t>(n) > max_batch;
  for (int i = 0; valid && i < n; ++i) {
    valid = IsBounded(request.target_x(i)) && IsBounded(request.target_y(i));
  }
  if (BatchRefused(status, valid, over_limit, n)) return;
  if (!request.answer_fields().empty()) {
    // Checked against the full answer, which the checks below then judge.
    v1::SolveBatchResponse full =
        FullAnswer(server::HandleSolveBatch, request, max_batch, counts);
    CheckAskedArrays(request, response, full);
    response = std::move(full);
  }
  for (int size : {response.outcome_size(), response.shoulder_angle_size(),
                   response.elbow_angle_size(), response.miss_distance_size(),
                   response.end_x_size(), response.end_y_size()}) {
    IK_FUZZ_CHECK(size == n, {"size", size}, {"n", n});
  }
  const auto& limb = request.limb();
  Problem p{.root_x = limb.root().x(),
            .root_y = limb.root().y(),
            .upper = limb.upper_length(),
            .lower = limb.lower_length(),
            .tolerance = request.tolerance(),
            .bend_sign = BendSign(request.bend()),
            .reference_rad = 0.0,
            .limits = request.has_limits() ? &request.limits() : nullptr,
            .max_ratio = request.stretch().enabled()
                             ? request.stretch().max_ratio()
                             : 0.0,
            .soften = request.soften()};
  // The shaping arrays are there exactly when their option is on.
  IK_FUZZ_CHECK(response.stretch_factor_size() == (p.max_ratio != 0 ? n : 0),
                {"stretch_size", response.stretch_factor_size()}, {"n", n});
  IK_FUZZ_CHECK(response.soften_distance_size() == (p.soften != 0 ? n : 0),
                {"soften_size", response.soften_distance_size()}, {"n", n});
  server::OutcomeCounts expected{};
  for (int i = 0; i < n; ++i) {
    p.target_x = request.target_x(i);
    p.target_y = request.target_y(i);
    CheckAnswer(p, {response.outcome(i), response.shoulder_angle(i),
                    response.elbow_angle(i), response.end_x(i),
                    response.end_y(i), response.miss_distance(i),
                    p.max_ratio != 0 ? response.stretch_factor(i) : 1.0,
                    p.soften != 0 ? response.soften_distance(i) : 0.0});
    ++expected[static_cast<std::size_t>(response.outcome(i))];
  }
  IK_FUZZ_CHECK(counts == expected, {"n", n});
}

// ---- Spatial methods: Solve3 and SolveJoints --------------------------------
//
// Vector and matrix arithmetic of the fuzzer's own, so that a mistake shared
// with the solver's vec3 code cannot hide.

struct V3 {
  double x = 0, y = 0, z = 0;
};

V3 Of(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }
V3 Sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double Dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 Cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double Norm(V3 a) { return std::hypot(a.x, a.y, a.z); }
double Size1(V3 a) { return std::abs(a.x) + std::abs(a.y) + std::abs(a.z); }
bool IsFinite(V3 a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}
bool IsBounded(const v1::Vec3& v) {
  return IsBounded(v.x()) && IsBounded(v.y()) && IsBounded(v.z());
}

// Solve3Request validity as ik.proto and docs/api.md "Bad input" state it.
bool IsValidSolve3(const v1::Solve3Request& r) {
  const v1::Limb3& limb = r.limb();
  if (!(IsBounded(limb.root()) && limb.upper_length() > 0 &&
        IsBounded(limb.upper_length()) && limb.lower_length() > 0 &&
        IsBounded(limb.lower_length()) && IsBounded(r.target()) &&
        IsBounded(r.pole()) && r.tolerance() >= 0 &&
        IsBounded(r.tolerance()))) {
    return false;
  }
  if (!IsValidStretchAndSoften(r)) return false;
  const bool stretched = r.stretch().enabled();
  const bool softened = r.soften() != 0;
  if (stretched && softened) return false;
  if (r.has_elbow_limits()) {
    const double lo = r.elbow_limits().min_angle();
    const double hi = r.elbow_limits().max_angle();
    if (!(lo >= 0 && hi <= kPi && lo <= hi)) return false;
    if (stretched || softened) return false;
  }
  return true;
}

// A Solve3 problem, one request or one target of a batch.
struct Solve3Problem {
  const v1::Limb3& limb;
  V3 target;
  double tolerance;  // as requested; 0 = default
  const v1::Stretch& stretch;
  double soften;
  const v1::HingeLimits* limits;  // null = none
};

// One Solve3 answer, or one target's entries of a batch answer.
struct Solve3Answer {
  v1::Outcome outcome;
  V3 elbow, end;
  double elbow_angle, miss, stretch_factor, soften_distance;
};

// The promises of one spatial answer that Solve3 and Solve3Batch share.
void CheckSolve3Answer(const Solve3Problem& p, const Solve3Answer& a) {
  const v1::Outcome outcome = a.outcome;
  const bool limited = p.limits != nullptr;
  CheckSpatialOutcome(outcome, limited);
  const V3 root = Of(p.limb.root());
  const V3 target = p.target;
  const V3 elbow = a.elbow;
  const V3 end = a.end;
  const double angle = a.elbow_angle;
  const double k = a.stretch_factor;
  IK_FUZZ_CHECK(IsFinite(elbow) && IsFinite(end) && std::isfinite(angle) &&
                    std::isfinite(a.miss) && std::isfinite(k) &&
                    std::isfinite(a.soften_distance),
                {"elbow.x", elbow.x}, {"end.x", end.x}, {"elbow_angle", angle},
                {"miss", a.miss}, {"stretch_factor", k},
                {"soften_distance", a.soften_distance});
  IK_FUZZ_CHECK(angle >= 0 && angle <= kPi, {"elbow_angle", angle});

  const double upper = p.limb.upper_length();
  const double lower = p.limb.lower_length();
  const double s = upper + lower;
  const double f = std::abs(upper - lower);
  const double max_ratio = p.stretch.enabled() ? p.stretch.max_ratio() : 1.0;
  IK_FUZZ_CHECK(k >= 1 && k <= max_ratio, {"stretch_factor", k},
                {"max_ratio", max_ratio});

  // The bones keep their (stretched) lengths: the positions are rounding
  // away from a pose of this limb.
  const double size = Size1(root) + k * s;
  const double pose_slack = 4 * PoseSlack(size);
  const double upper_got = Norm(Sub(elbow, root));
  const double lower_got = Norm(Sub(end, elbow));
  IK_FUZZ_CHECK(std::abs(upper_got - k * upper) <= pose_slack,
                {"|elbow - root|", upper_got}, {"k * upper", k * upper},
                {"slack", pose_slack});
  IK_FUZZ_CHECK(std::abs(lower_got - k * lower) <= pose_slack,
                {"|end - elbow|", lower_got}, {"k * lower", k * lower},
                {"slack", pose_slack});

  // miss_distance is |end - target| of the returned pose.
  const double miss = Norm(Sub(end, target));
  IK_FUZZ_CHECK(std::abs(a.miss - miss) <= 16 * kEpsilon * miss + 1e-300,
                {"miss", a.miss}, {"|end - target|", miss});

  // elbow_angle is the pose's bend: by the law of cosines in its half-angle
  // form, |end - root|^2 = (u - l)^2 + 4 u l sin^2((pi - angle) / 2), which
  // stays accurate near folded where 1 + cos(angle) cancels; in units of the
  // stretched limb so that nothing overflows.
  {
    const double u = upper / s, l = lower / s;
    const double half = std::sin((kPi - angle) / 2);
    const double expected =
        std::sqrt((u - l) * (u - l) + 4 * u * l * half * half);
    const double reach = Norm(Sub(end, root)) / (k * s);
    const double slack = 8 * pose_slack / (k * s) + 64 * kEpsilon;
    IK_FUZZ_CHECK(std::abs(reach - expected) <= slack,
                  {"|end - root| / (k s)", reach}, {"law of cosines", expected},
                  {"elbow_angle", angle}, {"slack", slack});
  }

  // The outcome fits the distance table (the planar one: d against
  // upper + lower and |upper - lower|), the miss fits the outcome.
  const double tol =
      p.tolerance > 0 ? p.tolerance : kDefaultRelativeTolerance * s;
  const double d = Norm(Sub(target, root));
  const double slack = PoseSlack(Size1(root) + Size1(target) + k * s + tol);
  const double all_slack = pose_slack + slack;
  const bool shaped = limited || p.stretch.enabled() || p.soften != 0;
  if (p.soften != 0) {
    const double aim = SoftAim(d, s, p.soften);
    IK_FUZZ_CHECK(std::abs(a.soften_distance - (d - aim)) <= slack,
                  {"soften_distance", a.soften_distance}, {"d - aim", d - aim},
                  {"slack", slack});
    IK_FUZZ_CHECK(OutcomeFits(outcome, aim, s, f, tol, slack),
                  {"outcome", outcome}, {"aim", aim}, {"s", s}, {"f", f},
                  {"tol", tol});
  } else {
    IK_FUZZ_CHECK(a.soften_distance == 0,
                  {"soften_distance", a.soften_distance});
  }
  if (k > 1) {
    IK_FUZZ_CHECK(outcome == v1::REACHED_SINGULAR || outcome == v1::TOO_FAR,
                  {"outcome", outcome}, {"stretch_factor", k});
  }
  if (limited) {
    const double lo = p.limits->min_angle();
    const double hi = p.limits->max_angle();
    IK_FUZZ_CHECK(angle >= lo - 1e-12 && angle <= hi + 1e-12,
                  {"elbow_angle", angle}, {"min", lo}, {"max", hi});
    // No pose, limited or not, beats the unlimited optimum.
    const double best_miss = std::max({0.0, d - s, f - d});
    IK_FUZZ_CHECK(a.miss >= best_miss - all_slack, {"miss", a.miss},
                  {"best", best_miss});
    if (outcome != v1::LIMITED) {
      IK_FUZZ_CHECK(OutcomeFits(outcome, d, s, f, tol, slack),
                    {"outcome", outcome}, {"d", d}, {"s", s}, {"f", f},
                    {"tol", tol});
    }
  }
  if (p.stretch.enabled()) {
    const double best_miss = std::max({0.0, d - max_ratio * s, f - d});
    IK_FUZZ_CHECK(a.miss >= best_miss - all_slack, {"miss", a.miss},
                  {"best", best_miss});
  }
  if (shaped) return;
  IK_FUZZ_CHECK(OutcomeFits(outcome, d, s, f, tol, slack), {"outcome", outcome},
                {"d", d}, {"s", s}, {"f", f}, {"tol", tol}, {"slack", slack});
  switch (outcome) {
    case v1::REACHED:
      // Rounding only: the tolerance is no licence to miss.
      IK_FUZZ_CHECK(miss <= all_slack, {"miss", miss}, {"slack", all_slack});
      break;
    case v1::REACHED_SINGULAR:
      IK_FUZZ_CHECK(miss <= tol + all_slack, {"miss", miss}, {"tol", tol},
                    {"slack", all_slack});
      break;
    case v1::TOO_FAR:
      IK_FUZZ_CHECK(std::abs(miss - (d - s)) <= all_slack, {"miss", miss},
                    {"d - s", d - s}, {"slack", all_slack});
      break;
    case v1::TOO_CLOSE:
      IK_FUZZ_CHECK(std::abs(miss - (f - d)) <= all_slack, {"miss", miss},
                    {"f - d", f - d}, {"slack", all_slack});
      break;
    case v1::TARGET_AT_ROOT:
      IK_FUZZ_CHECK(miss >= f - d - all_slack && miss <= f + d + all_slack,
                    {"miss", miss}, {"f", f}, {"d", d}, {"slack", all_slack});
      break;
    default:
      break;
  }
}

void FuzzSolve3(const v1::Solve3Request& request) {
  v1::Solve3Response response;
  const grpc::Status status = server::HandleSolve3(request, &response);
  const bool valid = IsValidSolve3(request);
  IK_FUZZ_CHECK(status.ok() == valid, {"status_ok", status.ok()},
                {"valid", valid});
  if (Refused(status, response)) return;
  const Solve3Problem p{
      .limb = request.limb(),
      .target = Of(request.target()),
      .tolerance = request.tolerance(),
      .stretch = request.stretch(),
      .soften = request.soften(),
      .limits = request.has_elbow_limits() ? &request.elbow_limits() : nullptr};
  CheckSolve3Answer(
      p, {response.outcome(), Of(response.elbow()), Of(response.end()),
          response.elbow_angle(), response.miss_distance(),
          response.stretch_factor(), response.soften_distance()});

  const V3 root = Of(request.limb().root());
  const V3 elbow = Of(response.elbow());
  const V3 end = Of(response.end());
  const V3 normal = Of(response.bend_normal());
  const double k = response.stretch_factor();
  const double pose_slack =
      4 * PoseSlack(Size1(root) + k * (request.limb().upper_length() +
                                       request.limb().lower_length()));
  IK_FUZZ_CHECK(IsFinite(normal), {"normal.x", normal.x},
                {"normal.y", normal.y}, {"normal.z", normal.z});
  // bend_normal: unit, perpendicular to the bones' plane. Only where the
  // directions are well above rounding.
  IK_FUZZ_CHECK(std::abs(Norm(normal) - 1) <= 1e-12,
                {"|bend_normal|", Norm(normal)});
  for (const V3 along : {Sub(elbow, root), Sub(end, root)}) {
    const double length = Norm(along);
    if (length <= 1e6 * pose_slack) continue;
    const double cosine = Dot(normal, along) / length;
    IK_FUZZ_CHECK(std::abs(cosine) <= 1e6 * pose_slack / length + 1e-12,
                  {"cos(bend_normal, bone)", cosine}, {"length", length});
  }
}

// docs/api.md: every answer_fields entry names an array of the answer (not
// UNSPECIFIED, no unknown value); ELBOW is one of Solve3Batch's.
bool IsValidSolve3AnswerFields(const v1::Solve3BatchRequest& request) {
  return std::all_of(request.answer_fields().begin(),
                     request.answer_fields().end(), [](int field) {
                       return v1::BatchAnswerField_IsValid(field) &&
                              field != v1::BATCH_ANSWER_FIELD_UNSPECIFIED;
                     });
}

bool IsValidSolve3Batch(const v1::Solve3BatchRequest& r) {
  const int n = r.target_x_size();
  // Per-target poles: all three empty, or all three as long as target_x.
  const bool no_poles =
      r.pole_x_size() == 0 && r.pole_y_size() == 0 && r.pole_z_size() == 0;
  const bool all_poles =
      r.pole_x_size() == n && r.pole_y_size() == n && r.pole_z_size() == n;
  if (r.target_y_size() != n || r.target_z_size() != n ||
      !(no_poles || all_poles) || !IsValidSolve3AnswerFields(r)) {
    return false;
  }
  for (const auto* array : {&r.target_x(), &r.target_y(), &r.target_z(),
                            &r.pole_x(), &r.pole_y(), &r.pole_z()}) {
    if (!std::all_of(array->begin(), array->end(),
                     [](double v) { return IsBounded(v); })) {
      return false;
    }
  }
  // The rest as one Solve3Request with the batch's shared fields.
  v1::Solve3Request single;
  *single.mutable_limb() = r.limb();
  *single.mutable_pole() = r.pole();
  single.set_tolerance(r.tolerance());
  *single.mutable_stretch() = r.stretch();
  single.set_soften(r.soften());
  if (r.has_elbow_limits()) *single.mutable_elbow_limits() = r.elbow_limits();
  return IsValidSolve3(single);
}

using DoubleArray = google::protobuf::RepeatedField<double>;

// Solve3BatchResponse's arrays and the answer_fields entry that asks for
// each.
struct Solve3Array {
  v1::BatchAnswerField field;
  const DoubleArray& (v1::Solve3BatchResponse::*get)() const;
};
constexpr Solve3Array kSolve3Arrays[] = {
    {v1::BATCH_ANSWER_FIELD_ELBOW, &v1::Solve3BatchResponse::elbow_x},
    {v1::BATCH_ANSWER_FIELD_ELBOW, &v1::Solve3BatchResponse::elbow_y},
    {v1::BATCH_ANSWER_FIELD_ELBOW, &v1::Solve3BatchResponse::elbow_z},
    {v1::BATCH_ANSWER_FIELD_END, &v1::Solve3BatchResponse::end_x},
    {v1::BATCH_ANSWER_FIELD_END, &v1::Solve3BatchResponse::end_y},
    {v1::BATCH_ANSWER_FIELD_END, &v1::Solve3BatchResponse::end_z},
    {v1::BATCH_ANSWER_FIELD_ANGLES, &v1::Solve3BatchResponse::elbow_angle},
    {v1::BATCH_ANSWER_FIELD_MISS_DISTANCE,
     &v1::Solve3BatchResponse::miss_distance},
    {v1::BATCH_ANSWER_FIELD_STRETCH_FACTOR,
     &v1::Solve3BatchResponse::stretch_factor},
    {v1::BATCH_ANSWER_FIELD_SOFTEN_DISTANCE,
     &v1::Solve3BatchResponse::soften_distance},
};

void FuzzSolve3Batch(const v1::Solve3BatchRequest& request,
                     std::size_t max_batch) {
  v1::Solve3BatchResponse response;
  server::OutcomeCounts counts{};
  const grpc::Status status = server::HandleSolve3Batch(
      request, {.max_batch = max_batch}, [] { return false; }, &response,
      &counts);
  const int n = request.target_x_size();
  const bool valid = IsValidSolve3Batch(request);
  const bool over_limit = static_cast<std::size_t>(n) > max_batch;
  if (BatchRefused(status, valid, over_limit, n)) return;
  if (!request.answer_fields().empty()) {
    // The asked arrays equal the full answer's bit for bit, the others are
    // empty; the full answer then meets every other check.
    v1::Solve3BatchResponse full =
        FullAnswer(server::HandleSolve3Batch, request, max_batch, counts);
    IK_FUZZ_CHECK(
        std::equal(response.outcome().begin(), response.outcome().end(),
                   full.outcome().begin(), full.outcome().end()),
        {"outcome_size", response.outcome_size()});
    for (const auto& [field, get] : kSolve3Arrays) {
      const DoubleArray& got = (response.*get)();
      const DoubleArray& all = (full.*get)();
      const bool asked = std::find(request.answer_fields().begin(),
                                   request.answer_fields().end(),
                                   field) != request.answer_fields().end();
      if (!asked) {
        IK_FUZZ_CHECK(got.empty(), {"field", field}, {"size", got.size()});
        continue;
      }
      IK_FUZZ_CHECK(SameBits(got, all), {"field", field}, {"size", got.size()},
                    {"full_size", all.size()});
    }
    response = std::move(full);
  }
  // Every array has an entry per target; stretch_factor and
  // soften_distance only when their option is on.
  IK_FUZZ_CHECK(response.outcome_size() == n, {"size", response.outcome_size()},
                {"n", n});
  const bool stretched = request.stretch().enabled();
  const bool softened = request.soften() != 0;
  for (const auto& [field, get] : kSolve3Arrays) {
    const int size = (response.*get)().size();
    const bool expected =
        (field != v1::BATCH_ANSWER_FIELD_STRETCH_FACTOR || stretched) &&
        (field != v1::BATCH_ANSWER_FIELD_SOFTEN_DISTANCE || softened);
    IK_FUZZ_CHECK(size == (expected ? n : 0), {"field", field}, {"size", size},
                  {"n", n});
  }
  server::OutcomeCounts expected{};
  for (int i = 0; i < n; ++i) {
    const Solve3Problem p{.limb = request.limb(),
                          .target = {request.target_x(i), request.target_y(i),
                                     request.target_z(i)},
                          .tolerance = request.tolerance(),
                          .stretch = request.stretch(),
                          .soften = request.soften(),
                          .limits = request.has_elbow_limits()
                                        ? &request.elbow_limits()
                                        : nullptr};
    CheckSolve3Answer(
        p, {response.outcome(i),
            {response.elbow_x(i), response.elbow_y(i), response.elbow_z(i)},
            {response.end_x(i), response.end_y(i), response.end_z(i)},
            response.elbow_angle(i),
            response.miss_distance(i),
            stretched ? response.stretch_factor(i) : 1.0,
            softened ? response.soften_distance(i) : 0.0});
    ++expected[static_cast<std::size_t>(response.outcome(i))];
  }
  IK_FUZZ_CHECK(counts == expected, {"n", n});
}

// An affine map as a skeleton's joint holds it: linear part l (columns are
// the frame's axes) and origin o.
struct Affine {
  double l[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  V3 o;
};

Affine Of(const v1::Frame3& frame) {
  Affine m;
  const V3 axes[3] = {Of(frame.x_axis()), Of(frame.y_axis()),
                      Of(frame.z_axis())};
  for (int c = 0; c < 3; ++c) {
    m.l[0][c] = axes[c].x;
    m.l[1][c] = axes[c].y;
    m.l[2][c] = axes[c].z;
  }
  m.o = Of(frame.origin());
  return m;
}

V3 Apply(const double l[3][3], V3 v) {
  return {l[0][0] * v.x + l[0][1] * v.y + l[0][2] * v.z,
          l[1][0] * v.x + l[1][1] * v.y + l[1][2] * v.z,
          l[2][0] * v.x + l[2][1] * v.y + l[2][2] * v.z};
}

Affine Compose(const Affine& a, const Affine& b) {
  Affine m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      m.l[r][c] =
          a.l[r][0] * b.l[0][c] + a.l[r][1] * b.l[1][c] + a.l[r][2] * b.l[2][c];
    }
  }
  const V3 t = Apply(a.l, b.o);
  m.o = {t.x + a.o.x, t.y + a.o.y, t.z + a.o.z};
  return m;
}

// By the adjugate; the caller judges whether the answer is usable.
Affine Inverse(const Affine& a) {
  const auto& l = a.l;
  double adj[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3;
      const int c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      adj[r][c] = l[r1][c1] * l[r2][c2] - l[r1][c2] * l[r2][c1];
    }
  }
  const double det =
      l[0][0] * adj[0][0] + l[0][1] * adj[1][0] + l[0][2] * adj[2][0];
  Affine m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.l[r][c] = adj[r][c] / det;
  }
  const V3 t = Apply(m.l, a.o);
  m.o = {-t.x, -t.y, -t.z};
  return m;
}

// The Hamilton active rotation of a unit quaternion, as a map with no
// translation.
Affine Rotation(const v1::Quat& q) {
  const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
  Affine m;
  m.l[0][0] = 1 - 2 * (y * y + z * z);
  m.l[0][1] = 2 * (x * y - z * w);
  m.l[0][2] = 2 * (x * z + y * w);
  m.l[1][0] = 2 * (x * y + z * w);
  m.l[1][1] = 1 - 2 * (x * x + z * z);
  m.l[1][2] = 2 * (y * z - x * w);
  m.l[2][0] = 2 * (x * z - y * w);
  m.l[2][1] = 2 * (y * z + x * w);
  m.l[2][2] = 1 - 2 * (x * x + y * y);
  return m;
}

double FrobeniusNorm(const Affine& a) {
  double sum = 0;
  for (const auto& row : a.l) {
    for (double v : row) sum += v * v;
  }
  return std::sqrt(sum);
}

// The condition number of a frame's axes (Frobenius norms, an upper bound
// of the 2-norm one): how much rounding the map through its inverse
// amplifies.
double Condition(const Affine& a) {
  return FrobeniusNorm(a) * FrobeniusNorm(Inverse(a));
}

bool IsFinite(const Affine& a) {
  for (const auto& row : a.l) {
    for (double v : row) {
      if (!std::isfinite(v)) return false;
    }
  }
  return IsFinite(a.o);
}

// The largest difference between two maps' linear parts relative to their
// largest entry, and between their origins relative to `origin_scale`.
void CheckSameFrame(const char* name, const Affine& got, const Affine& want,
                    double relative, double origin_scale) {
  double scale = 0, gap = 0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      scale = std::max({scale, std::abs(got.l[r][c]), std::abs(want.l[r][c])});
      gap = std::max(gap, std::abs(got.l[r][c] - want.l[r][c]));
    }
  }
  const char* what = name;
  IK_FUZZ_CHECK(gap <= relative * scale, {what, 0}, {"axes_gap", gap},
                {"axes_scale", scale}, {"relative", relative});
  const double origin_gap = Size1(Sub(got.o, want.o));
  IK_FUZZ_CHECK(origin_gap <= relative * origin_scale, {what, 0},
                {"origin_gap", origin_gap}, {"origin_scale", origin_scale},
                {"relative", relative});
}

// ik.proto's Quat promise for answers: unit to 1e-12, w >= 0, and at w = 0
// the first non-zero of x, y, z positive.
void CheckCanonical(const char* name, const v1::Quat& q) {
  const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
  const char* what = name;
  IK_FUZZ_CHECK(std::isfinite(x) && std::isfinite(y) && std::isfinite(z) &&
                    std::isfinite(w),
                {what, 0}, {"x", x}, {"y", y}, {"z", z}, {"w", w});
  const double norm = std::sqrt(x * x + y * y + z * z + w * w);
  IK_FUZZ_CHECK(std::abs(norm - 1) <= 1e-12, {what, 0}, {"|q|", norm});
  IK_FUZZ_CHECK(w >= 0, {what, 0}, {"w", w});
  if (w == 0) {
    const double first = x != 0 ? x : y != 0 ? y : z;
    IK_FUZZ_CHECK(first > 0, {what, 0}, {"x", x}, {"y", y}, {"z", z});
  }
}

bool IsBounded(const v1::Frame3& f) {
  return IsBounded(f.x_axis()) && IsBounded(f.y_axis()) &&
         IsBounded(f.z_axis()) && IsBounded(f.origin());
}

bool InUnit(double v) { return v >= 0 && v <= 1; }

// The rules of SolveJointsRequest a reader can check without the server's
// numerical tests (invertibility, rigidity, the hinge against the bones):
// breaking any of them must be INVALID_ARGUMENT. The converse is not
// asserted: those numerical tests may refuse more.
bool BreaksSimpleJointsRule(const v1::SolveJointsRequest& r) {
  if (!IsBounded(r.root_joint()) || !IsBounded(r.elbow_joint()) ||
      !IsBounded(r.end_joint()) || !IsBounded(r.target()) ||
      !IsBounded(r.pole())) {
    return true;
  }
  const V3 axis = Of(r.elbow_axis());
  // Unset = +z; a set axis of zero length is refused.
  if (r.has_elbow_axis() && (!IsFinite(axis) || Norm(axis) == 0)) return true;
  if (!std::isfinite(r.twist_angle())) return true;
  if (r.has_weight() && !InUnit(r.weight())) return true;
  if (!InUnit(r.soften())) return true;
  if (!(r.tolerance() >= 0 && IsBounded(r.tolerance()))) return true;
  if (r.has_elbow_limits()) {
    const double lo = r.elbow_limits().min_angle();
    const double hi = r.elbow_limits().max_angle();
    if (!(lo >= 0 && hi <= kPi && lo <= hi) || r.soften() != 0) return true;
  }
  if (r.has_end_rotation()) {
    const v1::Quat& q = r.end_rotation();
    if (!(std::isfinite(q.x()) && std::isfinite(q.y()) &&
          std::isfinite(q.z()) && std::isfinite(q.w()))) {
      return true;
    }
    if (q.x() == 0 && q.y() == 0 && q.z() == 0 && q.w() == 0) return true;
  }
  if (r.has_end_rotation_weight() && !InUnit(r.end_rotation_weight())) {
    return true;
  }
  return false;
}

// The uniform scale c of a frame whose axes are c times a rotation (to
// 1e-9 relative), or 0.
double UniformScaleOfRotation(const Affine& a) {
  const V3 axes[3] = {{a.l[0][0], a.l[1][0], a.l[2][0]},
                      {a.l[0][1], a.l[1][1], a.l[2][1]},
                      {a.l[0][2], a.l[1][2], a.l[2][2]}};
  const double c = Norm(axes[0]);
  if (!(c > 0) || !std::isfinite(c)) return 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double dot = Dot(axes[i], axes[j]) / (c * c);
      if (std::abs(dot - (i == j ? 1.0 : 0.0)) > 1e-9) return 0;
    }
  }
  // A mirror is no rotation.
  return Dot(Cross(axes[0], axes[1]), axes[2]) > 0 ? c : 0;
}

// The promises of one accepted chain's answer.
void CheckJointsAnswer(const v1::SolveJointsRequest& request,
                       const v1::SolveJointsResponse& response);

// Returns whether the chain was accepted.
bool FuzzSolveJoints(const v1::SolveJointsRequest& request,
                     v1::SolveJointsResponse* response) {
  const grpc::Status status = server::HandleSolveJoints(request, response);
  if (BreaksSimpleJointsRule(request)) {
    IK_FUZZ_CHECK(!status.ok(), {"status_ok", status.ok()});
  }
  if (Refused(status, *response)) return false;
  CheckJointsAnswer(request, *response);
  return true;
}

// A rig's chains: refused exactly when over the limit or when some chain
// alone is refused; otherwise each chain's answer is, bit for bit, the one
// SolveJoints gives it (ik.proto: "each chain solved on its own, as
// SolveJoints would"), which FuzzSolveJoints has judged.
void FuzzSolveJointsBatch(const v1::SolveJointsBatchRequest& request,
                          std::size_t max_batch) {
  v1::SolveJointsBatchResponse response;
  server::OutcomeCounts counts{};
  const grpc::Status status = server::HandleSolveJointsBatch(
      request, {.max_batch = max_batch}, [] { return false; }, &response,
      &counts);
  const int n = request.chains_size();
  std::vector<v1::SolveJointsResponse> singles(static_cast<std::size_t>(n));
  bool valid = true;
  for (int i = 0; i < n; ++i) {
    const v1::SolveJointsRequest& chain = request.chains(i);
    g_request = &chain;
    valid =
        FuzzSolveJoints(chain, &singles[static_cast<std::size_t>(i)]) && valid;
  }
  g_request = &request;
  const bool over_limit = static_cast<std::size_t>(n) > max_batch;
  if (BatchRefused(status, valid, over_limit, n)) return;
  IK_FUZZ_CHECK(response.chains_size() == n, {"size", response.chains_size()},
                {"n", n});
  server::OutcomeCounts expected{};
  for (int i = 0; i < n; ++i) {
    const v1::SolveJointsResponse& single =
        singles[static_cast<std::size_t>(i)];
    IK_FUZZ_CHECK(
        response.chains(i).SerializeAsString() == single.SerializeAsString(),
        {"chain", i});
    ++expected[static_cast<std::size_t>(single.outcome())];
  }
  IK_FUZZ_CHECK(counts == expected, {"n", n});
}

void CheckJointsAnswer(const v1::SolveJointsRequest& request,
                       const v1::SolveJointsResponse& response) {
  const v1::Outcome outcome = response.outcome();
  CheckSpatialOutcome(outcome, request.has_elbow_limits());
  CheckCanonical("root_correction", response.root_correction());
  CheckCanonical("elbow_correction", response.elbow_correction());
  CheckCanonical("end_correction", response.end_correction());
  if (!request.has_end_rotation()) {
    const v1::Quat& q = response.end_correction();
    IK_FUZZ_CHECK(q.x() == 0 && q.y() == 0 && q.z() == 0 && q.w() == 1,
                  {"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()});
  }
  const V3 elbow = Of(response.elbow());
  const V3 end = Of(response.end());
  const double angle = response.elbow_angle();
  IK_FUZZ_CHECK(IsFinite(elbow) && IsFinite(end) && std::isfinite(angle) &&
                    std::isfinite(response.miss_distance()) &&
                    std::isfinite(response.soften_distance()),
                {"elbow.x", elbow.x}, {"end.x", end.x}, {"elbow_angle", angle},
                {"miss", response.miss_distance()},
                {"soften_distance", response.soften_distance()});
  IK_FUZZ_CHECK(angle >= 0 && angle <= kPi, {"elbow_angle", angle});
  IK_FUZZ_CHECK(response.soften_distance() >= 0 &&
                    (request.soften() != 0 || response.soften_distance() == 0),
                {"soften_distance", response.soften_distance()},
                {"soften", request.soften()});
  const Affine root_got = Of(response.root_joint());
  const Affine elbow_got = Of(response.elbow_joint());
  const Affine end_got = Of(response.end_joint());
  IK_FUZZ_CHECK(IsFinite(root_got) && IsFinite(elbow_got) && IsFinite(end_got),
                {"root.x_axis.x", root_got.l[0][0]},
                {"elbow.x_axis.x", elbow_got.l[0][0]},
                {"end.x_axis.x", end_got.l[0][0]});

  // elbow and end are the returned frames' origins.
  IK_FUZZ_CHECK(Size1(Sub(elbow, elbow_got.o)) <= 4 * kEpsilon * Size1(elbow),
                {"elbow.x", elbow.x}, {"frame.x", elbow_got.o.x});
  IK_FUZZ_CHECK(Size1(Sub(end, end_got.o)) <= 4 * kEpsilon * Size1(end),
                {"end.x", end.x}, {"frame.x", end_got.o.x});

  // miss_distance is |end - target| in model space.
  const V3 target = Of(request.target());
  const double miss = Norm(Sub(end, target));
  IK_FUZZ_CHECK(std::abs(response.miss_distance() - miss) <=
                    16 * kEpsilon * miss + 1e-300,
                {"miss", response.miss_distance()}, {"|end - target|", miss});

  // The returned frames are the input frames with the corrections applied:
  // M' = M * R(q), each descendant keeping its local transform.
  const Affine root_in = Of(request.root_joint());
  const Affine elbow_in = Of(request.elbow_joint());
  const Affine end_in = Of(request.end_joint());
  const Affine root_want =
      Compose(root_in, Rotation(response.root_correction()));
  const Affine elbow_want =
      Compose(Compose(root_want, Compose(Inverse(root_in), elbow_in)),
              Rotation(response.elbow_correction()));
  const Affine end_want =
      Compose(Compose(elbow_want, Compose(Inverse(elbow_in), end_in)),
              Rotation(response.end_correction()));
  // Rounding of order epsilon, amplified by the inverses the solve and this
  // check go through (each frame's own conditioning), with room for both.
  const double amplify = Condition(root_in) * Condition(elbow_in);
  const double relative = 1024 * kEpsilon * amplify;
  const double origin_scale = Size1(root_in.o) + Size1(elbow_in.o) +
                              Size1(end_in.o) + Size1(target) +
                              Size1(end_got.o);
  if (IsFinite(end_want) && std::isfinite(relative)) {
    CheckSameFrame("root_joint", root_got, root_want, relative, origin_scale);
    CheckSameFrame("elbow_joint", elbow_got, elbow_want, relative,
                   origin_scale);
    CheckSameFrame("end_joint", end_got, end_want, relative, origin_scale);
  }

  // A full-weight REACHED puts the end on the target to the tolerance, which
  // is in root coordinates: asserted where the root frame is a rotation
  // times a uniform scale c, so that root lengths are model lengths / c.
  const bool full_weight = !request.has_weight() || request.weight() == 1;
  const double c = UniformScaleOfRotation(root_in);
  if (full_weight && outcome == v1::REACHED && request.soften() == 0 && c > 0 &&
      std::isfinite(relative)) {
    const double s_model =
        Norm(Sub(elbow_in.o, root_in.o)) + Norm(Sub(end_in.o, elbow_in.o));
    const double tol_model =
        request.tolerance() > 0 ? c * request.tolerance() : 0.0;
    const double bound =
        tol_model + 1e-9 * s_model + relative * (Size1(root_in.o) + s_model);
    IK_FUZZ_CHECK(miss <= bound, {"miss", miss}, {"bound", bound},
                  {"tolerance", request.tolerance()}, {"scale", c});
  }
}

}  // namespace
}  // namespace ik::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  using namespace ik;
  if (size == 0) return 0;
  const std::uint8_t selector = data[0];
  const void* body = data + 1;
  const int body_size = static_cast<int>(size - 1);
  if (selector == fuzz::kSelectSolve3) {
    v1::Solve3Request request;
    if (!request.ParseFromArray(body, body_size)) return 0;
    fuzz::g_request = &request;
    fuzz::FuzzSolve3(request);
  } else if (selector == fuzz::kSelectSolveJoints) {
    v1::SolveJointsRequest request;
    if (!request.ParseFromArray(body, body_size)) return 0;
    fuzz::g_request = &request;
    v1::SolveJointsResponse response;
    fuzz::FuzzSolveJoints(request, &response);
  } else if (selector >= fuzz::kSelectSpatialFirst && (selector & 1) == 1) {
    v1::Solve3BatchRequest request;
    if (!request.ParseFromArray(body, body_size)) return 0;
    const std::size_t limit = (selector - fuzz::kSelectSpatialFirst) >> 1;
    fuzz::g_request = &request;
    fuzz::FuzzSolve3Batch(request, limit == 0 ? fuzz::kMaxBatch : limit);
  } else if (selector >= fuzz::kSelectSpatialFirst) {
    v1::SolveJointsBatchRequest request;
    if (!request.ParseFromArray(body, body_size)) return 0;
    const std::size_t limit = (selector - fuzz::kSelectSolveJointsBatch) >> 1;
    fuzz::g_request = &request;
    fuzz::FuzzSolveJointsBatch(request, limit == 0 ? fuzz::kMaxBatch : limit);
  } else if ((selector & 1) == 0) {
    v1::SolveRequest request;
    if (!request.ParseFromArray(body, body_size)) return 0;
    fuzz::g_request = &request;
    fuzz::FuzzSolve(request);
  } else {
    v1::SolveBatchRequest request;
    if (!request.ParseFromArray(body, body_size)) return 0;
    const std::size_t max_batch =
        (selector >> 1) == 0 ? fuzz::kMaxBatch : selector >> 1;
    fuzz::g_request = &request;
    fuzz::FuzzSolveBatch(request, max_batch);
  }
  fuzz::g_request = nullptr;
  return 0;
}
