// libFuzzer target: arbitrary bytes as ik.v1 requests through HandleSolve and
// HandleSolveBatch, the validate -> solve -> respond path every gRPC call
// takes, checking each answer against the API's promises (docs/api.md,
// "Outcomes" and "Bad input") rather than against the solver's own
// arithmetic.
//
// Input: byte 0 selects the method and, for a batch, the server's limit;
// the rest is the serialized request. A batch with answer_fields is also
// solved without them: its asked arrays must equal that full answer's and
// the others be empty; the full answer then meets every other check.
//   byte0 & 1 == 0: SolveRequest.
//   byte0 & 1 == 1: SolveBatchRequest with max_batch = byte0 >> 1, or
//                   kMaxBatch when that is 0.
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
#include <initializer_list>
#include <limits>
#include <numbers>
#include <string>
#include <utility>

#include "grpcpp/support/status.h"
#include "ik/two_bone_solver.h"
#include "ik/v1/ik.pb.h"
#include "server/service/solve_handlers.h"

namespace ik::fuzz {
namespace {

// The fuzzer's batch limit: big enough for many chunks of the kernel's
// 256-target loops, small enough that no input allocates much.
constexpr std::size_t kMaxBatch = 4096;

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
  const bool stretched = request.stretch().enabled();
  if (stretched && !(std::isfinite(request.stretch().max_ratio()) &&
                     request.stretch().max_ratio() >= 1)) {
    return false;
  }
  if (!(request.soften() >= 0 && request.soften() <= 1)) return false;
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
  if (!status.ok()) {
    CheckError(status, /*batch=*/false);
    IK_FUZZ_CHECK(response.ByteSizeLong() == 0,
                  {"bytes", static_cast<double>(response.ByteSizeLong())});
    return;
  }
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
    // Bitwise: the same computation, so the same bits (NaN never appears).
    // An empty array has no data pointer, which memcmp may not be given.
    IK_FUZZ_CHECK(
        got.size() == all.size() &&
            (got.empty() || std::memcmp(got.data(), all.data(),
                                        sizeof(double) * got.size()) == 0),
        {"field", field}, {"size", got.size()}, {"full_size", all.size()});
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
  // Valid and within the limit: OK. Over the limit: RESOURCE_EXHAUSTED
  // unless some field is bad (either may be reported first).
  IK_FUZZ_CHECK(status.ok() == (valid && !over_limit),
                {"status_ok", status.ok()}, {"valid", valid},
                {"over_limit", over_limit});
  if (!status.ok()) {
    CheckError(status, /*batch=*/true);
    IK_FUZZ_CHECK(status.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED ||
                      over_limit,
                  {"code", status.error_code()}, {"n", n});
    IK_FUZZ_CHECK(
        status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED || !valid,
        {"code", status.error_code()}, {"n", n});
    return;
  }
  if (!request.answer_fields().empty()) {
    // Checked against the full answer, which the checks below then judge.
    v1::SolveBatchRequest full_request = request;
    full_request.clear_answer_fields();
    v1::SolveBatchResponse full;
    server::OutcomeCounts full_counts{};
    const grpc::Status full_status = server::HandleSolveBatch(
        full_request, {.max_batch = max_batch}, [] { return false; }, &full,
        &full_counts);
    IK_FUZZ_CHECK(full_status.ok(), {"full_code", full_status.error_code()});
    IK_FUZZ_CHECK(full_counts == counts, {"n", n});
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

}  // namespace
}  // namespace ik::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  using namespace ik;
  if (size == 0) return 0;
  const std::uint8_t selector = data[0];
  const void* body = data + 1;
  const int body_size = static_cast<int>(size - 1);
  if ((selector & 1) == 0) {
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
