// sync_ikd: a plain synchronous-API gRPC peer of ikd for comparisons: the
// generated typed ik.v1.IkService::Service (gRPC's thread pool runs each
// call), the same maths as bare_ikd (bench/peer_maths.h), nothing else.
// Solve, SolveBatch and SolveStream; other methods are UNIMPLEMENTED. Never
// serve anything real with it: bad requests reach the solver.
//
//   sync_ikd [--listen 127.0.0.1:0]
//
// Prints "sync_ikd listening grpc=HOST:PORT" on stderr; stops on SIGINT or
// SIGTERM.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "CLI/CLI.hpp"
#include "bench/peer_maths.h"
#include "grpcpp/grpcpp.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/stop_signal.h"

namespace {

class SyncIkService final : public ik::v1::IkService::Service {
 public:
  grpc::Status Solve(grpc::ServerContext* /*context*/,
                     const ik::v1::SolveRequest* request,
                     ik::v1::SolveResponse* response) override {
    ik::bench::PeerSolve(*request, response);
    return grpc::Status::OK;
  }

  grpc::Status SolveBatch(grpc::ServerContext* /*context*/,
                          const ik::v1::SolveBatchRequest* request,
                          ik::v1::SolveBatchResponse* response) override {
    ik::bench::PeerSolveBatch(*request, response);
    return grpc::Status::OK;
  }

  grpc::Status SolveStream(
      grpc::ServerContext* /*context*/,
      grpc::ServerReaderWriter<ik::v1::SolveResponse, ik::v1::SolveRequest>*
          stream) override {
    ik::v1::SolveRequest request;
    ik::v1::SolveResponse response;
    while (stream->Read(&request)) {
      response.Clear();
      ik::bench::PeerSolve(request, &response);
      if (!stream->Write(response)) break;
    }
    return grpc::Status::OK;
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string listen = "127.0.0.1:0";
  CLI::App app{"sync_ikd: a synchronous-API gRPC peer of ikd for benchmarks"};
  app.add_option("--listen", listen, "gRPC address host:port")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  ik::server::InstallStopSignalHandlers();
  SyncIkService service;
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(listen, grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    std::fprintf(stderr, "sync_ikd: cannot listen on %s\n", listen.c_str());
    return 1;
  }
  std::fprintf(stderr, "sync_ikd listening grpc=%s:%d\n",
               listen.substr(0, listen.rfind(':')).c_str(), port);
  std::fflush(stderr);
  ik::server::WaitForStopSignal();
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
  return 0;
}
