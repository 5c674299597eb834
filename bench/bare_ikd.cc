// bare_ikd: a bare gRPC peer of ikd for comparisons (memory under attack,
// throughput): the generated typed ik.v1.IkService on the callback API,
// DefaultReactor, the same solver and proto conversions, and nothing else:
// no validation, metrics, interceptor, health, reflection, quota, caps or
// own listener. Solve and SolveBatch only; other methods are UNIMPLEMENTED.
// Never serve anything real with it: bad requests reach the solver.
//
//   bare_ikd [--listen 127.0.0.1:0]
//
// Prints "bare_ikd listening grpc=HOST:PORT" on stderr; stops on SIGINT or
// SIGTERM.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "CLI/CLI.hpp"
#include "grpcpp/grpcpp.h"
#include "ik/two_bone_solver.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/proto_convert.h"
#include "server/stop_signal.h"

namespace {

class BareIkService final : public ik::v1::IkService::CallbackService {
 public:
  grpc::ServerUnaryReactor* Solve(grpc::CallbackServerContext* context,
                                  const ik::v1::SolveRequest* request,
                                  ik::v1::SolveResponse* response) override {
    const ik::Solution2 solution =
        ik::SolveTwoBone(ik::server::ToDomain(request->limb()),
                         ik::server::ToDomain(request->target()),
                         ik::server::ToSolveOptions(*request));
    ik::server::ToProto(solution, response);
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }

  grpc::ServerUnaryReactor* SolveBatch(
      grpc::CallbackServerContext* context,
      const ik::v1::SolveBatchRequest* request,
      ik::v1::SolveBatchResponse* response) override {
    const ik::Limb2 limb = ik::server::ToDomain(request->limb());
    const ik::SolveOptions options = ik::server::ToSolveOptions(*request);
    const int n = std::min(request->target_x_size(), request->target_y_size());
    for (int i = 0; i < n; ++i) {
      const ik::Solution2 s = ik::SolveTwoBone(
          limb, {request->target_x(i), request->target_y(i)}, options);
      response->add_shoulder_angle(s.pose.shoulder_angle_rad);
      response->add_elbow_angle(s.pose.elbow_angle_rad);
      response->add_miss_distance(s.miss_distance);
      response->add_end_x(s.pose.end.x);
      response->add_end_y(s.pose.end.y);
      response->add_outcome(ik::server::ToProto(s.outcome));
    }
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string listen = "127.0.0.1:0";
  CLI::App app{"bare_ikd: a bare gRPC peer of ikd for benchmarks"};
  app.add_option("--listen", listen, "gRPC address host:port")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  ik::server::InstallStopSignalHandlers();
  BareIkService service;
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(listen, grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    std::fprintf(stderr, "bare_ikd: cannot listen on %s\n", listen.c_str());
    return 1;
  }
  std::fprintf(stderr, "bare_ikd listening grpc=%s:%d\n",
               listen.substr(0, listen.rfind(':')).c_str(), port);
  std::fflush(stderr);
  ik::server::WaitForStopSignal();
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
  return 0;
}
