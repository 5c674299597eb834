// ikd's HTTP/JSON gateway: ik.v1 over HTTP/1.1 with protobuf's canonical JSON
// mapping, plus GET /healthz and the playground's static files, served by
// ikd's event-driven HTTP server (server/transport/http_server.h, Boost.Beast).
//
// Routes (everything else is 404, a known path with the wrong method 405):
//   POST /v1/solve         body: JSON ik.v1.SolveRequest -> SolveResponse
//   POST /v1/solve:batch   body: JSON SolveBatchRequest -> SolveBatchResponse
//   POST /v1/solve3        body: JSON Solve3Request -> Solve3Response
//   POST /v1/solve3:batch  body: JSON Solve3BatchRequest -> Solve3BatchResponse
//   POST /v1/solve_joints  body: JSON SolveJointsRequest -> SolveJointsResponse
//   POST /v1/solve_joints:batch
//                          body: JSON SolveJointsBatchRequest ->
//                          SolveJointsBatchResponse
//   GET  /healthz          200 {"status":"SERVING"} or 503 NOT_SERVING
//   GET  / and /<file>     the files of client/web/, embedded at build time
//
// The API routes run the same validation and handlers as the gRPC service
// (server/service/solve_handlers.h, solve_3d_handlers.h,
// solve_joints_handlers.h), so answers and error messages are identical, and
// record the same metrics under the method labels http_solve,
// http_solve_batch, http_solve3, http_solve3_batch, http_solve_joints and
// http_solve_joints_batch. Errors carry a JSON body {"code":"INVALID_ARGUMENT",
// "message":"..."} (gRPC code name and the same message) with the HTTP status
// of HttpStatusFor(code): 400 bad input or JSON, 413 over a limit, 503 while
// draining.
#ifndef IK_SERVER_HTTP_GATEWAY_H_
#define IK_SERVER_HTTP_GATEWAY_H_

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "grpcpp/support/status.h"
#include "server/service/answered_calls.h"
#include "server/service/message_shapes.h"
#include "server/service/service_metrics.h"
#include "server/service/worker_pool.h"
#include "server/transport/connection_limiter.h"
#include "server/transport/http_server.h"

namespace ik::server {

class AnswerSampler;

// Request bodies accepted on the routes of `shape` (its batch route and its
// single-target twin: /v1/solve and /v1/solve:batch for kSolveBatchShape,
// /v1/solve3 and /v1/solve3:batch for kSolve3BatchShape, /v1/solve_joints
// and /v1/solve_joints:batch for kSolveJointsBatchShape) for batches of at
// most `max_entries` entries (the shape's BindingCapOf the server's limits):
// JsonBytesPerTarget of the request's shape (server/service/message_shapes.h:
// 64 B per planar target, 192 B per spatial one with its pole, 2,304 B per
// chain) per entry plus 64 KiB for the limb, the options and a batch a few
// entries over its cap (refused naming the flag). Larger bodies get 413
// before they are parsed.
std::size_t MaxHttpBodyBytes(const BatchShape& shape, std::size_t max_entries);

// The batch method (kBatchShapes) whose http_route is `path` or `path` +
// ":batch" (a single call shares its batch's limits); null for other paths.
const BatchShape* BatchShapeOfRoute(std::string_view path);

// The body limit of a request to `path`: MaxHttpBodyBytes of
// BatchShapeOfRoute(path) at its cap under `limits`; 64 KiB on every other
// path, which reads no body.
std::size_t HttpBodyLimit(std::string_view path, const BatchLimits& limits);

// HTTP status for a gRPC status code: OK 200, INVALID_ARGUMENT 400,
// RESOURCE_EXHAUSTED 413, UNAVAILABLE 503, NOT_FOUND 404, UNIMPLEMENTED
// 405, DEADLINE_EXCEEDED 504, anything else 500.
int HttpStatusFor(grpc::StatusCode code);

// Upper-case gRPC name of `code` as in the error body ("INVALID_ARGUMENT").
std::string GrpcCodeName(grpc::StatusCode code);

// Content-Type served for a static file, from its extension ("text/html;
// charset=utf-8" for .html, "text/javascript; charset=utf-8" for .js,
// "text/css; charset=utf-8", "image/png", "image/svg+xml",
// "application/json"; otherwise "application/octet-stream").
std::string_view ContentTypeFor(std::string_view path);

class HttpGateway {
 public:
  struct Options {
    // "host:port"; port 0 picks a free port (see address()).
    std::string listen;
    // The server's --max-batch and --max-chains: the batch limits and (via
    // HttpBodyLimit) the body limits.
    BatchLimits batch_limits;
    // Threads that parse, solve and print API calls: calls handled at once
    // (more wait in the queue, one per open connection at most). GET
    // routes are answered on the event loop.
    int threads = 8;
    // Deadlines and connection caps of the port (--http-* flags).
    HttpLimits limits;
  };

  // Starts listening. Borrows `metrics`, `sampler` and `connections` (the
  // last two may be null), which must outlive the gateway. On failure
  // (address in use or invalid) returns UNAVAILABLE naming the address.
  static absl::StatusOr<std::unique_ptr<HttpGateway>> Start(
      const Options& options, ServiceMetrics& metrics, AnswerSampler* sampler,
      ConnectionMetrics* connections);
  ~HttpGateway();
  HttpGateway(const HttpGateway&) = delete;
  HttpGateway& operator=(const HttpGateway&) = delete;

  // "host:port" actually bound.
  const std::string& address() const { return address_; }

  // /healthz answers 503 NOT_SERVING from now on. Thread-safe.
  void SetNotServing() { serving_.store(false, std::memory_order_release); }
  // API calls get 503 UNAVAILABLE from now on (static files and /healthz
  // are still served). Thread-safe.
  void StartDraining() { draining_.store(true, std::memory_order_release); }
  // Closes the listener and every connection, and waits for calls being
  // handled. Idempotent.
  void Stop();

 private:
  HttpGateway(const Options& options, ServiceMetrics& metrics,
              AnswerSampler* sampler);
  // Called on the event loop: API calls go to pool_, the rest is answered
  // at once.
  void OnRequest(HttpServerRequest request, HttpServer::Respond respond);
  HttpServerAnswer Handle(const HttpServerRequest& request);
  // One JSON call of `method`: refuses it while draining, refuses a body
  // over HttpBodyLimit(its path), parses the body as Request, runs
  // `solve(request, &response)` (which validates, solves and records
  // outcomes) and answers; records the call's status. A new route is one
  // Handle* calling this and a row of Handle's route table.
  template <typename Request, typename Response, typename Solve>
  HttpServerAnswer ServeJsonCall(const HttpServerRequest& request,
                                 Method method, Solve solve);
  HttpServerAnswer HandleSolve(const HttpServerRequest& http);
  HttpServerAnswer HandleSolveBatch(const HttpServerRequest& http);
  HttpServerAnswer HandleSolve3(const HttpServerRequest& http);
  HttpServerAnswer HandleSolve3Batch(const HttpServerRequest& http);
  HttpServerAnswer HandleSolveJoints(const HttpServerRequest& http);
  HttpServerAnswer HandleSolveJointsBatch(const HttpServerRequest& http);

  const Options options_;
  ServiceMetrics& metrics_;
  const AnsweredCalls answered_;
  std::atomic<bool> serving_{true};
  std::atomic<bool> draining_{false};
  std::unique_ptr<HttpServer> server_;
  // After server_: destroyed (its queued calls answered into the stopped
  // server) before it.
  std::unique_ptr<WorkerPool> pool_;
  std::string address_;
};

}  // namespace ik::server

#endif  // IK_SERVER_HTTP_GATEWAY_H_
