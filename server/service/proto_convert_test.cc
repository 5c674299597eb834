// The converters between ik.v1 messages and the solver's domain types
// (proto_convert.h, proto_convert_3d.h, proto_convert_joints.h), every field
// of every message they handle: each message is set field by field to
// distinct values (no default, no double twice, so a dropped or swapped field
// shows), converted, and each domain field compared with the value written
// out here; domain values converted to messages likewise; Vec2, Vec3, Frame3
// and Quat both ways round.
//
// CheckedFields records which fields a test checked and, through the
// message's descriptor, fails the test for any field of the message (nested
// messages followed to their scalars) that it did not: a field added to
// ik.proto fails here until its conversion is checked.
#include "server/service/proto_convert.h"

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "google/protobuf/util/message_differencer.h"
#include "gtest/gtest.h"
#include "ik/reach_shaping.h"
#include "ik/two_bone_3d.h"
#include "ik/two_bone_joints.h"
#include "ik/two_bone_solver.h"
#include "ik/types.h"
#include "ik/v1/ik.pb.h"
#include "server/service/proto_convert_3d.h"
#include "server/service/proto_convert_joints.h"

namespace ik::server {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;
using google::protobuf::util::MessageDifferencer;

// Every leaf field of `message` by path ("limb.root.x"): a singular message
// field is followed into its fields; scalars, enums and repeated fields are
// leaves.
void CollectLeafPaths(const Descriptor* message, const std::string& prefix,
                      std::set<std::string>* paths) {
  for (int i = 0; i < message->field_count(); ++i) {
    const FieldDescriptor* field = message->field(i);
    const std::string path = prefix + field->name();
    if (field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE &&
        !field->is_repeated()) {
      CollectLeafPaths(field->message_type(), path + ".", paths);
    } else {
      paths->insert(path);
    }
  }
}

std::set<std::string> LeafPaths(const Descriptor* message) {
  std::set<std::string> paths;
  CollectLeafPaths(message, "", &paths);
  return paths;
}

std::string Join(const std::set<std::string>& names) {
  std::string joined;
  for (const std::string& name : names) {
    joined += (joined.empty() ? "" : ", ") + name;
  }
  return joined;
}

// The leaf fields of one message that a test checked, by path. When it goes
// out of scope it fails the test for every leaf of the message it did not
// check and every path it checked that the message does not have.
class CheckedFields {
 public:
  explicit CheckedFields(const Descriptor* message) : message_(message) {}
  CheckedFields(const CheckedFields&) = delete;
  CheckedFields& operator=(const CheckedFields&) = delete;

  ~CheckedFields() {
    const std::set<std::string> leaves = LeafPaths(message_);
    std::set<std::string> unchecked;
    std::set_difference(leaves.begin(), leaves.end(), checked_.begin(),
                        checked_.end(),
                        std::inserter(unchecked, unchecked.end()));
    std::set<std::string> unknown;
    std::set_difference(checked_.begin(), checked_.end(), leaves.begin(),
                        leaves.end(), std::inserter(unknown, unknown.end()));
    EXPECT_TRUE(unchecked.empty())
        << message_->full_name()
        << " fields no test here checks: " << Join(unchecked);
    EXPECT_TRUE(unknown.empty())
        << message_->full_name() << " has no fields " << Join(unknown);
  }

  // EXPECT_EQ(got, want) for the field at `path`.
  template <typename T>
  void Expect(const std::string& path, const T& got,
              const std::type_identity_t<T>& want) {
    EXPECT_EQ(got, want) << message_->name() << "." << path;
    checked_.insert(path);
  }

  // A field the converters do not read; `reader` says what does (for the
  // reader of this test).
  void ReadElsewhere(const std::string& path,
                     [[maybe_unused]] std::string_view reader) {
    checked_.insert(path);
  }

 private:
  const Descriptor* message_;
  std::set<std::string> checked_;
};

void CollectUnsetAndDoubles(const Message& message, const std::string& prefix,
                            std::set<std::string>* unset,
                            std::map<double, std::string>* doubles,
                            std::set<std::string>* repeated_values) {
  const Descriptor* descriptor = message.GetDescriptor();
  const Reflection* reflection = message.GetReflection();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const FieldDescriptor* field = descriptor->field(i);
    const std::string path = prefix + field->name();
    const auto record = [&](double value, const std::string& where) {
      if (!doubles->emplace(value, where).second) {
        repeated_values->insert(where + " = " + (*doubles)[value]);
      }
    };
    if (field->is_repeated()) {
      const int size = reflection->FieldSize(message, field);
      if (size == 0) unset->insert(path);
      if (field->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
        for (int j = 0; j < size; ++j) {
          record(reflection->GetRepeatedDouble(message, field, j),
                 path + "[" + std::to_string(j) + "]");
        }
      }
    } else if (!reflection->HasField(message, field)) {
      // proto3: a scalar "has" its field when it is not the default.
      unset->insert(path);
    } else if (field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      CollectUnsetAndDoubles(reflection->GetMessage(message, field), path + ".",
                             unset, doubles, repeated_values);
    } else if (field->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
      record(reflection->GetDouble(message, field), path);
    }
  }
}

// Every field of `message`, nested ones included, holds a value that is not
// the default (a repeated field is not empty), and no double appears twice.
::testing::AssertionResult EveryFieldSetToADistinctValue(
    const Message& message) {
  std::set<std::string> unset;
  std::map<double, std::string> doubles;
  std::set<std::string> repeated_values;
  CollectUnsetAndDoubles(message, "", &unset, &doubles, &repeated_values);
  if (unset.empty() && repeated_values.empty()) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << message.GetDescriptor()->name()
         << ": unset (default): " << Join(unset)
         << "; same value twice: " << Join(repeated_values);
}

bool Equal(const Message& a, const Message& b) {
  return MessageDifferencer::Equals(a, b);
}

// --- the messages, every field set by hand -----------------------------------

v1::SolveRequest FullSolveRequest() {
  v1::SolveRequest request;
  request.mutable_limb()->mutable_root()->set_x(1.5);
  request.mutable_limb()->mutable_root()->set_y(-2.25);
  request.mutable_limb()->set_upper_length(104.5);
  request.mutable_limb()->set_lower_length(185.75);
  request.mutable_target()->set_x(60.125);
  request.mutable_target()->set_y(70.375);
  request.set_bend(v1::BEND_NEGATIVE);
  request.set_tolerance(0.0078125);
  request.mutable_reference_direction()->set_x(-0.5);
  request.mutable_reference_direction()->set_y(0.875);
  request.mutable_limits()->set_shoulder_min(-1.125);
  request.mutable_limits()->set_shoulder_max(2.25);
  request.mutable_limits()->set_elbow_min(-0.625);
  request.mutable_limits()->set_elbow_max(1.375);
  request.mutable_stretch()->set_enabled(true);
  request.mutable_stretch()->set_max_ratio(1.875);
  request.set_soften(0.3125);
  return request;
}

v1::SolveBatchRequest FullSolveBatchRequest() {
  v1::SolveBatchRequest request;
  request.mutable_limb()->mutable_root()->set_x(2.5);
  request.mutable_limb()->mutable_root()->set_y(-3.25);
  request.mutable_limb()->set_upper_length(110.5);
  request.mutable_limb()->set_lower_length(190.25);
  request.set_bend(v1::BEND_NEGATIVE);
  request.set_tolerance(0.015625);
  for (const double x : {10.5, 20.25, 30.125}) request.add_target_x(x);
  for (const double y : {-40.5, -50.25, -60.125}) request.add_target_y(y);
  request.mutable_limits()->set_shoulder_min(-1.5);
  request.mutable_limits()->set_shoulder_max(1.75);
  request.mutable_limits()->set_elbow_min(-0.875);
  request.mutable_limits()->set_elbow_max(2.125);
  request.mutable_stretch()->set_enabled(true);
  request.mutable_stretch()->set_max_ratio(1.4375);
  request.set_soften(0.1875);
  request.add_answer_fields(v1::BATCH_ANSWER_FIELD_ANGLES);
  return request;
}

v1::Solve3Request FullSolve3Request() {
  v1::Solve3Request request;
  request.mutable_limb()->mutable_root()->set_x(1.5);
  request.mutable_limb()->mutable_root()->set_y(-2.25);
  request.mutable_limb()->mutable_root()->set_z(0.75);
  request.mutable_limb()->set_upper_length(104.5);
  request.mutable_limb()->set_lower_length(185.75);
  request.mutable_target()->set_x(60.125);
  request.mutable_target()->set_y(70.375);
  request.mutable_target()->set_z(-80.5);
  request.mutable_pole()->set_x(-5.5);
  request.mutable_pole()->set_y(6.25);
  request.mutable_pole()->set_z(7.125);
  request.set_tolerance(0.0078125);
  request.mutable_stretch()->set_enabled(true);
  request.mutable_stretch()->set_max_ratio(1.875);
  request.set_soften(0.3125);
  request.mutable_elbow_limits()->set_min_angle(0.40625);
  request.mutable_elbow_limits()->set_max_angle(2.15625);
  return request;
}

v1::Solve3BatchRequest FullSolve3BatchRequest() {
  v1::Solve3BatchRequest request;
  request.mutable_limb()->mutable_root()->set_x(2.5);
  request.mutable_limb()->mutable_root()->set_y(-3.25);
  request.mutable_limb()->mutable_root()->set_z(4.125);
  request.mutable_limb()->set_upper_length(110.5);
  request.mutable_limb()->set_lower_length(190.25);
  request.mutable_pole()->set_x(-9.5);
  request.mutable_pole()->set_y(8.75);
  request.mutable_pole()->set_z(-7.625);
  request.set_tolerance(0.015625);
  request.mutable_stretch()->set_enabled(true);
  request.mutable_stretch()->set_max_ratio(1.4375);
  request.set_soften(0.1875);
  for (const double x : {10.5, 20.25}) request.add_target_x(x);
  for (const double y : {-40.5, -50.25}) request.add_target_y(y);
  for (const double z : {70.5, 80.25}) request.add_target_z(z);
  for (const double x : {1.0625, 2.0625}) request.add_pole_x(x);
  for (const double y : {3.0625, 4.0625}) request.add_pole_y(y);
  for (const double z : {5.0625, 6.0625}) request.add_pole_z(z);
  request.add_answer_fields(v1::BATCH_ANSWER_FIELD_ELBOW);
  request.mutable_elbow_limits()->set_min_angle(0.34375);
  request.mutable_elbow_limits()->set_max_angle(2.09375);
  return request;
}

// Sets the frame's twelve numbers to `first`, `first` + 0.0625, ... (all
// distinct, and distinct from another frame's when firsts differ by 1).
void SetFrame(v1::Frame3* frame, double first) {
  v1::Vec3* parts[] = {frame->mutable_x_axis(), frame->mutable_y_axis(),
                       frame->mutable_z_axis(), frame->mutable_origin()};
  double value = first;
  for (v1::Vec3* part : parts) {
    part->set_x(value);
    part->set_y(value + 0.0625);
    part->set_z(value + 0.125);
    value += 0.1875;
  }
}

v1::SolveJointsRequest FullSolveJointsRequest() {
  v1::SolveJointsRequest request;
  SetFrame(request.mutable_root_joint(), 11);
  SetFrame(request.mutable_elbow_joint(), 21);
  SetFrame(request.mutable_end_joint(), 31);
  request.mutable_target()->set_x(60.125);
  request.mutable_target()->set_y(70.375);
  request.mutable_target()->set_z(-80.5);
  request.mutable_pole()->set_x(-5.5);
  request.mutable_pole()->set_y(6.25);
  request.mutable_pole()->set_z(7.125);
  request.mutable_elbow_axis()->set_x(0.34375);
  request.mutable_elbow_axis()->set_y(-0.46875);
  request.mutable_elbow_axis()->set_z(0.84375);
  request.set_twist_angle(-0.703125);
  request.set_weight(0.578125);
  request.set_soften(0.3125);
  request.set_tolerance(0.0078125);
  request.mutable_elbow_limits()->set_min_angle(0.40625);
  request.mutable_elbow_limits()->set_max_angle(2.15625);
  request.mutable_end_rotation()->set_x(0.109375);
  request.mutable_end_rotation()->set_y(-0.234375);
  request.mutable_end_rotation()->set_z(0.359375);
  request.mutable_end_rotation()->set_w(0.890625);
  request.set_end_rotation_weight(0.671875);
  return request;
}

// A frame whose twelve numbers are `first`, `first` + 0.0625, ... as
// SetFrame writes them.
Frame3 FrameFrom(double first) {
  return {{first, first + 0.0625, first + 0.125},
          {first + 0.1875, first + 0.25, first + 0.3125},
          {first + 0.375, first + 0.4375, first + 0.5},
          {first + 0.5625, first + 0.625, first + 0.6875}};
}

JointsSolution FullJointsSolution() {
  JointsSolution solution;
  solution.outcome = Outcome::kLimited;
  solution.root_correction = {0.015625, -0.03125, 0.046875, 0.9375};
  solution.elbow_correction = {0.078125, 0.09375, -0.109375, 0.875};
  solution.end_correction = {-0.140625, 0.15625, 0.171875, 0.8125};
  solution.elbow = {1.25, 2.5, 3.75};
  solution.end = {4.125, 5.25, 6.375};
  solution.elbow_angle_rad = 2.0625;
  solution.miss_distance = 0.03125;
  solution.soften_distance = 0.4375;
  solution.root_joint = FrameFrom(41);
  solution.elbow_joint = FrameFrom(51);
  solution.end_joint = FrameFrom(61);
  return solution;
}

// Expects `frame`'s twelve numbers at `path` to be FrameFrom(first)'s.
void ExpectFrame(CheckedFields& checked, const std::string& path,
                 const Frame3& frame, double first) {
  const Frame3 want = FrameFrom(first);
  const std::pair<const char*, std::pair<Vec3, Vec3>> parts[] = {
      {"x_axis", {frame.x_axis, want.x_axis}},
      {"y_axis", {frame.y_axis, want.y_axis}},
      {"z_axis", {frame.z_axis, want.z_axis}},
      {"origin", {frame.origin, want.origin}}};
  for (const auto& [name, got_want] : parts) {
    const auto& [got, wanted] = got_want;
    const std::string prefix = (path.empty() ? "" : path + ".") + name + ".";
    checked.Expect(prefix + "x", got.x, wanted.x);
    checked.Expect(prefix + "y", got.y, wanted.y);
    checked.Expect(prefix + "z", got.z, wanted.z);
  }
}

// A planar answer with every field, other_pose included.
Solution2 FullSolution2() {
  Solution2 solution;
  solution.outcome = Outcome::kTooFar;
  solution.pose = {.shoulder_angle_rad = 0.5,
                   .elbow_angle_rad = 1.5,
                   .elbow = {10.25, 20.5},
                   .end = {30.75, 40.125}};
  solution.miss_distance = 0.0625;
  solution.has_other_pose = true;
  solution.other_pose = {.shoulder_angle_rad = -0.25,
                         .elbow_angle_rad = -1.75,
                         .elbow = {50.5, 60.25},
                         .end = {70.125, 80.0625}};
  solution.stretch_factor = 1.125;
  solution.soften_distance = 0.375;
  return solution;
}

Solution3 FullSolution3() {
  Solution3 solution;
  solution.outcome = Outcome::kTooClose;
  solution.elbow = {1.25, 2.5, 3.75};
  solution.end = {4.125, 5.25, 6.375};
  solution.elbow_angle_rad = 2.0625;
  solution.bend_normal = {0.48, 0.6, 0.64};
  solution.miss_distance = 0.03125;
  solution.stretch_factor = 1.21875;
  solution.soften_distance = 0.4375;
  return solution;
}

// --- proto -> domain
// ----------------------------------------------------------

TEST(ProtoConvertTest, SolveRequestEveryFieldReachesTheSolversInputs) {
  const v1::SolveRequest request = FullSolveRequest();
  ASSERT_TRUE(EveryFieldSetToADistinctValue(request));
  CheckedFields checked(v1::SolveRequest::descriptor());
  const Limb2 limb = ToDomain(request.limb());
  checked.Expect("limb.root.x", limb.root.x, 1.5);
  checked.Expect("limb.root.y", limb.root.y, -2.25);
  checked.Expect("limb.upper_length", limb.upper_length, 104.5);
  checked.Expect("limb.lower_length", limb.lower_length, 185.75);
  const Vec2 target = ToDomain(request.target());
  checked.Expect("target.x", target.x, 60.125);
  checked.Expect("target.y", target.y, 70.375);
  const SolveOptions options = ToSolveOptions(request);
  checked.Expect("bend", options.bend, Bend::kNegative);
  checked.Expect("tolerance", options.tolerance, 0.0078125);
  checked.Expect("reference_direction.x", options.reference_direction.x, -0.5);
  checked.Expect("reference_direction.y", options.reference_direction.y, 0.875);
  ASSERT_TRUE(options.limits.has_value());
  checked.Expect("limits.shoulder_min", options.limits->shoulder_min_rad,
                 -1.125);
  checked.Expect("limits.shoulder_max", options.limits->shoulder_max_rad, 2.25);
  checked.Expect("limits.elbow_min", options.limits->elbow_min_rad, -0.625);
  checked.Expect("limits.elbow_max", options.limits->elbow_max_rad, 1.375);
  checked.Expect("stretch.enabled", options.stretch.enabled, true);
  checked.Expect("stretch.max_ratio", options.stretch.max_ratio, 1.875);
  checked.Expect("soften", options.soften, 0.3125);
}

TEST(ProtoConvertTest, SolveBatchRequestEveryFieldReachesTheSolversInputs) {
  const v1::SolveBatchRequest request = FullSolveBatchRequest();
  ASSERT_TRUE(EveryFieldSetToADistinctValue(request));
  CheckedFields checked(v1::SolveBatchRequest::descriptor());
  const Limb2 limb = ToDomain(request.limb());
  checked.Expect("limb.root.x", limb.root.x, 2.5);
  checked.Expect("limb.root.y", limb.root.y, -3.25);
  checked.Expect("limb.upper_length", limb.upper_length, 110.5);
  checked.Expect("limb.lower_length", limb.lower_length, 190.25);
  const SolveOptions options = ToSolveOptions(request);
  checked.Expect("bend", options.bend, Bend::kNegative);
  checked.Expect("tolerance", options.tolerance, 0.015625);
  ASSERT_TRUE(options.limits.has_value());
  checked.Expect("limits.shoulder_min", options.limits->shoulder_min_rad, -1.5);
  checked.Expect("limits.shoulder_max", options.limits->shoulder_max_rad, 1.75);
  checked.Expect("limits.elbow_min", options.limits->elbow_min_rad, -0.875);
  checked.Expect("limits.elbow_max", options.limits->elbow_max_rad, 2.125);
  checked.Expect("stretch.enabled", options.stretch.enabled, true);
  checked.Expect("stretch.max_ratio", options.stretch.max_ratio, 1.4375);
  checked.Expect("soften", options.soften, 0.1875);
  // A batch has no reference direction: the API fixes it at +x.
  EXPECT_EQ(options.reference_direction.x, 1.0);
  EXPECT_EQ(options.reference_direction.y, 0.0);
  // The targets are read in place.
  using Values = std::vector<double>;
  const auto values = [](std::span<const double> view) {
    return Values(view.begin(), view.end());
  };
  checked.Expect("target_x", values(View(request.target_x())),
                 Values{10.5, 20.25, 30.125});
  checked.Expect("target_y", values(View(request.target_y())),
                 Values{-40.5, -50.25, -60.125});
  checked.ReadElsewhere("answer_fields", "proto/batch_answer_fields.h");
}

TEST(ProtoConvertTest, Solve3RequestEveryFieldReachesTheSolversInputs) {
  const v1::Solve3Request request = FullSolve3Request();
  ASSERT_TRUE(EveryFieldSetToADistinctValue(request));
  CheckedFields checked(v1::Solve3Request::descriptor());
  const Limb3 limb = ToDomain(request.limb());
  checked.Expect("limb.root.x", limb.root.x, 1.5);
  checked.Expect("limb.root.y", limb.root.y, -2.25);
  checked.Expect("limb.root.z", limb.root.z, 0.75);
  checked.Expect("limb.upper_length", limb.upper_length, 104.5);
  checked.Expect("limb.lower_length", limb.lower_length, 185.75);
  const Vec3 target = ToDomain(request.target());
  checked.Expect("target.x", target.x, 60.125);
  checked.Expect("target.y", target.y, 70.375);
  checked.Expect("target.z", target.z, -80.5);
  const Vec3 pole = ToDomain(request.pole());
  checked.Expect("pole.x", pole.x, -5.5);
  checked.Expect("pole.y", pole.y, 6.25);
  checked.Expect("pole.z", pole.z, 7.125);
  const Solve3Options options = ToSolve3Options(request);
  checked.Expect("tolerance", options.tolerance, 0.0078125);
  checked.Expect("stretch.enabled", options.stretch.enabled, true);
  checked.Expect("stretch.max_ratio", options.stretch.max_ratio, 1.875);
  checked.Expect("soften", options.soften, 0.3125);
  ASSERT_TRUE(options.elbow_limits.has_value());
  checked.Expect("elbow_limits.min_angle", options.elbow_limits->min_angle_rad,
                 0.40625);
  checked.Expect("elbow_limits.max_angle", options.elbow_limits->max_angle_rad,
                 2.15625);
}

TEST(ProtoConvertTest, Solve3BatchRequestEveryFieldReachesTheSolversInputs) {
  const v1::Solve3BatchRequest request = FullSolve3BatchRequest();
  ASSERT_TRUE(EveryFieldSetToADistinctValue(request));
  CheckedFields checked(v1::Solve3BatchRequest::descriptor());
  const Limb3 limb = ToDomain(request.limb());
  checked.Expect("limb.root.x", limb.root.x, 2.5);
  checked.Expect("limb.root.y", limb.root.y, -3.25);
  checked.Expect("limb.root.z", limb.root.z, 4.125);
  checked.Expect("limb.upper_length", limb.upper_length, 110.5);
  checked.Expect("limb.lower_length", limb.lower_length, 190.25);
  const Vec3 pole = ToDomain(request.pole());
  checked.Expect("pole.x", pole.x, -9.5);
  checked.Expect("pole.y", pole.y, 8.75);
  checked.Expect("pole.z", pole.z, -7.625);
  const Solve3Options options = ToSolve3Options(request);
  checked.Expect("tolerance", options.tolerance, 0.015625);
  checked.Expect("stretch.enabled", options.stretch.enabled, true);
  checked.Expect("stretch.max_ratio", options.stretch.max_ratio, 1.4375);
  checked.Expect("soften", options.soften, 0.1875);
  ASSERT_TRUE(options.elbow_limits.has_value());
  checked.Expect("elbow_limits.min_angle", options.elbow_limits->min_angle_rad,
                 0.34375);
  checked.Expect("elbow_limits.max_angle", options.elbow_limits->max_angle_rad,
                 2.09375);
  using Values = std::vector<double>;
  const auto values = [](std::span<const double> view) {
    return Values(view.begin(), view.end());
  };
  checked.Expect("target_x", values(View(request.target_x())),
                 Values{10.5, 20.25});
  checked.Expect("target_y", values(View(request.target_y())),
                 Values{-40.5, -50.25});
  checked.Expect("target_z", values(View(request.target_z())),
                 Values{70.5, 80.25});
  checked.Expect("pole_x", values(View(request.pole_x())),
                 Values{1.0625, 2.0625});
  checked.Expect("pole_y", values(View(request.pole_y())),
                 Values{3.0625, 4.0625});
  checked.Expect("pole_z", values(View(request.pole_z())),
                 Values{5.0625, 6.0625});
  checked.ReadElsewhere("answer_fields", "proto/batch_answer_fields.h");
}

TEST(ProtoConvertTest, SolveJointsRequestEveryFieldReachesTheSolversInputs) {
  const v1::SolveJointsRequest request = FullSolveJointsRequest();
  ASSERT_TRUE(EveryFieldSetToADistinctValue(request));
  CheckedFields checked(v1::SolveJointsRequest::descriptor());
  const JointsRequest r = ToDomain(request);
  ExpectFrame(checked, "root_joint", r.root_joint, 11);
  ExpectFrame(checked, "elbow_joint", r.elbow_joint, 21);
  ExpectFrame(checked, "end_joint", r.end_joint, 31);
  checked.Expect("target.x", r.target.x, 60.125);
  checked.Expect("target.y", r.target.y, 70.375);
  checked.Expect("target.z", r.target.z, -80.5);
  checked.Expect("pole.x", r.pole.x, -5.5);
  checked.Expect("pole.y", r.pole.y, 6.25);
  checked.Expect("pole.z", r.pole.z, 7.125);
  checked.Expect("elbow_axis.x", r.elbow_axis.x, 0.34375);
  checked.Expect("elbow_axis.y", r.elbow_axis.y, -0.46875);
  checked.Expect("elbow_axis.z", r.elbow_axis.z, 0.84375);
  checked.Expect("twist_angle", r.twist_angle_rad, -0.703125);
  checked.Expect("weight", r.weight, 0.578125);
  checked.Expect("soften", r.soften, 0.3125);
  checked.Expect("tolerance", r.tolerance, 0.0078125);
  ASSERT_TRUE(r.elbow_limits.has_value());
  checked.Expect("elbow_limits.min_angle", r.elbow_limits->min_angle_rad,
                 0.40625);
  checked.Expect("elbow_limits.max_angle", r.elbow_limits->max_angle_rad,
                 2.15625);
  ASSERT_TRUE(r.end_rotation.has_value());
  checked.Expect("end_rotation.x", r.end_rotation->x, 0.109375);
  checked.Expect("end_rotation.y", r.end_rotation->y, -0.234375);
  checked.Expect("end_rotation.z", r.end_rotation->z, 0.359375);
  checked.Expect("end_rotation.w", r.end_rotation->w, 0.890625);
  checked.Expect("end_rotation_weight", r.end_rotation_weight, 0.671875);
}

// ik.proto's defaults of SolveJointsRequest: an unset elbow_axis is +z, an
// unset weight and end_rotation_weight 1, no end_rotation, no elbow_limits;
// a weight set to 0 is 0, an axis set to zero is zero (validation refuses
// it).
TEST(ProtoConvertTest, UnsetJointsFieldsMeanIkProtosDefaults) {
  const JointsRequest unset = ToDomain(v1::SolveJointsRequest());
  EXPECT_EQ(unset.elbow_axis.x, 0.0);
  EXPECT_EQ(unset.elbow_axis.y, 0.0);
  EXPECT_EQ(unset.elbow_axis.z, 1.0);
  EXPECT_EQ(unset.weight, 1.0);
  EXPECT_EQ(unset.end_rotation_weight, 1.0);
  EXPECT_FALSE(unset.end_rotation.has_value());
  EXPECT_FALSE(unset.elbow_limits.has_value());
  EXPECT_EQ(unset.twist_angle_rad, 0.0);
  EXPECT_EQ(unset.soften, 0.0);
  EXPECT_EQ(unset.tolerance, 0.0);
  v1::SolveJointsRequest zeros;
  zeros.set_weight(0);
  zeros.set_end_rotation_weight(0);
  zeros.mutable_elbow_axis();
  zeros.mutable_end_rotation();
  zeros.mutable_elbow_limits();
  const JointsRequest set = ToDomain(zeros);
  EXPECT_EQ(set.weight, 0.0);
  EXPECT_EQ(set.end_rotation_weight, 0.0);
  EXPECT_EQ(set.elbow_axis.z, 0.0);
  ASSERT_TRUE(set.end_rotation.has_value());
  EXPECT_EQ(set.end_rotation->w, 0.0);
  ASSERT_TRUE(set.elbow_limits.has_value());
  EXPECT_EQ(set.elbow_limits->max_angle_rad, 0.0);
}

// Unset options convert to the solver's "off": no limits, rigid bones, no
// softening, the default tolerance (0) and bend; the planar reference
// direction (0, 0), which the solver reads as +x.
TEST(ProtoConvertTest, UnsetOptionsAreOff) {
  const SolveOptions planar = ToSolveOptions(v1::SolveRequest());
  EXPECT_EQ(planar.bend, Bend::kPositive);
  EXPECT_EQ(planar.tolerance, 0.0);
  EXPECT_EQ(planar.reference_direction.x, 0.0);
  EXPECT_EQ(planar.reference_direction.y, 0.0);
  EXPECT_FALSE(planar.limits.has_value());
  EXPECT_FALSE(planar.stretch.enabled);
  EXPECT_EQ(planar.stretch.max_ratio, 1.0);
  EXPECT_EQ(planar.soften, 0.0);

  const SolveOptions batch = ToSolveOptions(v1::SolveBatchRequest());
  EXPECT_EQ(batch.bend, Bend::kPositive);
  EXPECT_EQ(batch.reference_direction.x, 1.0);
  EXPECT_EQ(batch.reference_direction.y, 0.0);
  EXPECT_FALSE(batch.limits.has_value());
  EXPECT_FALSE(batch.stretch.enabled);
  EXPECT_EQ(batch.soften, 0.0);

  for (const Solve3Options& spatial :
       {ToSolve3Options(v1::Solve3Request()),
        ToSolve3Options(v1::Solve3BatchRequest())}) {
    EXPECT_EQ(spatial.tolerance, 0.0);
    EXPECT_FALSE(spatial.stretch.enabled);
    EXPECT_EQ(spatial.stretch.max_ratio, 1.0);
    EXPECT_EQ(spatial.soften, 0.0);
    EXPECT_FALSE(spatial.elbow_limits.has_value());
  }
}

// A disabled Stretch is the default StretchOptions whatever its max_ratio.
TEST(ProtoConvertTest, DisabledStretchIgnoresItsRatio) {
  v1::Stretch stretch;
  stretch.set_max_ratio(7.5);
  const StretchOptions options = ToDomain(stretch);
  EXPECT_FALSE(options.enabled);
  EXPECT_EQ(options.max_ratio, 1.0);
}

// --- domain -> proto
// ----------------------------------------------------------

TEST(ProtoConvertTest, Solution2FillsEverySolveResponseField) {
  v1::SolveResponse response;
  ToProto(FullSolution2(), &response);
  EXPECT_TRUE(EveryFieldSetToADistinctValue(response));
  CheckedFields checked(v1::SolveResponse::descriptor());
  checked.Expect("outcome", response.outcome(), v1::TOO_FAR);
  checked.Expect("pose.shoulder_angle", response.pose().shoulder_angle(), 0.5);
  checked.Expect("pose.elbow_angle", response.pose().elbow_angle(), 1.5);
  checked.Expect("pose.elbow.x", response.pose().elbow().x(), 10.25);
  checked.Expect("pose.elbow.y", response.pose().elbow().y(), 20.5);
  checked.Expect("pose.end.x", response.pose().end().x(), 30.75);
  checked.Expect("pose.end.y", response.pose().end().y(), 40.125);
  checked.Expect("miss_distance", response.miss_distance(), 0.0625);
  ASSERT_TRUE(response.has_other_pose());
  checked.Expect("other_pose.shoulder_angle",
                 response.other_pose().shoulder_angle(), -0.25);
  checked.Expect("other_pose.elbow_angle", response.other_pose().elbow_angle(),
                 -1.75);
  checked.Expect("other_pose.elbow.x", response.other_pose().elbow().x(), 50.5);
  checked.Expect("other_pose.elbow.y", response.other_pose().elbow().y(),
                 60.25);
  checked.Expect("other_pose.end.x", response.other_pose().end().x(), 70.125);
  checked.Expect("other_pose.end.y", response.other_pose().end().y(), 80.0625);
  checked.Expect("stretch_factor", response.stretch_factor(), 1.125);
  checked.Expect("soften_distance", response.soften_distance(), 0.375);
}

// other_pose is set exactly when the solution has one, also when the response
// is reused (as a stream reuses its messages).
TEST(ProtoConvertTest, OtherPoseOnlyWhenTheSolutionHasOne) {
  v1::SolveResponse response;
  ToProto(FullSolution2(), &response);
  ASSERT_TRUE(response.has_other_pose());
  Solution2 single = FullSolution2();
  single.has_other_pose = false;
  ToProto(single, &response);
  EXPECT_FALSE(response.has_other_pose());
  EXPECT_EQ(response.pose().end().y(), 40.125);
}

TEST(ProtoConvertTest, Solution3FillsEverySolve3ResponseField) {
  v1::Solve3Response response;
  ToProto(FullSolution3(), &response);
  EXPECT_TRUE(EveryFieldSetToADistinctValue(response));
  CheckedFields checked(v1::Solve3Response::descriptor());
  checked.Expect("outcome", response.outcome(), v1::TOO_CLOSE);
  checked.Expect("elbow.x", response.elbow().x(), 1.25);
  checked.Expect("elbow.y", response.elbow().y(), 2.5);
  checked.Expect("elbow.z", response.elbow().z(), 3.75);
  checked.Expect("end.x", response.end().x(), 4.125);
  checked.Expect("end.y", response.end().y(), 5.25);
  checked.Expect("end.z", response.end().z(), 6.375);
  checked.Expect("elbow_angle", response.elbow_angle(), 2.0625);
  checked.Expect("bend_normal.x", response.bend_normal().x(), 0.48);
  checked.Expect("bend_normal.y", response.bend_normal().y(), 0.6);
  checked.Expect("bend_normal.z", response.bend_normal().z(), 0.64);
  checked.Expect("miss_distance", response.miss_distance(), 0.03125);
  checked.Expect("stretch_factor", response.stretch_factor(), 1.21875);
  checked.Expect("soften_distance", response.soften_distance(), 0.4375);
}

TEST(ProtoConvertTest, JointsSolutionFillsEverySolveJointsResponseField) {
  v1::SolveJointsResponse response;
  ToProto(FullJointsSolution(), &response);
  EXPECT_TRUE(EveryFieldSetToADistinctValue(response));
  CheckedFields checked(v1::SolveJointsResponse::descriptor());
  checked.Expect("outcome", response.outcome(), v1::LIMITED);
  const auto quat = [&](const std::string& name, const v1::Quat& q, double x,
                        double y, double z, double w) {
    checked.Expect(name + ".x", q.x(), x);
    checked.Expect(name + ".y", q.y(), y);
    checked.Expect(name + ".z", q.z(), z);
    checked.Expect(name + ".w", q.w(), w);
  };
  quat("root_correction", response.root_correction(), 0.015625, -0.03125,
       0.046875, 0.9375);
  quat("elbow_correction", response.elbow_correction(), 0.078125, 0.09375,
       -0.109375, 0.875);
  quat("end_correction", response.end_correction(), -0.140625, 0.15625,
       0.171875, 0.8125);
  checked.Expect("elbow.x", response.elbow().x(), 1.25);
  checked.Expect("elbow.y", response.elbow().y(), 2.5);
  checked.Expect("elbow.z", response.elbow().z(), 3.75);
  checked.Expect("end.x", response.end().x(), 4.125);
  checked.Expect("end.y", response.end().y(), 5.25);
  checked.Expect("end.z", response.end().z(), 6.375);
  checked.Expect("elbow_angle", response.elbow_angle(), 2.0625);
  checked.Expect("miss_distance", response.miss_distance(), 0.03125);
  checked.Expect("soften_distance", response.soften_distance(), 0.4375);
  ExpectFrame(checked, "root_joint", ToDomain(response.root_joint()), 41);
  ExpectFrame(checked, "elbow_joint", ToDomain(response.elbow_joint()), 51);
  ExpectFrame(checked, "end_joint", ToDomain(response.end_joint()), 61);
}

// --- both ways
// ----------------------------------------------------------------

TEST(ProtoConvertTest, Frame3RoundTrips) {
  v1::Frame3 message;
  SetFrame(&message, -7);
  ASSERT_TRUE(EveryFieldSetToADistinctValue(message));
  CheckedFields checked(v1::Frame3::descriptor());
  const Frame3 frame = ToDomain(message);
  ExpectFrame(checked, "", frame, -7);
  v1::Frame3 back;
  ToProto(frame, &back);
  EXPECT_TRUE(Equal(back, message)) << back.DebugString();
}

TEST(ProtoConvertTest, QuatRoundTrips) {
  v1::Quat message;
  message.set_x(-0.125);
  message.set_y(0.25);
  message.set_z(-0.375);
  message.set_w(0.875);
  ASSERT_TRUE(EveryFieldSetToADistinctValue(message));
  CheckedFields checked(v1::Quat::descriptor());
  const Quat q = ToDomain(message);
  checked.Expect("x", q.x, -0.125);
  checked.Expect("y", q.y, 0.25);
  checked.Expect("z", q.z, -0.375);
  checked.Expect("w", q.w, 0.875);
  v1::Quat back;
  ToProto(q, &back);
  EXPECT_TRUE(Equal(back, message)) << back.DebugString();
}

TEST(ProtoConvertTest, Vec2RoundTrips) {
  v1::Vec2 message;
  message.set_x(-12.375);
  message.set_y(0.5625);
  ASSERT_TRUE(EveryFieldSetToADistinctValue(message));
  CheckedFields checked(v1::Vec2::descriptor());
  const Vec2 v = ToDomain(message);
  checked.Expect("x", v.x, -12.375);
  checked.Expect("y", v.y, 0.5625);
  v1::Vec2 back;
  ToProto(v, &back);
  EXPECT_TRUE(Equal(back, message)) << back.DebugString();
  const Vec2 again = ToDomain(back);
  EXPECT_EQ(again.x, v.x);
  EXPECT_EQ(again.y, v.y);
}

TEST(ProtoConvertTest, Vec3RoundTrips) {
  v1::Vec3 message;
  message.set_x(-12.375);
  message.set_y(0.5625);
  message.set_z(99.8125);
  ASSERT_TRUE(EveryFieldSetToADistinctValue(message));
  CheckedFields checked(v1::Vec3::descriptor());
  const Vec3 v = ToDomain(message);
  checked.Expect("x", v.x, -12.375);
  checked.Expect("y", v.y, 0.5625);
  checked.Expect("z", v.z, 99.8125);
  v1::Vec3 back;
  ToProto(v, &back);
  EXPECT_TRUE(Equal(back, message)) << back.DebugString();
  const Vec3 again = ToDomain(back);
  EXPECT_EQ(again.x, v.x);
  EXPECT_EQ(again.y, v.y);
  EXPECT_EQ(again.z, v.z);
}

// Packed gives the field's storage, so what the batch solvers write through
// the span is the message's array; View reads it back in place.
TEST(ProtoConvertTest, PackedWritesTheFieldAndViewReadsIt) {
  v1::SolveBatchResponse response;
  const std::span<double> written = Packed(response.mutable_end_x(), 3);
  ASSERT_EQ(written.size(), 3u);
  EXPECT_EQ(written[0], 0.0);
  EXPECT_EQ(written[1], 0.0);
  written[0] = 4.5;
  written[2] = -6.25;
  ASSERT_EQ(response.end_x_size(), 3);
  EXPECT_EQ(response.end_x(0), 4.5);
  EXPECT_EQ(response.end_x(1), 0.0);
  EXPECT_EQ(response.end_x(2), -6.25);
  const std::span<const double> read = View(response.end_x());
  EXPECT_EQ(read.data(), response.end_x().data());
  EXPECT_EQ(read.size(), 3u);
  EXPECT_TRUE(View(response.end_y()).empty());
}

// --- the enums, value by value
// ------------------------------------------------

struct BendCase {
  v1::Bend requested;
  Bend solved;
};

class BendConversionTest : public ::testing::TestWithParam<BendCase> {};

// ik.proto: BEND_UNSPECIFIED means BEND_POSITIVE.
constexpr BendCase kBendCases[] = {
    {v1::BEND_UNSPECIFIED, Bend::kPositive},
    {v1::BEND_POSITIVE, Bend::kPositive},
    {v1::BEND_NEGATIVE, Bend::kNegative},
};

TEST_P(BendConversionTest, MeansWhatIkProtoSays) {
  EXPECT_EQ(ToDomain(GetParam().requested), GetParam().solved);
}

INSTANTIATE_TEST_SUITE_P(
    EveryBend, BendConversionTest, ::testing::ValuesIn(kBendCases),
    [](const ::testing::TestParamInfo<BendCase>& param_info) {
      return v1::Bend_Name(param_info.param.requested);
    });

TEST(BendConversionTest, EveryValueOfTheEnumHasACase) {
  std::set<int> covered;
  for (const BendCase& c : kBendCases) covered.insert(c.requested);
  const google::protobuf::EnumDescriptor* bend = v1::Bend_descriptor();
  for (int i = 0; i < bend->value_count(); ++i) {
    EXPECT_TRUE(covered.contains(bend->value(i)->number()))
        << bend->value(i)->name();
  }
  EXPECT_EQ(covered.size(), static_cast<std::size_t>(bend->value_count()));
}

struct OutcomeCase {
  Outcome solved;
  v1::Outcome answered;
};

class OutcomeConversionTest : public ::testing::TestWithParam<OutcomeCase> {};

constexpr OutcomeCase kOutcomeCases[] = {
    {Outcome::kReached, v1::REACHED},
    {Outcome::kReachedSingular, v1::REACHED_SINGULAR},
    {Outcome::kTooFar, v1::TOO_FAR},
    {Outcome::kTooClose, v1::TOO_CLOSE},
    {Outcome::kTargetAtRoot, v1::TARGET_AT_ROOT},
    {Outcome::kLimited, v1::LIMITED},
};

TEST_P(OutcomeConversionTest, IsTheSameNamedValue) {
  EXPECT_EQ(ToProto(GetParam().solved), GetParam().answered);
}

INSTANTIATE_TEST_SUITE_P(
    EveryOutcome, OutcomeConversionTest, ::testing::ValuesIn(kOutcomeCases),
    [](const ::testing::TestParamInfo<OutcomeCase>& param_info) {
      return v1::Outcome_Name(param_info.param.answered);
    });

// Every outcome the API names but OUTCOME_UNSPECIFIED ("never returned") is
// one of the solver's.
TEST(OutcomeConversionTest, EveryAnsweredValueOfTheEnumHasACase) {
  std::set<int> covered;
  for (const OutcomeCase& c : kOutcomeCases) covered.insert(c.answered);
  const google::protobuf::EnumDescriptor* outcome = v1::Outcome_descriptor();
  for (int i = 0; i < outcome->value_count(); ++i) {
    const int number = outcome->value(i)->number();
    if (number == v1::OUTCOME_UNSPECIFIED) continue;
    EXPECT_TRUE(covered.contains(number)) << outcome->value(i)->name();
  }
  EXPECT_EQ(covered.size(),
            static_cast<std::size_t>(outcome->value_count() - 1));
}

// --- every message of ik.proto
// ------------------------------------------------

// Each message of ik.proto is checked above, as itself or nested in one that
// is, or is named here with what converts it instead: a new message fails
// until it is one or the other.
TEST(ProtoConvertTest, EveryMessageOfTheApiIsCovered) {
  const std::set<std::string> checked_here = {
      "Vec2",
      "Limb2",
      "JointLimits",
      "Stretch",
      "Pose2",
      "SolveRequest",
      "SolveResponse",
      "SolveBatchRequest",
      "Vec3",
      "Limb3",
      "Solve3Request",
      "Solve3Response",
      "Solve3BatchRequest",
      "HingeLimits",
      "Frame3",
      "Quat",
      "SolveJointsRequest",
      "SolveJointsResponse",
  };
  // Written in place by the batch handlers through Packed (checked above);
  // their arrays are message_shapes_test's. The joint batches are their
  // chains, each converted as a SolveJointsRequest and SolveJointsResponse.
  const std::set<std::string> converted_elsewhere = {
      "SolveBatchResponse", "Solve3BatchResponse", "SolveJointsBatchRequest",
      "SolveJointsBatchResponse"};
  const google::protobuf::FileDescriptor* api =
      v1::SolveRequest::descriptor()->file();
  std::set<std::string> messages;
  for (int i = 0; i < api->message_type_count(); ++i) {
    messages.insert(api->message_type(i)->name());
  }
  std::set<std::string> covered = checked_here;
  covered.insert(converted_elsewhere.begin(), converted_elsewhere.end());
  EXPECT_EQ(messages, covered);
}

}  // namespace
}  // namespace ik::server
