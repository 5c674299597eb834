// The bad-input rows: one valid request per type, one broken rule per row.
#include "tests/bad_input_cases.h"

#include <iterator>
#include <limits>
#include <utility>

#include "tests/service_requests.h"

namespace ik::testing {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// The batch tables' size; their messages' indices and lengths follow it.
constexpr int kBatchTargets = 10;

// `valid` with `mutate` applied, expected to be refused with `message`.
template <typename Request, typename Mutate>
BadInputCase<Request> Broken(const Request& valid, std::string name,
                             Mutate mutate, std::string message) {
  BadInputCase<Request> row{std::move(name), valid, std::move(message)};
  mutate(&row.request);
  return row;
}

v1::SolveBatchRequest ValidSolveBatch() {
  v1::SolveBatchRequest batch;
  FillPlanarLimb(batch.mutable_limb());
  batch.set_bend(v1::BEND_POSITIVE);
  for (int i = 0; i < kBatchTargets; ++i) {
    batch.add_target_x(-320 + 7.3 * i);
    batch.add_target_y(250 - 5.1 * i);
  }
  return batch;
}

v1::Solve3Request ValidSolve3() {
  v1::Solve3Request request;
  SetVec3(request.mutable_limb()->mutable_root(), 1.5, -2, 0.5);
  request.mutable_limb()->set_upper_length(104);
  request.mutable_limb()->set_lower_length(185);
  SetVec3(request.mutable_target(), 100, 50, 20);
  SetVec3(request.mutable_pole(), 0, 50, 80);
  return request;
}

// The rows of the rules all four request types share: the limb's lengths,
// the tolerance, stretch and soften each have one rule and one message.
template <typename Request>
std::vector<BadInputCase<Request>> SharedRows(const Request& valid) {
  using R = Request;
  return {
      Broken(
          valid, "upper_length_negative",
          [](R* r) { r->mutable_limb()->set_upper_length(-1); },
          "limb.upper_length must be finite and > 0 (at most 1e+300), got -1"),
      Broken(
          valid, "lower_length_zero",
          [](R* r) { r->mutable_limb()->set_lower_length(0); },
          "limb.lower_length must be finite and > 0 (at most 1e+300), got 0"),
      Broken(
          valid, "tolerance_negative", [](R* r) { r->set_tolerance(-1e-3); },
          "tolerance must be finite and >= 0 (0 = default, at most 1e+300), "
          "got -0.001"),
      Broken(
          valid, "stretch_ratio_below_one",
          [](R* r) {
            r->mutable_stretch()->set_enabled(true);
            r->mutable_stretch()->set_max_ratio(0.5);
          },
          "stretch.max_ratio must be finite and >= 1, got 0.5"),
      Broken(
          valid, "stretch_ratio_nan",
          [](R* r) {
            r->mutable_stretch()->set_enabled(true);
            r->mutable_stretch()->set_max_ratio(kNaN);
          },
          "stretch.max_ratio must be finite and >= 1, got nan"),
      Broken(
          valid, "stretch_ratio_infinite",
          [](R* r) {
            r->mutable_stretch()->set_enabled(true);
            r->mutable_stretch()->set_max_ratio(kInf);
          },
          "stretch.max_ratio must be finite and >= 1, got inf"),
      Broken(
          valid, "stretch_ratio_unset",
          [](R* r) { r->mutable_stretch()->set_enabled(true); },
          "stretch.max_ratio must be finite and >= 1, got 0"),
      Broken(
          valid, "soften_above_one", [](R* r) { r->set_soften(1.5); },
          "soften must be in [0, 1], got 1.5"),
      Broken(
          valid, "soften_negative", [](R* r) { r->set_soften(-0.25); },
          "soften must be in [0, 1], got -0.25"),
      Broken(
          valid, "soften_nan", [](R* r) { r->set_soften(kNaN); },
          "soften must be in [0, 1], got nan"),
  };
}

// Joint limits that fit any pose, for the rows that break one bound.
void SetValidLimits(v1::JointLimits* limits) {
  limits->set_shoulder_min(-1);
  limits->set_shoulder_max(1);
  limits->set_elbow_min(-2);
  limits->set_elbow_max(2);
}

// The rows of the rules only the planar requests (Solve, SolveBatch) have:
// joint limits, and what limits, stretch and soften may not be combined with.
template <typename Request>
std::vector<BadInputCase<Request>> PlanarShapingRows(const Request& valid) {
  using R = Request;
  return {
      Broken(
          valid, "shoulder_min_nan",
          [](R* r) {
            SetValidLimits(r->mutable_limits());
            r->mutable_limits()->set_shoulder_min(kNaN);
          },
          "limits.shoulder_min must be finite and within [-pi, pi], got nan"),
      Broken(
          valid, "shoulder_max_above_pi",
          [](R* r) {
            SetValidLimits(r->mutable_limits());
            r->mutable_limits()->set_shoulder_max(4);
          },
          "limits.shoulder_max must be finite and within [-pi, pi], got 4"),
      Broken(
          valid, "elbow_min_minus_infinity",
          [](R* r) {
            SetValidLimits(r->mutable_limits());
            r->mutable_limits()->set_elbow_min(-kInf);
          },
          "limits.elbow_min must be finite and within [-pi, pi], got -inf"),
      Broken(
          valid, "elbow_max_below_minus_pi",
          [](R* r) {
            SetValidLimits(r->mutable_limits());
            r->mutable_limits()->set_elbow_max(-3.5);
          },
          "limits.elbow_max must be finite and within [-pi, pi], got -3.5"),
      Broken(
          valid, "shoulder_limits_reversed",
          [](R* r) {
            r->mutable_limits()->set_shoulder_min(1);
            r->mutable_limits()->set_shoulder_max(0.5);
          },
          "limits.shoulder_min must be <= limits.shoulder_max, got 1 > 0.5"),
      Broken(
          valid, "elbow_limits_reversed",
          [](R* r) {
            r->mutable_limits()->set_elbow_min(0.25);
            r->mutable_limits()->set_elbow_max(-0.25);
          },
          "limits.elbow_min must be <= limits.elbow_max, got 0.25 > -0.25"),
      Broken(
          valid, "soften_slightly_negative", [](R* r) { r->set_soften(-0.1); },
          "soften must be in [0, 1], got -0.1"),
      Broken(
          valid, "limits_with_stretch",
          [](R* r) {
            SetValidLimits(r->mutable_limits());
            r->mutable_stretch()->set_enabled(true);
            r->mutable_stretch()->set_max_ratio(2);
          },
          "limits cannot be combined with stretch, got stretch.enabled true"),
      Broken(
          valid, "limits_with_soften",
          [](R* r) {
            SetValidLimits(r->mutable_limits());
            r->set_soften(0.2);
          },
          "limits cannot be combined with soften, got soften 0.2"),
      Broken(
          valid, "stretch_with_soften",
          [](R* r) {
            r->mutable_stretch()->set_enabled(true);
            r->mutable_stretch()->set_max_ratio(2);
            r->set_soften(0.2);
          },
          "stretch cannot be combined with soften, got soften 0.2"),
  };
}

// `shared` followed by `own`.
template <typename Request>
std::vector<BadInputCase<Request>> Join(
    std::vector<BadInputCase<Request>> shared,
    std::vector<BadInputCase<Request>> own) {
  shared.insert(shared.end(), std::make_move_iterator(own.begin()),
                std::make_move_iterator(own.end()));
  return shared;
}

// The rules of elbow_limits, which Solve3Request, Solve3BatchRequest and
// SolveJointsRequest share: each bound in [0, pi], min <= max, not with
// soften.
template <typename Request>
std::vector<BadInputCase<Request>> ElbowLimitsRows(const Request& valid) {
  using R = Request;
  const auto limits = [](R* r, double min, double max) {
    r->mutable_elbow_limits()->set_min_angle(min);
    r->mutable_elbow_limits()->set_max_angle(max);
  };
  return {
      Broken(
          valid, "elbow_limits_min_negative", [&](R* r) { limits(r, -0.1, 1); },
          "elbow_limits.min_angle must be finite and within [0, pi], got "
          "-0.1"),
      Broken(
          valid, "elbow_limits_max_above_pi",
          [&](R* r) { limits(r, 0.5, 3.5); },
          "elbow_limits.max_angle must be finite and within [0, pi], got 3.5"),
      Broken(
          valid, "elbow_limits_min_nan", [&](R* r) { limits(r, kNaN, 1); },
          "elbow_limits.min_angle must be finite and within [0, pi], got nan"),
      Broken(
          valid, "elbow_limits_out_of_order", [&](R* r) { limits(r, 2, 1); },
          "elbow_limits.min_angle must be <= elbow_limits.max_angle, got 2 > "
          "1"),
      Broken(
          valid, "elbow_limits_with_soften",
          [&](R* r) {
            limits(r, 0.2, 2.5);
            r->set_soften(0.25);
          },
          "elbow_limits cannot be combined with soften, got soften 0.25"),
  };
}

// ElbowLimitsRows and, for the spatial limb, limits with stretch.
template <typename Request>
std::vector<BadInputCase<Request>> SpatialElbowLimitsRows(
    const Request& valid) {
  using R = Request;
  return Join(ElbowLimitsRows(valid),
              {Broken(
                  valid, "elbow_limits_with_stretch",
                  [](R* r) {
                    r->mutable_elbow_limits()->set_max_angle(2);
                    r->mutable_stretch()->set_enabled(true);
                    r->mutable_stretch()->set_max_ratio(1.5);
                  },
                  "elbow_limits cannot be combined with stretch, got "
                  "stretch.enabled true")});
}

}  // namespace

std::vector<BadInputCase<v1::SolveRequest>> BadSolveCases() {
  using R = v1::SolveRequest;
  const R valid = PlanarRequest(100, 50);
  return Join(
      Join(SharedRows(valid), PlanarShapingRows(valid)),
      {
          Broken(
              valid, "target_y_nan",
              [](R* r) { r->mutable_target()->set_y(kNaN); },
              "target.y must be finite with magnitude <= 1e+300, got nan"),
          Broken(
              valid, "root_x_minus_infinity",
              [](R* r) { r->mutable_limb()->mutable_root()->set_x(-kInf); },
              "limb.root.x must be finite with magnitude <= 1e+300, got -inf"),
          Broken(
              valid, "bend_unknown",
              [](R* r) { r->set_bend(static_cast<v1::Bend>(7)); },
              "bend must be BEND_UNSPECIFIED, BEND_POSITIVE or "
              "BEND_NEGATIVE, got 7"),
      });
}

std::vector<BadInputCase<v1::SolveBatchRequest>> BadSolveBatchCases() {
  using R = v1::SolveBatchRequest;
  const R valid = ValidSolveBatch();
  return Join(
      Join(SharedRows(valid), PlanarShapingRows(valid)),
      {
          Broken(
              valid, "target_x_infinite",
              [](R* b) { b->set_target_x(7, kInf); },
              "target_x[7] must be finite with magnitude <= 1e+300, got inf"),
          Broken(
              valid, "target_y_longer", [](R* b) { b->add_target_y(3); },
              "target_x and target_y must have equal lengths, got 10 and 11"),
      });
}

std::vector<BadInputCase<v1::Solve3Request>> BadSolve3Cases() {
  using R = v1::Solve3Request;
  const R valid = ValidSolve3();
  return Join(
      Join(SharedRows(valid), SpatialElbowLimitsRows(valid)),
      {
          Broken(
              valid, "pole_x_nan", [](R* r) { r->mutable_pole()->set_x(kNaN); },
              "pole.x must be finite with magnitude <= 1e+300, got nan"),
          Broken(
              valid, "target_z_nan",
              [](R* r) { r->mutable_target()->set_z(kNaN); },
              "target.z must be finite with magnitude <= 1e+300, got nan"),
          Broken(
              valid, "target_z_minus_infinity",
              [](R* r) { r->mutable_target()->set_z(-kInf); },
              "target.z must be finite with magnitude <= 1e+300, got -inf"),
          Broken(
              valid, "target_y_too_large",
              [](R* r) { r->mutable_target()->set_y(2e300); },
              "target.y must be finite with magnitude <= 1e+300, got 2e+300"),
          Broken(
              valid, "root_z_minus_infinity",
              [](R* r) { r->mutable_limb()->mutable_root()->set_z(-kInf); },
              "limb.root.z must be finite with magnitude <= 1e+300, got -inf"),
          Broken(
              valid, "stretch_with_soften",
              [](R* r) {
                r->mutable_stretch()->set_enabled(true);
                r->mutable_stretch()->set_max_ratio(2);
                r->set_soften(0.5);
              },
              "stretch cannot be combined with soften, got soften 0.5"),
      });
}

std::vector<BadInputCase<v1::Solve3BatchRequest>> BadSolve3BatchCases() {
  using R = v1::Solve3BatchRequest;
  // With per-target poles, so the pole_* rows have something to break.
  const R valid = SpreadSolve3Batch(kBatchTargets, /*per_target_poles=*/true);
  return Join(
      Join(SharedRows(valid), SpatialElbowLimitsRows(valid)),
      {
          Broken(
              valid, "target_z_nan", [](R* b) { b->set_target_z(7, kNaN); },
              "target_z[7] must be finite with magnitude <= 1e+300, got nan"),
          Broken(
              valid, "target_x_infinite",
              [](R* b) { b->set_target_x(3, kInf); },
              "target_x[3] must be finite with magnitude <= 1e+300, got inf"),
          Broken(
              valid, "pole_y_nan", [](R* b) { b->set_pole_y(9, kNaN); },
              "pole_y[9] must be finite with magnitude <= 1e+300, got nan"),
          Broken(
              valid, "shared_pole_x_nan",
              [](R* b) { b->mutable_pole()->set_x(kNaN); },
              "pole.x must be finite with magnitude <= 1e+300, got nan"),
          Broken(
              valid, "target_y_longer", [](R* b) { b->add_target_y(3); },
              "target_x, target_y and target_z must have equal lengths, "
              "got 10, 11 and 10"),
          Broken(
              valid, "target_z_shorter",
              [](R* b) { b->mutable_target_z()->RemoveLast(); },
              "target_x, target_y and target_z must have equal lengths, "
              "got 10, 10 and 9"),
          Broken(
              valid, "pole_z_shorter",
              [](R* b) { b->mutable_pole_z()->RemoveLast(); },
              "pole_x, pole_y and pole_z must be empty or as long as "
              "target_x (10), got 10, 10 and 9"),
          Broken(
              valid, "only_pole_z_given",
              [](R* b) {
                b->clear_pole_x();
                b->clear_pole_y();
              },
              "pole_x, pole_y and pole_z must be empty or as long as "
              "target_x (10), got 0, 0 and 10"),
          // The shared rules again with other values.
          Broken(
              valid, "upper_length_minus_two",
              [](R* b) { b->mutable_limb()->set_upper_length(-2); },
              "limb.upper_length must be finite and > 0 (at most 1e+300), "
              "got -2"),
          Broken(
              valid, "stretch_ratio_just_below_one",
              [](R* b) {
                b->mutable_stretch()->set_enabled(true);
                b->mutable_stretch()->set_max_ratio(0.99);
              },
              "stretch.max_ratio must be finite and >= 1, got 0.99"),
          Broken(
              valid, "soften_two", [](R* b) { b->set_soften(2); },
              "soften must be in [0, 1], got 2"),
      });
}

namespace {

// StraightArmJointsRequest with an end rotation, so that the end_rotation
// rows have something to break.
v1::SolveJointsRequest ValidSolveJoints() {
  v1::SolveJointsRequest request = StraightArmJointsRequest();
  request.mutable_end_rotation()->set_w(1);
  return request;
}

}  // namespace

std::vector<BadInputCase<v1::SolveJointsRequest>> BadSolveJointsCases() {
  using R = v1::SolveJointsRequest;
  const R valid = ValidSolveJoints();
  return Join(
      ElbowLimitsRows(valid),
      {
          // Each field on its own (the service's rules).
          Broken(
              valid, "root_joint_x_axis_y_nan",
              [](R* r) {
                r->mutable_root_joint()->mutable_x_axis()->set_y(kNaN);
              },
              "root_joint.x_axis.y must be finite with magnitude <= 1e+300, "
              "got nan"),
          Broken(
              valid, "root_joint_origin_x_too_large",
              [](R* r) {
                r->mutable_root_joint()->mutable_origin()->set_x(2e300);
              },
              "root_joint.origin.x must be finite with magnitude <= 1e+300, "
              "got 2e+300"),
          Broken(
              valid, "elbow_joint_y_axis_z_infinite",
              [](R* r) {
                r->mutable_elbow_joint()->mutable_y_axis()->set_z(kInf);
              },
              "elbow_joint.y_axis.z must be finite with magnitude <= 1e+300, "
              "got inf"),
          Broken(
              valid, "end_joint_z_axis_x_nan",
              [](R* r) {
                r->mutable_end_joint()->mutable_z_axis()->set_x(kNaN);
              },
              "end_joint.z_axis.x must be finite with magnitude <= 1e+300, "
              "got nan"),
          Broken(
              valid, "end_joint_origin_y_minus_infinity",
              [](R* r) {
                r->mutable_end_joint()->mutable_origin()->set_y(-kInf);
              },
              "end_joint.origin.y must be finite with magnitude <= 1e+300, "
              "got -inf"),
          Broken(
              valid, "target_x_nan",
              [](R* r) { r->mutable_target()->set_x(kNaN); },
              "target.x must be finite with magnitude <= 1e+300, got nan"),
          Broken(
              valid, "pole_z_infinite",
              [](R* r) { r->mutable_pole()->set_z(kInf); },
              "pole.z must be finite with magnitude <= 1e+300, got inf"),
          Broken(
              valid, "elbow_axis_y_nan",
              [](R* r) { r->mutable_elbow_axis()->set_y(kNaN); },
              "elbow_axis.y must be finite with magnitude <= 1e+300, got nan"),
          Broken(
              valid, "twist_angle_infinite",
              [](R* r) { r->set_twist_angle(kInf); },
              "twist_angle must be finite, got inf"),
          Broken(
              valid, "weight_above_one", [](R* r) { r->set_weight(1.5); },
              "weight must be in [0, 1], got 1.5"),
          Broken(
              valid, "weight_negative", [](R* r) { r->set_weight(-0.25); },
              "weight must be in [0, 1], got -0.25"),
          Broken(
              valid, "weight_nan", [](R* r) { r->set_weight(kNaN); },
              "weight must be in [0, 1], got nan"),
          Broken(
              valid, "soften_above_one", [](R* r) { r->set_soften(1.25); },
              "soften must be in [0, 1], got 1.25"),
          Broken(
              valid, "tolerance_negative", [](R* r) { r->set_tolerance(-1); },
              "tolerance must be finite and >= 0 (0 = default, at most "
              "1e+300), got -1"),
          Broken(
              valid, "end_rotation_w_nan",
              [](R* r) { r->mutable_end_rotation()->set_w(kNaN); },
              "end_rotation.w must be finite, got nan"),
          Broken(
              valid, "end_rotation_weight_above_one",
              [](R* r) { r->set_end_rotation_weight(2); },
              "end_rotation_weight must be in [0, 1], got 2"),
          // The chain's geometry (the solver's rules).
          Broken(
              valid, "root_joint_unset", [](R* r) { r->clear_root_joint(); },
              "root_joint must be invertible (axes of non-zero volume), got "
              "{x_axis (0, 0, 0), y_axis (0, 0, 0), z_axis (0, 0, 0), origin "
              "(0, 0, 0)}"),
          Broken(
              valid, "elbow_joint_flat",
              [](R* r) {
                SetVec3(r->mutable_elbow_joint()->mutable_z_axis(), 0, 1, 0);
              },
              "elbow_joint must be invertible (axes of non-zero volume), got "
              "{x_axis (1, 0, 0), y_axis (0, 1, 0), z_axis (0, 1, 0), origin "
              "(104, 0, 0)}"),
          Broken(
              valid, "upper_bone_zero_length",
              [](R* r) {
                r->mutable_elbow_joint()->mutable_origin()->set_x(0);
              },
              "elbow_joint must not share root_joint's origin (zero-length "
              "upper bone), got (0, 0, 0)"),
          Broken(
              valid, "elbow_joint_sheared",
              [](R* r) {
                SetVec3(r->mutable_elbow_joint()->mutable_y_axis(), 0.5, 1, 0);
              },
              "elbow_joint must be a rotation and translation of root_joint "
              "times a positive uniform scale (to 1e-6 relative), got {x_axis "
              "(1, 0, 0), y_axis (0.5, 1, 0), z_axis (0, 0, 1), origin (104, "
              "0, 0)}"),
          Broken(
              valid, "lower_bone_zero_length",
              [](R* r) {
                r->mutable_end_joint()->mutable_origin()->set_x(104);
              },
              "end_joint must not share elbow_joint's origin (zero-length "
              "lower bone), got (104, 0, 0)"),
          Broken(
              valid, "elbow_axis_zero", [](R* r) { r->mutable_elbow_axis(); },
              "elbow_axis must be finite and non-zero, got (0, 0, 0)"),
          Broken(
              valid, "elbow_axis_along_the_bones",
              [](R* r) { SetVec3(r->mutable_elbow_axis(), 2, 0, 0); },
              "elbow_axis must be parallel to neither bone (sine of the angle "
              "> 1e-6), got (2, 0, 0)"),
          Broken(
              valid, "end_rotation_zero",
              [](R* r) { r->mutable_end_rotation()->set_w(0); },
              "end_rotation must be finite and non-zero, got (0, 0, 0, 0)"),
          Broken(
              valid, "end_rotation_with_stretched_end_joint",
              [](R* r) {
                SetVec3(r->mutable_end_joint()->mutable_x_axis(), 2, 0, 0);
              },
              "end_rotation needs end_joint to be a rotation times a non-zero "
              "uniform scale (to 1e-6 relative), got end_joint {x_axis (2, 0, "
              "0), y_axis (0, 1, 0), z_axis (0, 0, 1), origin (289, 0, 0)}"),
      });
}

std::vector<BadInputCase<v1::SolveJointsBatchRequest>>
BadSolveJointsBatchCases() {
  using R = v1::SolveJointsBatchRequest;
  const R valid = SpreadSolveJointsBatch(kBatchTargets, /*every_option=*/true);
  return {
      Broken(
          valid, "chain_weight_above_one",
          [](R* b) { b->mutable_chains(7)->set_weight(2); },
          "chains[7].weight must be in [0, 1], got 2"),
      Broken(
          valid, "chain_root_joint_unset",
          [](R* b) { b->mutable_chains(0)->clear_root_joint(); },
          "chains[0].root_joint must be invertible (axes of non-zero volume), "
          "got {x_axis (0, 0, 0), y_axis (0, 0, 0), z_axis (0, 0, 0), origin "
          "(0, 0, 0)}"),
      Broken(
          valid, "chain_target_y_nan",
          [](R* b) { b->mutable_chains(9)->mutable_target()->set_y(kNaN); },
          "chains[9].target.y must be finite with magnitude <= 1e+300, got "
          "nan"),
      Broken(
          valid, "chain_limits_with_soften",
          [](R* b) { b->mutable_chains(4)->set_soften(0.5); },
          "chains[4].elbow_limits cannot be combined with soften, got soften "
          "0.5"),
      // The first bad chain is the one named.
      Broken(
          valid, "two_bad_chains",
          [](R* b) {
            b->mutable_chains(6)->set_twist_angle(kNaN);
            b->mutable_chains(2)->set_end_rotation_weight(-1);
          },
          "chains[2].end_rotation_weight must be in [0, 1], got -1"),
  };
}

}  // namespace ik::testing
