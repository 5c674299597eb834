// A deliberately wrong ik.v1.IkService for testing ik-verify: answers like
// ikd (the analytic solver) but corrupts one class of answer, chosen with
// --fault, on every RPC (or only on SolveBatch with --fault batch_only).
// Requests with limits, stretch or soften are solved with them (ikd's own
// conversion), except that --fault ignore_limits drops the limits; Solve3 and
// Solve3Stream answer as ikd does (server/service/solve_3d_handlers.h), except
// that
// --fault spatial_elbow_angle adds 0.1 rad to every elbow_angle. SolveJoints
// and SolveJointsBatch answer with the solver's SolveTwoBoneJoints (this
// file's own conversion: ikd's handlers are not needed to test ik-verify's
// gRPC path), except that --fault joints_twist solves with the twist angle
// 0.3 rad larger than asked.
//
//   faulty_ikd --listen 127.0.0.1:0 --fault opposite_bend
// prints "faulty_ikd listening grpc=HOST:PORT fault=NAME" on stderr once
// serving, and serves until killed. Test-only: no flags library, no metrics.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <set>
#include <string>

#include "grpcpp/grpcpp.h"
#include "ik/forward_kinematics.h"
#include "ik/two_bone_joints.h"
#include "ik/two_bone_solver.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/service/proto_convert.h"
#include "server/service/solve_3d_handlers.h"

namespace {

const std::set<std::string> kFaults = {"none",
                                       "opposite_bend",
                                       "angle_offset",
                                       "reached_miss",
                                       "too_close_as_reached",
                                       "miss_distance",
                                       "positions",
                                       "nan",
                                       "batch_only",
                                       "ignore_limits",
                                       "spatial_elbow_angle",
                                       "joints_twist"};

ik::Limb2 LimbOf(const ik::v1::Limb2& l) {
  return {{l.root().x(), l.root().y()}, l.upper_length(), l.lower_length()};
}

ik::SolveOptions OptionsOf(ik::v1::Bend bend, double tolerance,
                           ik::Vec2 reference) {
  ik::SolveOptions o;
  o.bend =
      bend == ik::v1::BEND_NEGATIVE ? ik::Bend::kNegative : ik::Bend::kPositive;
  o.tolerance = tolerance;
  o.reference_direction = reference;
  return o;
}

void Corrupt(const std::string& fault, const ik::Limb2& limb, ik::Vec2 target,
             ik::Solution2& s) {
  const double length = limb.upper_length + limb.lower_length;
  const auto miss = [&] {
    s.miss_distance =
        std::hypot(s.pose.end.x - target.x, s.pose.end.y - target.y);
  };
  if (fault == "opposite_bend" && s.has_other_pose) {
    std::swap(s.pose, s.other_pose);
  } else if (fault == "angle_offset" || fault == "batch_only") {
    s.pose = ik::ForwardKinematics(limb, s.pose.shoulder_angle_rad + 1e-6,
                                   s.pose.elbow_angle_rad);
    miss();
  } else if (fault == "reached_miss" && s.outcome == ik::Outcome::kTooFar) {
    s.outcome = ik::Outcome::kReached;
  } else if (fault == "too_close_as_reached" &&
             s.outcome == ik::Outcome::kTooClose) {
    s.outcome = ik::Outcome::kReached;
  } else if (fault == "miss_distance") {
    s.miss_distance += 1e-3 * length;
  } else if (fault == "positions") {
    s.pose.end.x += 1e-6 * length;
  } else if (fault == "nan") {
    s.pose.shoulder_angle_rad = std::numeric_limits<double>::quiet_NaN();
  }
}

void ToProto(const ik::Pose2& p, ik::v1::Pose2* out) {
  out->set_shoulder_angle(p.shoulder_angle_rad);
  out->set_elbow_angle(p.elbow_angle_rad);
  out->mutable_elbow()->set_x(p.elbow.x);
  out->mutable_elbow()->set_y(p.elbow.y);
  out->mutable_end()->set_x(p.end.x);
  out->mutable_end()->set_y(p.end.y);
}

ik::Vec3 FromProto(const ik::v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }
ik::Frame3 FromProto(const ik::v1::Frame3& f) {
  return {FromProto(f.x_axis()), FromProto(f.y_axis()), FromProto(f.z_axis()),
          FromProto(f.origin())};
}
void ToProto(const ik::Vec3& v, ik::v1::Vec3* out) {
  out->set_x(v.x);
  out->set_y(v.y);
  out->set_z(v.z);
}
void ToProto(const ik::Frame3& f, ik::v1::Frame3* out) {
  ToProto(f.x_axis, out->mutable_x_axis());
  ToProto(f.y_axis, out->mutable_y_axis());
  ToProto(f.z_axis, out->mutable_z_axis());
  ToProto(f.origin, out->mutable_origin());
}
void ToProto(const ik::Quat& q, ik::v1::Quat* out) {
  out->set_x(q.x);
  out->set_y(q.y);
  out->set_z(q.z);
  out->set_w(q.w);
}

// SolveJoints as the API describes it, with the fault's twist.
grpc::Status AnswerJoints(const std::string& fault,
                          const ik::v1::SolveJointsRequest& in,
                          ik::v1::SolveJointsResponse* out) {
  ik::JointsRequest r;
  r.root_joint = FromProto(in.root_joint());
  r.elbow_joint = FromProto(in.elbow_joint());
  r.end_joint = FromProto(in.end_joint());
  r.target = FromProto(in.target());
  r.pole = FromProto(in.pole());
  if (in.has_elbow_axis()) r.elbow_axis = FromProto(in.elbow_axis());
  r.twist_angle_rad = in.twist_angle() + (fault == "joints_twist" ? 0.3 : 0.0);
  r.weight = in.has_weight() ? in.weight() : 1.0;
  r.soften = in.soften();
  r.tolerance = in.tolerance();
  if (in.has_elbow_limits()) {
    r.elbow_limits = ik::HingeLimits{in.elbow_limits().min_angle(),
                                     in.elbow_limits().max_angle()};
  }
  if (in.has_end_rotation()) {
    const ik::v1::Quat& q = in.end_rotation();
    r.end_rotation = ik::Quat{q.x(), q.y(), q.z(), q.w()};
  }
  r.end_rotation_weight =
      in.has_end_rotation_weight() ? in.end_rotation_weight() : 1.0;
  if (std::optional<ik::JointsInputError> e = ik::ValidateJointsRequest(r)) {
    return {grpc::StatusCode::INVALID_ARGUMENT, e->message};
  }
  const ik::JointsSolution s = ik::SolveTwoBoneJoints(r);
  out->set_outcome(static_cast<ik::v1::Outcome>(s.outcome));
  ToProto(s.root_correction, out->mutable_root_correction());
  ToProto(s.elbow_correction, out->mutable_elbow_correction());
  ToProto(s.end_correction, out->mutable_end_correction());
  ToProto(s.elbow, out->mutable_elbow());
  ToProto(s.end, out->mutable_end());
  out->set_elbow_angle(s.elbow_angle_rad);
  out->set_miss_distance(s.miss_distance);
  out->set_soften_distance(s.soften_distance);
  ToProto(s.root_joint, out->mutable_root_joint());
  ToProto(s.elbow_joint, out->mutable_elbow_joint());
  ToProto(s.end_joint, out->mutable_end_joint());
  return grpc::Status::OK;
}

class FaultyService final : public ik::v1::IkService::Service {
 public:
  explicit FaultyService(std::string fault) : fault_(std::move(fault)) {}

  grpc::Status Solve(grpc::ServerContext*, const ik::v1::SolveRequest* request,
                     ik::v1::SolveResponse* response) override {
    Answer(*request, response);
    return grpc::Status::OK;
  }

  grpc::Status SolveBatch(grpc::ServerContext*,
                          const ik::v1::SolveBatchRequest* request,
                          ik::v1::SolveBatchResponse* response) override {
    const ik::Limb2 limb = LimbOf(request->limb());
    const ik::SolveOptions options =
        OptionsOf(request->bend(), request->tolerance(), {1, 0});
    const int n = std::min(request->target_x_size(), request->target_y_size());
    for (int i = 0; i < n; ++i) {
      const ik::Vec2 target{request->target_x(i), request->target_y(i)};
      ik::Solution2 s = ik::SolveTwoBone(limb, target, options);
      Corrupt(fault_, limb, target, s);
      response->add_outcome(static_cast<ik::v1::Outcome>(s.outcome));
      response->add_shoulder_angle(s.pose.shoulder_angle_rad);
      response->add_elbow_angle(s.pose.elbow_angle_rad);
      response->add_miss_distance(s.miss_distance);
      response->add_end_x(s.pose.end.x);
      response->add_end_y(s.pose.end.y);
    }
    return grpc::Status::OK;
  }

  grpc::Status SolveStream(
      grpc::ServerContext*,
      grpc::ServerReaderWriter<ik::v1::SolveResponse, ik::v1::SolveRequest>*
          stream) override {
    ik::v1::SolveRequest request;
    while (stream->Read(&request)) {
      ik::v1::SolveResponse response;
      Answer(request, &response);
      if (!stream->Write(response)) break;
    }
    return grpc::Status::OK;
  }

  grpc::Status Solve3(grpc::ServerContext*,
                      const ik::v1::Solve3Request* request,
                      ik::v1::Solve3Response* response) override {
    return Answer3(*request, response);
  }

  grpc::Status Solve3Stream(
      grpc::ServerContext*,
      grpc::ServerReaderWriter<ik::v1::Solve3Response, ik::v1::Solve3Request>*
          stream) override {
    ik::v1::Solve3Request request;
    while (stream->Read(&request)) {
      ik::v1::Solve3Response response;
      if (grpc::Status s = Answer3(request, &response); !s.ok()) return s;
      if (!stream->Write(response)) break;
    }
    return grpc::Status::OK;
  }

  grpc::Status SolveJoints(grpc::ServerContext*,
                           const ik::v1::SolveJointsRequest* request,
                           ik::v1::SolveJointsResponse* response) override {
    return AnswerJoints(fault_, *request, response);
  }

  grpc::Status SolveJointsBatch(
      grpc::ServerContext*, const ik::v1::SolveJointsBatchRequest* request,
      ik::v1::SolveJointsBatchResponse* response) override {
    for (const ik::v1::SolveJointsRequest& chain : request->chains()) {
      grpc::Status s = AnswerJoints(fault_, chain, response->add_chains());
      if (!s.ok()) return s;
    }
    return grpc::Status::OK;
  }

 private:
  void Answer(const ik::v1::SolveRequest& request,
              ik::v1::SolveResponse* response) const {
    const ik::Limb2 limb = LimbOf(request.limb());
    const ik::Vec2 target{request.target().x(), request.target().y()};
    ik::SolveOptions options = ik::server::ToSolveOptions(request);
    if (fault_ == "ignore_limits") options.limits.reset();
    ik::Solution2 s = ik::SolveTwoBone(limb, target, options);
    if (fault_ != "batch_only") Corrupt(fault_, limb, target, s);
    response->set_outcome(static_cast<ik::v1::Outcome>(s.outcome));
    ToProto(s.pose, response->mutable_pose());
    response->set_miss_distance(s.miss_distance);
    if (s.has_other_pose) ToProto(s.other_pose, response->mutable_other_pose());
    response->set_stretch_factor(s.stretch_factor);
    response->set_soften_distance(s.soften_distance);
  }

  grpc::Status Answer3(const ik::v1::Solve3Request& request,
                       ik::v1::Solve3Response* response) const {
    grpc::Status status = ik::server::HandleSolve3(request, response);
    if (status.ok() && fault_ == "spatial_elbow_angle") {
      response->set_elbow_angle(response->elbow_angle() + 0.1);
    }
    return status;
  }

  std::string fault_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string listen = "127.0.0.1:0";
  std::string fault = "none";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--listen") == 0) {
      listen = argv[i + 1];
    } else if (std::strcmp(argv[i], "--fault") == 0) {
      fault = argv[i + 1];
    } else {
      std::fprintf(stderr,
                   "usage: faulty_ikd [--listen ADDR] [--fault NAME]\n");
      return 2;
    }
  }
  if (!kFaults.contains(fault)) {
    std::fprintf(stderr, "faulty_ikd: unknown fault '%s'\n", fault.c_str());
    return 2;
  }
  FaultyService service(fault);
  int port = 0;
  grpc::ServerBuilder builder;
  builder.AddListeningPort(listen, grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    std::fprintf(stderr, "faulty_ikd: cannot listen on %s\n", listen.c_str());
    return 1;
  }
  const std::string host = listen.substr(0, listen.rfind(':'));
  std::fprintf(stderr, "faulty_ikd listening grpc=%s:%d fault=%s\n",
               host.c_str(), port, fault.c_str());
  std::fflush(stderr);
  server->Wait();
  return 0;
}
