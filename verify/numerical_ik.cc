// Multi-start Levenberg-Marquardt over (shoulder, elbow).
#include "verify/numerical_ik.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "ceres/tiny_solver.h"
#include "ceres/tiny_solver_autodiff_function.h"
#include "verify/geometry.h"

namespace ik::verify {
namespace {

// Targets farther than this many total lengths are pulled in along their ray
// for the optimiser (see Minimize's comment).
constexpr double kMaxTargetRatio = 1e6;
// Offset of the grid from its symmetric points, radians: a start exactly
// stretched toward the target, say, has a zero gradient for every target on
// that line and would never move.
constexpr double kGridOffsetRad = 0.1;
// Narrower limit intervals are held constant by MinimizeInBox.
constexpr double kMinBoxWidthRad = 1e-15;

struct StartResult {
  double shoulder_rad = 0.0;
  double elbow_rad = 0.0;
  int iterations = 0;
  ceres::TerminationType termination_type = ceres::NO_CONVERGENCE;
  const char* termination = "";
};

template <typename Functor>
using TinySolverFor =
    ceres::TinySolver<ceres::TinySolverAutoDiffFunction<Functor, 2, 2>>;

template <typename Solver>
const char* TinyStatusName(typename Solver::Status status) {
  switch (status) {
    case Solver::GRADIENT_TOO_SMALL:
      return "GRADIENT_TOO_SMALL";
    case Solver::RELATIVE_STEP_SIZE_TOO_SMALL:
      return "RELATIVE_STEP_SIZE_TOO_SMALL";
    case Solver::COST_TOO_SMALL:
      return "COST_TOO_SMALL";
    case Solver::HIT_MAX_ITERATIONS:
      return "HIT_MAX_ITERATIONS";
    case Solver::COST_CHANGE_TOO_SMALL:
      return "COST_CHANGE_TOO_SMALL";
  }
  return "UNKNOWN";
}

// ceres::Solve's options for a 2-angle problem: dense QR, one thread, the
// tolerances of `options` but the iteration limit and parameter tolerance
// given, silent unless options.verbose.
ceres::Solver::Options CeresSolveOptions(const MinimizeOptions& options,
                                         int max_num_iterations,
                                         double parameter_tolerance) {
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = max_num_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = parameter_tolerance;
  solver_options.initial_trust_region_radius =
      options.initial_trust_region_radius;
  solver_options.num_threads = 1;
  solver_options.logging_type =
      options.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = options.verbose;
  return solver_options;
}

// One Ceres minimiser of `Functor`'s squared norm for one case, run from
// several starts.
template <typename Functor>
class Runner {
 public:
  Runner(const MinimizeOptions& options, int max_num_iterations,
         double parameter_tolerance, const Functor& functor)
      : engine_(options.engine), functor_(functor), tiny_function_(functor_) {
    if (engine_ == Engine::kTinySolver) {
      tiny_.options.max_num_iterations = max_num_iterations;
      tiny_.options.gradient_tolerance = options.gradient_tolerance;
      tiny_.options.parameter_tolerance = parameter_tolerance;
      // TinySolver's function tolerance is absolute, which means nothing for
      // costs that range over 1e-30 ... 1e12: rely on the other tests.
      tiny_.options.function_tolerance = 0.0;
      tiny_.options.cost_threshold = options.cost_threshold;
      tiny_.options.initial_trust_region_radius =
          options.initial_trust_region_radius;
    } else {
      problem_ = std::make_unique<ceres::Problem>();
      problem_->AddResidualBlock(
          new ceres::AutoDiffCostFunction<Functor, 2, 2>(new Functor(functor)),
          nullptr, ceres_angles_);
      ceres_options_ =
          CeresSolveOptions(options, max_num_iterations, parameter_tolerance);
    }
  }

  StartResult Run(double shoulder_rad, double elbow_rad) {
    StartResult result;
    if (engine_ == Engine::kTinySolver) {
      using Solver = TinySolverFor<Functor>;
      Eigen::Vector2d x(shoulder_rad, elbow_rad);
      const typename Solver::Summary& summary = tiny_.Solve(tiny_function_, &x);
      result.shoulder_rad = x[0];
      result.elbow_rad = x[1];
      result.iterations = summary.iterations;
      result.termination_type = summary.status == Solver::HIT_MAX_ITERATIONS
                                    ? ceres::NO_CONVERGENCE
                                    : ceres::CONVERGENCE;
      result.termination = TinyStatusName<Solver>(summary.status);
    } else {
      ceres_angles_[0] = shoulder_rad;
      ceres_angles_[1] = elbow_rad;
      ceres::Solver::Summary summary;
      ceres::Solve(ceres_options_, problem_.get(), &summary);
      result.shoulder_rad = ceres_angles_[0];
      result.elbow_rad = ceres_angles_[1];
      result.iterations = static_cast<int>(summary.iterations.size());
      result.termination_type = summary.termination_type;
      result.termination =
          ceres::TerminationTypeToString(summary.termination_type);
    }
    return result;
  }

 private:
  Engine engine_;
  Functor functor_;
  ceres::TinySolverAutoDiffFunction<Functor, 2, 2> tiny_function_;
  TinySolverFor<Functor> tiny_;
  double ceres_angles_[2] = {0.0, 0.0};
  // Only for Engine::kCeresSolver: building one costs more than a whole
  // TinySolver run.
  std::unique_ptr<ceres::Problem> problem_;
  ceres::Solver::Options ceres_options_;
};

// `c`'s lengths and target offset in units of the total length s (g.sum), so
// that the optimiser's tolerances mean the same for every limb size; a target
// farther than kMaxTargetRatio s is brought in to that distance, same
// direction.
LimbAndTarget Scaled(const Case& c, const Geometry& g) {
  LimbAndTarget scaled{c.limb.upper_length / g.sum,
                       c.limb.lower_length / g.sum,
                       {g.offset.x / g.sum, g.offset.y / g.sum}};
  if (!(g.distance <= kMaxTargetRatio * g.sum)) {
    scaled.target = {kMaxTargetRatio * std::cos(g.target_angle_rad),
                     kMaxTargetRatio * std::sin(g.target_angle_rad)};
  }
  return scaled;
}

}  // namespace

ceres::CostFunction* EndEffectorResidual::Create(double upper_length,
                                                 double lower_length,
                                                 Vec2 target) {
  return new ceres::AutoDiffCostFunction<EndEffectorResidual, 2, 2>(
      new EndEffectorResidual(upper_length, lower_length, target));
}

NumericalOptimum Minimize(const MinimizeOptions& options, const Case& c,
                          const Pose* claim_start) {
  const auto start_time = std::chrono::steady_clock::now();
  const Geometry g = MeasureGeometry(c);
  const double upper = c.limb.upper_length;
  const double lower = c.limb.lower_length;
  const LimbAndTarget scaled = Scaled(c, g);
  Runner<EndEffectorResidual> runner(
      options, options.max_num_iterations, options.parameter_tolerance,
      EndEffectorResidual(scaled.upper_length, scaled.lower_length,
                          scaled.target));
  Runner<StationarityResidual> polisher(
      options, options.polish_max_iterations,
      options.polish_parameter_tolerance,
      StationarityResidual(scaled.upper_length, scaled.lower_length,
                           scaled.target));

  NumericalOptimum best;
  best.miss_distance = std::numeric_limits<double>::infinity();
  // No pose does better than the triangle inequality allows: |end - root|
  // lies in [f, s] for every pose.
  const double lower_bound = std::max({0.0, g.beyond_reach, g.inside_hole});
  const double early_exit_miss =
      lower_bound + options.early_exit_relative_miss * (g.sum + g.distance);
  // The miss is measured unscaled, to the real target, with the verifier's
  // forward kinematics: the optimiser's own cost is not trusted.
  const auto miss_of = [&](const StartResult& r) {
    if (!std::isfinite(r.shoulder_rad) || !std::isfinite(r.elbow_rad)) {
      return std::numeric_limits<double>::infinity();
    }
    return Distance(
        ForwardOffsets(upper, lower, r.shoulder_rad, r.elbow_rad).end,
        g.offset);
  };
  const auto run_start = [&](double shoulder_rad, double elbow_rad,
                             bool from_claim) {
    StartResult r = runner.Run(shoulder_rad, elbow_rad);
    ++best.starts;
    best.total_iterations += r.iterations;
    double miss = miss_of(r);
    bool polished = false;
    std::string termination = r.termination;
    if (options.polish && std::isfinite(miss) && miss > early_exit_miss) {
      const StartResult p = polisher.Run(r.shoulder_rad, r.elbow_rad);
      best.total_iterations += p.iterations;
      const double polished_miss = miss_of(p);
      if (polished_miss < miss) {
        miss = polished_miss;
        polished = true;
        termination += std::string(", polished: ") + p.termination;
        r.iterations += p.iterations;
        r.shoulder_rad = p.shoulder_rad;
        r.elbow_rad = p.elbow_rad;
        r.termination_type = p.termination_type;
      }
    }
    if (!(miss < best.miss_distance)) return;
    best.miss_distance = miss;
    best.shoulder_angle_rad = WrapAngle(r.shoulder_rad);
    best.elbow_angle_rad = WrapAngle(r.elbow_rad);
    best.reach =
        Norm(ForwardOffsets(upper, lower, r.shoulder_rad, r.elbow_rad).end);
    best.iterations = r.iterations;
    best.termination_type = r.termination_type;
    best.termination = termination;
    best.best_from_claim = from_claim;
    best.polished = polished;
  };
  const auto done = [&] {
    return options.early_exit && best.miss_distance <= early_exit_miss;
  };

  const int n = std::max(1, options.grid_size);
  const double step = 2.0 * kPi / n;
  for (int i = 0; i < n && !done(); ++i) {
    for (int j = 0; j < n && !done(); ++j) {
      const double shoulder =
          g.target_angle_rad - kPi + (i + 0.5) * step + kGridOffsetRad;
      const double elbow = -kPi + (j + 0.5) * step + kGridOffsetRad;
      run_start(shoulder, elbow, false);
    }
  }
  const bool claim_usable = options.start_from_claim &&
                            claim_start != nullptr &&
                            std::isfinite(claim_start->shoulder_angle_rad) &&
                            std::isfinite(claim_start->elbow_angle_rad);
  if (claim_usable && !done()) {
    run_start(claim_start->shoulder_angle_rad, claim_start->elbow_angle_rad,
              true);
  }
  best.early_exit = best.starts < n * n + (claim_usable ? 1 : 0);
  if (!std::isfinite(best.miss_distance)) best.termination = "FAILURE";
  best.seconds = std::chrono::duration<double>(
                     std::chrono::steady_clock::now() - start_time)
                     .count();
  return best;
}

NumericalOptimum MinimizeInBox(const MinimizeOptions& options, const Case& c,
                               const JointLimits& box,
                               const Pose* claim_start) {
  const auto start_time = std::chrono::steady_clock::now();
  const Geometry g = MeasureGeometry(c);
  const double upper = c.limb.upper_length;
  const double lower = c.limb.lower_length;
  const LimbAndTarget scaled = Scaled(c, g);
  const double lo[2] = {box.shoulder_min_rad, box.elbow_min_rad};
  const double hi[2] = {box.shoulder_max_rad, box.elbow_max_rad};
  // A zero-width interval is held constant (a subset manifold): Ceres'
  // bounded minimiser wants lower < upper.
  std::vector<int> fixed;
  for (int k = 0; k < 2; ++k) {
    if (!(hi[k] - lo[k] > kMinBoxWidthRad)) fixed.push_back(k);
  }
  double angles[2] = {lo[0], lo[1]};
  ceres::Problem problem;
  problem.AddResidualBlock(
      EndEffectorResidual::Create(scaled.upper_length, scaled.lower_length,
                                  scaled.target),
      nullptr, angles);
  if (fixed.size() == 2) {
    problem.SetParameterBlockConstant(angles);
  } else {
    if (!fixed.empty()) {
      problem.SetManifold(angles, new ceres::SubsetManifold(2, fixed));
    }
    for (int k = 0; k < 2; ++k) {
      if (hi[k] - lo[k] > kMinBoxWidthRad) {
        problem.SetParameterLowerBound(angles, k, lo[k]);
        problem.SetParameterUpperBound(angles, k, hi[k]);
      }
    }
  }
  const ceres::Solver::Options solver_options = CeresSolveOptions(
      options, options.max_num_iterations, options.parameter_tolerance);

  NumericalOptimum best;
  best.miss_distance = std::numeric_limits<double>::infinity();
  const auto clamp_into = [&](int k, double v) {
    return std::clamp(v, lo[k], hi[k]);
  };
  const auto run_start = [&](double shoulder_rad, double elbow_rad,
                             bool from_claim) {
    angles[0] = clamp_into(0, shoulder_rad);
    angles[1] = clamp_into(1, elbow_rad);
    ceres::Solver::Summary summary;
    if (fixed.size() < 2) ceres::Solve(solver_options, &problem, &summary);
    ++best.starts;
    const int iterations = static_cast<int>(summary.iterations.size());
    best.total_iterations += iterations;
    // The result is clamped once more (rounding) and measured with the
    // verifier's own forward kinematics, unscaled, to the real target.
    const double shoulder = clamp_into(0, angles[0]);
    const double elbow = clamp_into(1, angles[1]);
    if (!std::isfinite(shoulder) || !std::isfinite(elbow)) return;
    const double miss =
        Distance(ForwardOffsets(upper, lower, shoulder, elbow).end, g.offset);
    if (!(miss < best.miss_distance)) return;
    best.miss_distance = miss;
    best.shoulder_angle_rad = shoulder;
    best.elbow_angle_rad = elbow;
    best.reach = Norm(ForwardOffsets(upper, lower, shoulder, elbow).end);
    best.iterations = iterations;
    best.termination_type =
        fixed.size() < 2 ? summary.termination_type : ceres::CONVERGENCE;
    best.termination =
        fixed.size() < 2
            ? ceres::TerminationTypeToString(summary.termination_type)
            : "FIXED";
    best.best_from_claim = from_claim;
  };
  const int n = std::max(1, options.box_grid_size);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      run_start(lo[0] + (hi[0] - lo[0]) * (i + 0.5) / n,
                lo[1] + (hi[1] - lo[1]) * (j + 0.5) / n, false);
    }
  }
  // The corners: the optimum lies on the boundary whenever the box excludes
  // every pose that reaches.
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j)
      run_start(i ? hi[0] : lo[0], j ? hi[1] : lo[1], false);
  }
  if (options.start_from_claim && claim_start != nullptr &&
      std::isfinite(claim_start->shoulder_angle_rad) &&
      std::isfinite(claim_start->elbow_angle_rad)) {
    double shoulder = claim_start->shoulder_angle_rad;
    // +pi is the same direction as -pi: a claim at +pi starts at the bound.
    if (shoulder > hi[0] && shoulder - 2 * kPi >= lo[0] - kMinBoxWidthRad) {
      shoulder -= 2 * kPi;
    }
    run_start(shoulder, claim_start->elbow_angle_rad, true);
  }
  if (!std::isfinite(best.miss_distance)) best.termination = "FAILURE";
  best.seconds = std::chrono::duration<double>(
                     std::chrono::steady_clock::now() - start_time)
                     .count();
  return best;
}

}  // namespace ik::verify
