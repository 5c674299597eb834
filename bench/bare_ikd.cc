// bare_ikd: a bare gRPC peer of ikd for comparisons (memory under attack,
// throughput, latency): the generated typed ik.v1.IkService on the callback
// API, DefaultReactor, the same solver and proto conversions
// (bench/peer_maths.h), and nothing else: no validation, metrics, drain
// accounting, health, reflection, quota, caps or own listener. Solve,
// SolveBatch and SolveStream only; other methods are UNIMPLEMENTED. Never
// serve anything real with it: bad requests reach the solver.
//
// With --precomputed-batch N it is instead the transport's limit for
// SolveBatch: every SolveBatch call, whatever it asks, is answered with the
// bytes of ikd's answer to an N-target batch computed once at start (raw
// method: no parsing, no solving, no serialising per call); other methods
// are UNIMPLEMENTED.
//
//   bare_ikd [--listen 127.0.0.1:0] [--precomputed-batch N]
//
// Prints "bare_ikd listening grpc=HOST:PORT" on stderr; stops on SIGINT or
// SIGTERM.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "CLI/CLI.hpp"
#include "bench/peer_maths.h"
#include "client/load.h"
#include "grpcpp/grpcpp.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/service/wire_codec.h"
#include "server/stop_signal.h"

namespace {

class BareIkService final : public ik::v1::IkService::CallbackService {
 public:
  grpc::ServerUnaryReactor* Solve(grpc::CallbackServerContext* context,
                                  const ik::v1::SolveRequest* request,
                                  ik::v1::SolveResponse* response) override {
    ik::bench::PeerSolve(*request, response);
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }

  grpc::ServerUnaryReactor* SolveBatch(
      grpc::CallbackServerContext* context,
      const ik::v1::SolveBatchRequest* request,
      ik::v1::SolveBatchResponse* response) override {
    ik::bench::PeerSolveBatch(*request, response);
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }

  grpc::ServerBidiReactor<ik::v1::SolveRequest, ik::v1::SolveResponse>*
  SolveStream(grpc::CallbackServerContext* /*context*/) override {
    return new StreamReactor();
  }

 private:
  // One request at a time: read, solve, write, read...
  class StreamReactor final
      : public grpc::ServerBidiReactor<ik::v1::SolveRequest,
                                       ik::v1::SolveResponse> {
   public:
    StreamReactor() { StartRead(&request_); }
    void OnReadDone(bool ok) override {
      if (!ok) {
        Finish(grpc::Status::OK);
        return;
      }
      response_.Clear();
      ik::bench::PeerSolve(request_, &response_);
      StartWrite(&response_);
    }
    void OnWriteDone(bool ok) override {
      if (!ok) {
        Finish(grpc::Status(grpc::StatusCode::CANCELLED, "write failed"));
        return;
      }
      StartRead(&request_);
    }
    void OnDone() override { delete this; }

   private:
    ik::v1::SolveRequest request_;
    ik::v1::SolveResponse response_;
  };
};

// The transport's limit for SolveBatch (--precomputed-batch).
class PrecomputedBatchService final
    : public ik::v1::IkService::WithRawCallbackMethod_SolveBatch<
          ik::v1::IkService::Service> {
 public:
  // The answer to the batch `ik load --rpc batch` sends first, so that its
  // size is that of ikd's answers to the benchmark's calls.
  explicit PrecomputedBatchService(int targets) {
    ik::v1::SolveBatchRequest request;
    const ik::client::LimbOptions limb = ik::client::DefaultLoadLimb();
    request.mutable_limb()->set_upper_length(limb.upper_length);
    request.mutable_limb()->set_lower_length(limb.lower_length);
    for (int i = 0; i < targets; ++i) {
      const ik::client::Point2 target = ik::client::LoadTarget(limb, i);
      request.add_target_x(target.x);
      request.add_target_y(target.y);
    }
    ik::v1::SolveBatchResponse response;
    ik::bench::PeerSolveBatch(request, &response);
    (void)ik::server::SerializeAnswer(response, &answer_);
  }

  grpc::ServerUnaryReactor* SolveBatch(grpc::CallbackServerContext* context,
                                       const grpc::ByteBuffer* /*request*/,
                                       grpc::ByteBuffer* response) override {
    *response = answer_;  // shares the slices, copies no bytes
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }

 private:
  grpc::ByteBuffer answer_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string listen = "127.0.0.1:0";
  int precomputed_batch = 0;
  CLI::App app{"bare_ikd: a bare gRPC peer of ikd for benchmarks"};
  app.add_option("--listen", listen, "gRPC address host:port")
      ->capture_default_str();
  app.add_option("--precomputed-batch", precomputed_batch,
                 "answer every SolveBatch with the precomputed answer to a "
                 "batch of this many targets (0 = solve each call)")
      ->check(CLI::Range(0, 1000000));
  CLI11_PARSE(app, argc, argv);
  ik::server::InstallStopSignalHandlers();
  BareIkService bare;
  std::unique_ptr<PrecomputedBatchService> precomputed;
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(listen, grpc::InsecureServerCredentials(), &port);
  if (precomputed_batch > 0) {
    precomputed = std::make_unique<PrecomputedBatchService>(precomputed_batch);
    builder.RegisterService(precomputed.get());
  } else {
    builder.RegisterService(&bare);
  }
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
