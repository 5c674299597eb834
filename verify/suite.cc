// Answer sources (in process, gRPC) and the verification loop of ik-verify.
#include "verify/suite.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <thread>
#include <tuple>

#include "grpcpp/grpcpp.h"
#include "ik/two_bone_3d.h"
#include "ik/two_bone_solver.h"
#include "ik/v1/ik.grpc.pb.h"
#include "verify/geometry.h"
#include "verify/proto_convert.h"
#include "verify/text.h"
#include "verify/verifier3.h"

namespace ik::verify {
namespace {

constexpr std::size_t kProgressEvery = 512;

// Cases that one SolveBatch call can carry together: same limb, bend and
// tolerance (keyed on bit patterns, so -0.0 and 0.0 stay apart).
using BatchKey = std::tuple<std::uint64_t, std::uint64_t, std::uint64_t,
                            std::uint64_t, int, std::uint64_t>;
BatchKey KeyOf(const Case& c) {
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  return {bits(c.limb.root.x),       bits(c.limb.root.y),
          bits(c.limb.upper_length), bits(c.limb.lower_length),
          static_cast<int>(c.bend),  bits(c.tolerance)};
}

std::map<BatchKey, std::vector<std::size_t>> GroupForBatch(
    const std::vector<CaseResult>& results) {
  std::map<BatchKey, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (!results[i].spatial && BatchCompatible(results[i].named.c)) {
      groups[KeyOf(results[i].named.c)].push_back(i);
    }
  }
  return groups;
}

// Records SolveBatch as skipped for the planar cases it cannot carry.
void MarkBatchSkipped(std::vector<CaseResult>& results) {
  for (CaseResult& r : results) {
    if (!r.spatial && !BatchCompatible(r.named.c)) {
      r.skipped.push_back(Path::kBatch);
    }
  }
}

// --- in process --------------------------------------------------------------

Outcome FromSolver(ik::Outcome outcome) {
  switch (outcome) {
    case ik::Outcome::kReached:
      return Outcome::kReached;
    case ik::Outcome::kReachedSingular:
      return Outcome::kReachedSingular;
    case ik::Outcome::kTooFar:
      return Outcome::kTooFar;
    case ik::Outcome::kTooClose:
      return Outcome::kTooClose;
    case ik::Outcome::kTargetAtRoot:
      return Outcome::kTargetAtRoot;
    case ik::Outcome::kLimited:
      return Outcome::kLimited;
  }
  return Outcome::kUnspecified;
}

ik::Limb2 ToSolver(const Limb& limb) {
  return {{limb.root.x, limb.root.y}, limb.upper_length, limb.lower_length};
}

ik::SolveOptions SolverOptions(const Case& c) {
  ik::SolveOptions o;
  o.bend =
      c.bend == Bend::kNegative ? ik::Bend::kNegative : ik::Bend::kPositive;
  o.tolerance = c.tolerance;
  o.reference_direction = {c.reference_direction.x, c.reference_direction.y};
  if (c.limits) {
    o.limits =
        ik::JointLimits{c.limits->shoulder_min_rad, c.limits->shoulder_max_rad,
                        c.limits->elbow_min_rad, c.limits->elbow_max_rad};
  }
  o.stretch = {c.stretch.enabled, c.stretch.max_ratio};
  o.soften = c.soften;
  return o;
}

ik::Vec3 ToSolver(const Vec3& v) { return {v.x, v.y, v.z}; }
Vec3 FromSolver(const ik::Vec3& v) { return {v.x, v.y, v.z}; }

Pose FromSolver(const ik::Pose2& p) {
  Pose pose;
  pose.shoulder_angle_rad = p.shoulder_angle_rad;
  pose.elbow_angle_rad = p.elbow_angle_rad;
  pose.elbow = Vec2{p.elbow.x, p.elbow.y};
  pose.end = {p.end.x, p.end.y};
  return pose;
}

class InProcess : public AnswerSource {
 public:
  std::string Describe() const override { return "in-process"; }

  absl::Status Answer(std::vector<CaseResult>& results,
                      const ProgressFn& progress) override {
    MarkBatchSkipped(results);
    for (std::size_t i = 0; i < results.size(); ++i) {
      PathResult r;
      r.answered = true;
      if (results[i].spatial) {
        r.path = Path::kSolve3;
        r.claim3 = AnalyticClaim3(*results[i].spatial);
      } else {
        r.path = Path::kSolve;
        r.claim = AnalyticClaim(results[i].named.c);
      }
      results[i].paths.push_back(r);
      if (progress && i % kProgressEvery == 0) {
        progress("Solve", i, results.size());
      }
    }
    for (const auto& [key, indices] : GroupForBatch(results)) {
      const Case& first = results[indices[0]].named.c;
      const std::size_t n = indices.size();
      std::vector<double> x(n), y(n), shoulder(n), elbow(n), miss(n), ex(n),
          ey(n);
      std::vector<ik::Outcome> outcome(n);
      for (std::size_t k = 0; k < n; ++k) {
        x[k] = results[indices[k]].named.c.target.x;
        y[k] = results[indices[k]].named.c.target.y;
      }
      ik::SolveOptions options = SolverOptions(first);
      options.reference_direction = {1.0, 0.0};
      ik::SolveTwoBoneBatch(ToSolver(first.limb), x, y, options,
                            {outcome, shoulder, elbow, miss, ex, ey});
      for (std::size_t k = 0; k < n; ++k) {
        PathResult r;
        r.path = Path::kBatch;
        r.answered = true;
        r.claim.outcome = FromSolver(outcome[k]);
        r.claim.pose.shoulder_angle_rad = shoulder[k];
        r.claim.pose.elbow_angle_rad = elbow[k];
        r.claim.pose.end = {ex[k], ey[k]};
        r.claim.miss_distance = miss[k];
        results[indices[k]].paths.push_back(r);
      }
    }
    return absl::OkStatus();
  }
};

// --- over gRPC ---------------------------------------------------------------

std::string StatusText(const grpc::Status& status) {
  return text::Cat("rpc failed: ", static_cast<int>(status.error_code()), " ",
                   status.error_message());
}

class Server : public AnswerSource {
 public:
  Server(const ServerOptions& options, std::shared_ptr<grpc::Channel> channel)
      : options_(options),
        channel_(std::move(channel)),
        stub_(v1::IkService::NewStub(channel_)) {}

  std::string Describe() const override { return "server " + options_.address; }

  absl::Status Answer(std::vector<CaseResult>& results,
                      const ProgressFn& progress) override {
    std::vector<std::size_t> planar, spatial;
    for (std::size_t i = 0; i < results.size(); ++i) {
      (results[i].spatial ? spatial : planar).push_back(i);
    }
    MarkBatchSkipped(results);
    std::vector<PathResult> solve(results.size()), batch(results.size()),
        stream(results.size());
    std::vector<bool> in_batch(results.size(), false);
    AnswerUnary(results, planar, solve, progress);
    AnswerBatch(results, batch, in_batch, progress);
    AnswerStream(results, planar, stream, progress);
    AnswerUnary(results, spatial, solve, progress);
    AnswerStream(results, spatial, stream, progress);
    for (std::size_t i = 0; i < results.size(); ++i) {
      results[i].paths.push_back(std::move(solve[i]));
      if (in_batch[i]) results[i].paths.push_back(std::move(batch[i]));
      results[i].paths.push_back(std::move(stream[i]));
    }
    return absl::OkStatus();
  }

 private:
  std::chrono::system_clock::time_point Deadline() const {
    return std::chrono::system_clock::now() + options_.rpc_deadline;
  }

  // Solve (planar) or Solve3 (spatial) for results[indices[k]], into
  // out[indices[k]]; all indices of one kind.
  void AnswerUnary(const std::vector<CaseResult>& results,
                   const std::vector<std::size_t>& indices,
                   std::vector<PathResult>& out, const ProgressFn& progress) {
    if (indices.empty()) return;
    const bool spatial = results[indices[0]].spatial.has_value();
    const std::string_view stage =
        PathName(spatial ? Path::kSolve3 : Path::kSolve);
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::mutex progress_mutex;
    const auto work = [&] {
      for (std::size_t k = next++; k < indices.size(); k = next++) {
        const std::size_t i = indices[k];
        grpc::ClientContext context;
        context.set_deadline(Deadline());
        PathResult& r = out[i];
        grpc::Status status;
        if (spatial) {
          r.path = Path::kSolve3;
          v1::Solve3Response response;
          status = stub_->Solve3(&context, ToSolve3Request(*results[i].spatial),
                                 &response);
          if (status.ok()) r.claim3 = Claim3FromResponse(response);
        } else {
          r.path = Path::kSolve;
          v1::SolveResponse response;
          status = stub_->Solve(&context, ToSolveRequest(results[i].named.c),
                                &response);
          if (status.ok()) r.claim = ClaimFromResponse(response);
        }
        if (status.ok()) {
          r.answered = true;
        } else {
          r.error = StatusText(status);
        }
        const std::size_t d = ++done;
        if (progress && d % kProgressEvery == 0) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress(stage, d, indices.size());
        }
      }
    };
    std::vector<std::thread> threads;
    for (int t = 1; t < std::max(1, options_.solve_threads); ++t) {
      threads.emplace_back(work);
    }
    work();
    for (std::thread& t : threads) t.join();
  }

  void AnswerBatch(const std::vector<CaseResult>& results,
                   std::vector<PathResult>& out, std::vector<bool>& in_batch,
                   const ProgressFn& progress) {
    std::size_t done = 0;
    const std::size_t chunk = std::max<std::size_t>(1, options_.batch_size);
    for (const auto& [key, indices] : GroupForBatch(results)) {
      for (std::size_t begin = 0; begin < indices.size(); begin += chunk) {
        const std::size_t end = std::min(indices.size(), begin + chunk);
        std::vector<Vec2> targets;
        for (std::size_t k = begin; k < end; ++k) {
          targets.push_back(results[indices[k]].named.c.target);
        }
        const Case& first = results[indices[begin]].named.c;
        grpc::ClientContext context;
        context.set_deadline(Deadline());
        v1::SolveBatchResponse response;
        const grpc::Status status = stub_->SolveBatch(
            &context,
            ToBatchRequest(first.limb, first.bend, first.tolerance, targets),
            &response);
        for (std::size_t k = begin; k < end; ++k) {
          PathResult& r = out[indices[k]];
          in_batch[indices[k]] = true;
          r.path = Path::kBatch;
          if (!status.ok()) {
            r.error = StatusText(status);
            continue;
          }
          std::optional<Claim> claim = ClaimFromBatch(response, k - begin);
          if (!claim) {
            r.error = "SolveBatch answered fewer entries than targets";
            continue;
          }
          r.answered = true;
          r.claim = *claim;
        }
        done += end - begin;
        if (progress) progress("SolveBatch", done, results.size());
      }
    }
  }

  // One SolveStream (planar) or Solve3Stream (spatial) call for all of
  // `indices`, answered in order.
  void AnswerStream(const std::vector<CaseResult>& results,
                    const std::vector<std::size_t>& indices,
                    std::vector<PathResult>& out, const ProgressFn& progress) {
    if (indices.empty()) return;
    if (results[indices[0]].spatial) {
      RunStream<v1::Solve3Request, v1::Solve3Response>(
          Path::kStream3,
          [&](grpc::ClientContext* context) {
            return stub_->Solve3Stream(context);
          },
          [&](std::size_t i) { return ToSolve3Request(*results[i].spatial); },
          [](const v1::Solve3Response& response, PathResult& r) {
            r.claim3 = Claim3FromResponse(response);
          },
          indices, out, progress);
    } else {
      RunStream<v1::SolveRequest, v1::SolveResponse>(
          Path::kStream,
          [&](grpc::ClientContext* context) {
            return stub_->SolveStream(context);
          },
          [&](std::size_t i) { return ToSolveRequest(results[i].named.c); },
          [](const v1::SolveResponse& response, PathResult& r) {
            r.claim = ClaimFromResponse(response);
          },
          indices, out, progress);
    }
  }

  template <typename Request, typename Response, typename Open,
            typename MakeRequest, typename TakeResponse>
  void RunStream(Path path, const Open& open, const MakeRequest& make_request,
                 const TakeResponse& take_response,
                 const std::vector<std::size_t>& indices,
                 std::vector<PathResult>& out, const ProgressFn& progress) {
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    auto stream = open(&context);
    // Writing and reading at once keeps the pipe full without unbounded
    // buffering on either side.
    std::thread writer([&] {
      for (std::size_t i : indices) {
        if (!stream->Write(make_request(i))) break;
      }
      stream->WritesDone();
    });
    std::size_t k = 0;
    Response response;
    for (; k < indices.size() && stream->Read(&response); ++k) {
      PathResult& r = out[indices[k]];
      r.path = path;
      r.answered = true;
      take_response(response, r);
      if (progress && k % kProgressEvery == 0) {
        progress(PathName(path), k, indices.size());
      }
    }
    // Drain anything unexpected so Finish() can complete.
    while (stream->Read(&response)) {
    }
    writer.join();
    const grpc::Status status = stream->Finish();
    for (; k < indices.size(); ++k) {
      PathResult& r = out[indices[k]];
      r.path = path;
      r.error = status.ok()
                    ? text::Cat(PathName(path), " ended before answering")
                    : StatusText(status);
    }
  }

  ServerOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::IkService::Stub> stub_;
};

// Why the claims of paths `a` and `b` disagree, or empty: outcomes, the sign
// of the bend, the claimed ends and the misses must match (to the verifier's
// rounding allowance). The angles themselves are not compared: each path's
// pose is verified on its own, and near a singular pose two equally right
// answers differ in angle by rounding amplified by ~1 / |sin(elbow)| (the
// elbow of a limb 1e-4 rad from stretched can sit 1e-9 lengths apart in two
// correct answers whose ends agree to 1e-16).
std::string Disagreement(const Case& c, const SuiteOptions& options,
                         const PathResult& a, const PathResult& b) {
  const Geometry g = MeasureGeometry(c);
  const double eps = std::numeric_limits<double>::epsilon();
  const double slack =
      options.verifier.rounding_factor * eps *
      (std::abs(c.limb.root.x) + std::abs(c.limb.root.y) + g.sum + g.distance);
  const std::string prefix =
      text::Cat(PathName(b.path), " vs ", PathName(a.path), ": ");
  if (a.claim.outcome != b.claim.outcome) {
    return text::Cat(prefix, "outcome ", OutcomeName(b.claim.outcome), " vs ",
                     OutcomeName(a.claim.outcome));
  }
  const Pose& pa = a.claim.pose;
  const Pose& pb = b.claim.pose;
  for (const PathResult* p : {&a, &b}) {
    const Pose& pose = p->claim.pose;
    for (double v : {pose.shoulder_angle_rad, pose.elbow_angle_rad, pose.end.x,
                     pose.end.y, p->claim.miss_distance}) {
      // Such an answer fails the check "finite" on its own.
      if (!std::isfinite(v)) return "";
    }
  }
  if (std::signbit(pa.elbow_angle_rad) != std::signbit(pb.elbow_angle_rad) &&
      pa.elbow_angle_rad != 0.0 && pb.elbow_angle_rad != 0.0) {
    return text::Cat(prefix, "elbow angle ", pb.elbow_angle_rad, " vs ",
                     pa.elbow_angle_rad, " (opposite bends)");
  }
  const double end = Distance(pb.end, pa.end);
  const double miss = std::abs(b.claim.miss_distance - a.claim.miss_distance);
  if (!(end <= slack) || !(miss <= slack)) {
    return text::Cat(prefix, "end (", pb.end.x, ", ", pb.end.y, ") vs (",
                     pa.end.x, ", ", pa.end.y, "): ", end, " apart, misses ",
                     miss, " apart (allowed ", slack, ")");
  }
  return "";
}

// As Disagreement, for two answers to a spatial case: outcomes, the claimed
// ends, elbows and misses must match to the rounding allowance.
std::string Disagreement3(const Case3& c, const SuiteOptions& options,
                          const PathResult& a, const PathResult& b) {
  const double eps = std::numeric_limits<double>::epsilon();
  const Vec3& root = c.limb.root;
  const double d =
      std::hypot(c.target.x - root.x, c.target.y - root.y, c.target.z - root.z);
  const double scale = std::abs(root.x) + std::abs(root.y) + std::abs(root.z) +
                       c.limb.upper_length + c.limb.lower_length + d;
  // Stretch scales positions by up to max_ratio.
  const double slack =
      options.verifier.rounding_factor * eps * scale *
      (c.stretch.enabled ? std::max(1.0, c.stretch.max_ratio) : 1.0);
  const std::string prefix =
      text::Cat(PathName(b.path), " vs ", PathName(a.path), ": ");
  if (a.claim3.outcome != b.claim3.outcome) {
    return text::Cat(prefix, "outcome ", OutcomeName(b.claim3.outcome), " vs ",
                     OutcomeName(a.claim3.outcome));
  }
  const auto apart = [](const Vec3& p, const Vec3& q) {
    return std::hypot(p.x - q.x, p.y - q.y, p.z - q.z);
  };
  const double end = apart(a.claim3.end, b.claim3.end);
  const double elbow = apart(a.claim3.elbow, b.claim3.elbow);
  const double miss = std::abs(a.claim3.miss_distance - b.claim3.miss_distance);
  // Non-finite answers fail the check "finite" on their own.
  if (!std::isfinite(end + elbow + miss)) return "";
  if (!(end <= slack) || !(elbow <= slack) || !(miss <= slack)) {
    return text::Cat(prefix, "ends ", end, " apart, elbows ", elbow,
                     " apart, misses ", miss, " apart (allowed ", slack, ")");
  }
  return "";
}

}  // namespace

std::string_view FeatureName(Feature feature) {
  switch (feature) {
    case Feature::kPlanar:
      return "planar";
    case Feature::kLimits:
      return "limits";
    case Feature::kStretch:
      return "stretch";
    case Feature::kSoften:
      return "soften";
    case Feature::kSpatial:
      return "3d";
    case Feature::kSpatialStretch:
      return "3d_stretch";
    case Feature::kSpatialSoften:
      return "3d_soften";
  }
  return "unknown";
}

Feature CaseResult::feature() const {
  if (spatial) {
    if (spatial->stretch.enabled) return Feature::kSpatialStretch;
    if (spatial->soften != 0.0) return Feature::kSpatialSoften;
    return Feature::kSpatial;
  }
  if (named.c.limits) return Feature::kLimits;
  if (named.c.stretch.enabled) return Feature::kStretch;
  if (named.c.soften != 0.0) return Feature::kSoften;
  return Feature::kPlanar;
}

CaseResult SpatialResult(NamedCase3 named) {
  CaseResult result;
  const Case3& c = named.c;
  const Vec3& root = c.limb.root;
  Case planar;
  planar.limb = {{0.0, 0.0}, c.limb.upper_length, c.limb.lower_length};
  planar.target = {
      std::hypot(c.target.x - root.x, c.target.y - root.y, c.target.z - root.z),
      0.0};
  planar.bend = Bend::kNegative;
  planar.tolerance = c.tolerance;
  planar.stretch = c.stretch;
  planar.soften = c.soften;
  result.named = {std::move(named.name), planar};
  result.spatial = c;
  return result;
}

std::string_view PathName(Path path) {
  switch (path) {
    case Path::kSolve:
      return "Solve";
    case Path::kBatch:
      return "SolveBatch";
    case Path::kStream:
      return "SolveStream";
    case Path::kSolve3:
      return "Solve3";
    case Path::kStream3:
      return "Solve3Stream";
  }
  return "unknown";
}

bool CaseResult::passed() const {
  if (paths.empty() || !disagreements.empty()) return false;
  for (const PathResult& p : paths) {
    if (!p.answered || !p.report.passed()) return false;
  }
  return true;
}

EdgeClass CaseResult::edge_class() const {
  for (const PathResult& p : paths) {
    if (p.answered) return p.report.edge_class;
  }
  return ClassifyGeometry(MeasureGeometry(named.c));
}

double CaseResult::relative_position_error() const {
  double worst = 0.0;
  for (const PathResult& p : paths) {
    if (p.answered) worst = std::max(worst, p.report.relative_position_error);
  }
  return worst;
}

double CaseResult::relative_miss_gap() const {
  double worst = -std::numeric_limits<double>::infinity();
  for (const PathResult& p : paths) {
    if (p.answered) worst = std::max(worst, p.report.relative_miss_gap);
  }
  return std::isfinite(worst) ? worst : 0.0;
}

double CaseResult::ceres_seconds() const {
  double total = 0.0;
  for (const PathResult& p : paths) {
    if (p.answered) total += p.report.optimum.seconds;
  }
  return total;
}

Claim AnalyticClaim(const Case& c) {
  const ik::Solution2 s = ik::SolveTwoBone(
      ToSolver(c.limb), {c.target.x, c.target.y}, SolverOptions(c));
  Claim claim;
  claim.outcome = FromSolver(s.outcome);
  claim.pose = FromSolver(s.pose);
  claim.miss_distance = s.miss_distance;
  claim.reports_other_pose = true;
  if (s.has_other_pose) claim.other_pose = FromSolver(s.other_pose);
  claim.stretch_factor = s.stretch_factor;
  claim.soften_distance = s.soften_distance;
  return claim;
}

Claim3 AnalyticClaim3(const Case3& c) {
  ik::Solve3Options options;
  options.tolerance = c.tolerance;
  options.stretch = {c.stretch.enabled, c.stretch.max_ratio};
  options.soften = c.soften;
  const ik::Solution3 s = ik::SolveTwoBone3(
      {ToSolver(c.limb.root), c.limb.upper_length, c.limb.lower_length},
      ToSolver(c.target), ToSolver(c.pole), options);
  Claim3 claim;
  claim.outcome = FromSolver(s.outcome);
  claim.elbow = FromSolver(s.elbow);
  claim.end = FromSolver(s.end);
  claim.elbow_angle_rad = s.elbow_angle_rad;
  claim.bend_normal = FromSolver(s.bend_normal);
  claim.miss_distance = s.miss_distance;
  claim.stretch_factor = s.stretch_factor;
  claim.soften_distance = s.soften_distance;
  return claim;
}

std::unique_ptr<AnswerSource> InProcessSource() {
  return std::make_unique<InProcess>();
}

absl::StatusOr<std::unique_ptr<AnswerSource>> ConnectToServer(
    const ServerOptions& options) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  auto channel = grpc::CreateCustomChannel(
      options.address, grpc::InsecureChannelCredentials(), args);
  if (!channel->WaitForConnected(std::chrono::system_clock::now() +
                                 options.connect_timeout)) {
    return absl::UnavailableError(
        text::Cat("cannot connect to ", options.address, " within ",
                  static_cast<long>(options.connect_timeout.count()), " s"));
  }
  return std::unique_ptr<AnswerSource>(
      std::make_unique<Server>(options, std::move(channel)));
}

void VerifyResults(const SuiteOptions& options,
                   std::vector<CaseResult>& results,
                   const ProgressFn& progress) {
  const auto verify_one = [&options](CaseResult& result) {
    const PathResult* reference = nullptr;
    for (PathResult& p : result.paths) {
      if (!p.answered) continue;
      p.report = result.spatial
                     ? Verify3(options.verifier, *result.spatial, p.claim3)
                     : Verify(options.verifier, result.named.c, p.claim);
      if (reference == nullptr) {
        reference = &p;
        continue;
      }
      std::string d =
          result.spatial
              ? Disagreement3(*result.spatial, options, *reference, p)
              : Disagreement(result.named.c, options, *reference, p);
      if (!d.empty()) result.disagreements.push_back(std::move(d));
    }
  };
  // Blocks small enough to balance the costlier cases (limits, 3D) across
  // threads, large enough that the shared counter is not contended.
  constexpr std::size_t kBlock = 64;
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  const auto work = [&] {
    for (std::size_t begin = next.fetch_add(kBlock); begin < results.size();
         begin = next.fetch_add(kBlock)) {
      const std::size_t end = std::min(results.size(), begin + kBlock);
      for (std::size_t i = begin; i < end; ++i) verify_one(results[i]);
      const std::size_t before = done.fetch_add(end - begin);
      if (progress &&
          before / kProgressEvery != (before + end - begin) / kProgressEvery) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress("verified", before + end - begin, results.size());
      }
    }
  };
  const int threads =
      options.threads > 0
          ? options.threads
          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(work);
  work();
  for (std::thread& t : workers) t.join();
  if (progress) progress("verified", results.size(), results.size());
}

}  // namespace ik::verify
