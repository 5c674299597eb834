// ikd's HTTP/JSON gateway on ikd's HTTP server; see http_gateway.h.
#include "server/gateway/http_gateway.h"

#include <algorithm>
#include <string>
#include <utility>

#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "server/gateway/web_assets.h"
#include "server/service/solve_3d_handlers.h"
#include "server/service/solve_handlers.h"
#include "server/service/solve_joints_handlers.h"

namespace ik::server {
namespace {

using grpc::Status;
using grpc::StatusCode;

constexpr std::size_t kBodyHeadroomBytes = 64 * 1024;

const Status kShuttingDown(StatusCode::UNAVAILABLE,
                           "ikd is shutting down; retry on another replica");

// Canonical JSON of `message`, every field printed (zeros included) so that
// clients need no defaults; messages that are unset (other_pose) stay out.
std::string ToJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  std::string json;
  // Cannot fail for ik.v1 messages (no Any, no invalid UTF-8 strings).
  (void)google::protobuf::util::MessageToJsonString(message, &json, options);
  json.push_back('\n');
  return json;
}

// A JSON string literal of `text`, escaped by protobuf's JSON printer.
std::string JsonString(const std::string& text) {
  google::protobuf::Value value;
  value.set_string_value(text);
  std::string json;
  (void)google::protobuf::util::MessageToJsonString(value, &json);
  return json;
}

// {"code":"INVALID_ARGUMENT","message":"..."}, in that order.
std::string ErrorJson(const Status& status) {
  return "{\"code\":" + JsonString(GrpcCodeName(status.error_code())) +
         ",\"message\":" + JsonString(status.error_message()) + "}\n";
}

HttpServerAnswer Answer(int http_status, std::string_view content_type,
                        std::string body, const char* allow = nullptr) {
  HttpServerAnswer answer;
  answer.status = http_status;
  answer.content_type = std::string(content_type);
  answer.body = std::move(body);
  answer.headers = {{"Cache-Control", "no-store"},
                    {"X-Content-Type-Options", "nosniff"}};
  if (allow != nullptr) answer.headers.emplace_back("Allow", allow);
  return answer;
}

// Answers `status` (not OK) with its JSON error body `error_json`.
HttpServerAnswer ErrorAnswer(const Status& status, std::string error_json,
                             const char* allow = nullptr) {
  return Answer(HttpStatusFor(status.error_code()), "application/json",
                std::move(error_json), allow);
}

HttpServerAnswer ErrorAnswer(const Status& status,
                             const char* allow = nullptr) {
  return ErrorAnswer(status, ErrorJson(status), allow);
}

// Said when the pool's queue is full (one slot per connection, so only
// with no connection cap); a constant, so that no JSON printing is needed.
constexpr char kBusyJson[] =
    "{\"code\":\"UNAVAILABLE\",\"message\":\"HTTP gateway busy, retry "
    "later\"}\n";
// Answered, with Connection: close, to a connection over a cap.
constexpr char kOverloadedJson[] =
    "{\"code\":\"UNAVAILABLE\",\"message\":\"too many connections to the "
    "HTTP gateway, retry later\"}\n";
// Queue slots of the pool when the gateway has no connection cap.
constexpr std::size_t kUncappedQueue = 1024;

// RESOURCE_EXHAUSTED for a body over its path's limit (declared or actual),
// naming the flag that sets it.
Status BodyTooLarge(const HttpServerRequest& request,
                    const BatchLimits& limits) {
  const std::string size = request.declared_length.empty()
                               ? std::string("more than that")
                               : request.declared_length + " bytes";
  const BatchShape* shape = BatchShapeOfRoute(request.path);
  const BindingCap cap = shape != nullptr
                             ? BindingCapOf(*shape, limits)
                             : BindingCap{limits.max_batch, "--max-batch"};
  return Status(StatusCode::RESOURCE_EXHAUSTED,
                "request body of " + size + " exceeds the limit of " +
                    std::to_string(HttpBodyLimit(request.path, limits)) +
                    " bytes (set by the server's " + std::string(cap.flag) +
                    " of " + std::to_string(cap.entries) + ")");
}

// Parses `body` as canonical (or proto-name) JSON of `message`.
Status ParseJson(const std::string& body, google::protobuf::Message* message) {
  const auto parsed = google::protobuf::util::JsonStringToMessage(
      body, message, google::protobuf::util::JsonParseOptions());
  if (parsed.ok()) return Status::OK;
  // The parser's reason, on one line (it may append a caret line).
  std::string reason(parsed.message());
  std::replace(reason.begin(), reason.end(), '\n', ' ');
  while (!reason.empty() && (reason.back() == ' ' || reason.back() == '^')) {
    reason.pop_back();
  }
  return Status(StatusCode::INVALID_ARGUMENT,
                "request body is not a JSON " +
                    message->GetDescriptor()->full_name() + ": " + reason);
}

const WebAsset* FindAsset(std::string_view path) {
  if (path == "/") path = "/index.html";
  for (const WebAsset& asset : WebAssets()) {
    if (asset.path == path) return &asset;
  }
  return nullptr;
}

}  // namespace

std::size_t MaxHttpBodyBytes(const BatchShape& shape, std::size_t max_entries) {
  return max_entries * JsonBytesPerTarget(shape.request) + kBodyHeadroomBytes;
}

const BatchShape* BatchShapeOfRoute(std::string_view path) {
  constexpr std::string_view kBatchSuffix = ":batch";
  for (const BatchShape* shape : kBatchShapes) {
    const std::string_view route = shape->http_route;
    const bool single_twin =
        route.size() == path.size() + kBatchSuffix.size() &&
        route.starts_with(path) && route.ends_with(kBatchSuffix);
    if (path == route || single_twin) return shape;
  }
  return nullptr;
}

std::size_t HttpBodyLimit(std::string_view path, const BatchLimits& limits) {
  const BatchShape* shape = BatchShapeOfRoute(path);
  if (shape == nullptr) return kBodyHeadroomBytes;
  return MaxHttpBodyBytes(*shape, BindingCapOf(*shape, limits).entries);
}

int HttpStatusFor(grpc::StatusCode code) {
  switch (code) {
    case StatusCode::OK:
      return 200;
    case StatusCode::INVALID_ARGUMENT:
      return 400;
    case StatusCode::NOT_FOUND:
      return 404;
    case StatusCode::UNIMPLEMENTED:
      return 405;
    case StatusCode::RESOURCE_EXHAUSTED:
      return 413;
    case StatusCode::UNAVAILABLE:
      return 503;
    case StatusCode::DEADLINE_EXCEEDED:
      return 504;
    default:
      return 500;
  }
}

std::string GrpcCodeName(grpc::StatusCode code) {
  std::string name(CodeLabel(code));
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return std::toupper(c); });
  return name;
}

std::string_view ContentTypeFor(std::string_view path) {
  const auto ends_with = [path](std::string_view suffix) {
    return path.size() >= suffix.size() &&
           path.substr(path.size() - suffix.size()) == suffix;
  };
  if (ends_with(".html")) return "text/html; charset=utf-8";
  if (ends_with(".js")) return "text/javascript; charset=utf-8";
  if (ends_with(".css")) return "text/css; charset=utf-8";
  if (ends_with(".png")) return "image/png";
  if (ends_with(".svg")) return "image/svg+xml";
  if (ends_with(".json")) return "application/json";
  return "application/octet-stream";
}

HttpGateway::HttpGateway(const Options& options, ServiceMetrics& metrics,
                         AnswerSampler* sampler)
    : options_(options),
      metrics_(metrics),
      answered_(metrics, sampler),
      pool_(std::make_unique<WorkerPool>(
          static_cast<std::size_t>(std::max(1, options.threads)),
          options.limits.connections.max_connections > 0
              ? options.limits.connections.max_connections
              : kUncappedQueue)) {}

HttpGateway::~HttpGateway() { Stop(); }

absl::StatusOr<std::unique_ptr<HttpGateway>> HttpGateway::Start(
    const Options& options, ServiceMetrics& metrics, AnswerSampler* sampler,
    ConnectionMetrics* connections) {
  std::unique_ptr<HttpGateway> created(
      new HttpGateway(options, metrics, sampler));
  HttpServer::Options server_options;
  server_options.listen = options.listen;
  server_options.frontend = Frontend::kHttp;
  server_options.limits = options.limits;
  const BatchLimits batch_limits = options.batch_limits;
  server_options.body_limit = [batch_limits](std::string_view path) {
    return HttpBodyLimit(path, batch_limits);
  };
  server_options.overloaded = Answer(503, "application/json", kOverloadedJson);
  HttpGateway* self = created.get();
  absl::StatusOr<std::unique_ptr<HttpServer>> server = HttpServer::Start(
      std::move(server_options),
      [self](HttpServerRequest request, HttpServer::Respond respond) {
        self->OnRequest(std::move(request), std::move(respond));
      },
      connections);
  if (!server.ok()) return server.status();
  created->server_ = *std::move(server);
  created->address_ = created->server_->address();
  return created;
}

void HttpGateway::Stop() {
  if (server_ == nullptr || pool_ == nullptr) return;
  server_->Stop();
  pool_.reset();  // finishes the calls queued or running
}

void HttpGateway::OnRequest(HttpServerRequest request,
                            HttpServer::Respond respond) {
  if (request.path.rfind("/v1/", 0) != 0 || request.method != "POST") {
    respond(Handle(request));
    return;
  }
  auto shared =
      std::make_shared<std::pair<HttpServerRequest, HttpServer::Respond>>(
          std::move(request), std::move(respond));
  if (!pool_->TrySubmit(
          [this, shared] { shared->second(Handle(shared->first)); })) {
    shared->second(Answer(503, "application/json", kBusyJson));
  }
}

HttpServerAnswer HttpGateway::Handle(const HttpServerRequest& request) {
  const std::string_view method = request.method;
  const std::string_view path = request.path;
  const bool is_get = method == "GET" || method == "HEAD";
  const auto wrong_method = [&](const char* allow) {
    return ErrorAnswer(
        Status(StatusCode::UNIMPLEMENTED,
               "method " + std::string(method) + " is not " + "allowed on " +
                   std::string(path) + "; use " + allow),
        allow);
  };
  // The API's routes, each answered by one Handle* (all POST).
  static constexpr struct {
    std::string_view path;
    HttpServerAnswer (HttpGateway::*handle)(const HttpServerRequest&);
  } kApiRoutes[] = {
      {"/v1/solve", &HttpGateway::HandleSolve},
      {"/v1/solve:batch", &HttpGateway::HandleSolveBatch},
      {"/v1/solve3", &HttpGateway::HandleSolve3},
      {"/v1/solve3:batch", &HttpGateway::HandleSolve3Batch},
      {"/v1/solve_joints", &HttpGateway::HandleSolveJoints},
      {"/v1/solve_joints:batch", &HttpGateway::HandleSolveJointsBatch}};
  for (const auto& route : kApiRoutes) {
    if (path != route.path) continue;
    if (method != "POST") return wrong_method("POST");
    return (this->*route.handle)(request);
  }
  if (path == "/healthz") {
    if (!is_get) return wrong_method("GET, HEAD");
    const bool serving = serving_.load(std::memory_order_acquire);
    return Answer(serving ? 200 : 503, "application/json",
                  serving ? "{\"status\":\"SERVING\"}\n"
                          : "{\"status\":\"NOT_SERVING\"}\n");
  }
  if (const WebAsset* asset = FindAsset(path); asset != nullptr) {
    if (!is_get) return wrong_method("GET, HEAD");
    return Answer(200, ContentTypeFor(asset->path), std::string(asset->body));
  }
  std::string routes;
  for (std::size_t i = 0; i < std::size(kApiRoutes); ++i) {
    if (i > 0) routes += i + 1 == std::size(kApiRoutes) ? " and " : ", ";
    routes += kApiRoutes[i].path;
  }
  return ErrorAnswer(
      Status(StatusCode::NOT_FOUND, "no such path: " + std::string(path) +
                                        " (the API is POST " + routes + ")"));
}

template <typename Request, typename Response, typename Solve>
HttpServerAnswer HttpGateway::ServeJsonCall(const HttpServerRequest& http,
                                            Method method, Solve solve) {
  CallRecorder recorder(metrics_, method);
  Status status =
      draining_.load(std::memory_order_acquire) ? kShuttingDown : Status::OK;
  if (status.ok() && http.body_too_large) {
    status = BodyTooLarge(http, options_.batch_limits);
  }
  std::string answer;
  if (status.ok()) {
    Request request;
    Response response;
    status = ParseJson(http.body, &request);
    if (status.ok()) status = solve(request, &response);
    if (status.ok()) answer = ToJson(response);
  }
  if (!status.ok()) answer = ErrorJson(status);
  recorder.Finish(status.error_code());
  if (!status.ok()) return ErrorAnswer(status, std::move(answer));
  return Answer(200, "application/json", std::move(answer));
}

HttpServerAnswer HttpGateway::HandleSolve(const HttpServerRequest& http) {
  return ServeJsonCall<v1::SolveRequest, v1::SolveResponse>(
      http, Method::kHttpSolve,
      [this](const v1::SolveRequest& request, v1::SolveResponse* response) {
        const Status status = server::HandleSolve(request, response);
        if (status.ok()) answered_.Record(request, *response);
        return status;
      });
}

HttpServerAnswer HttpGateway::HandleSolveBatch(const HttpServerRequest& http) {
  return ServeJsonCall<v1::SolveBatchRequest, v1::SolveBatchResponse>(
      http, Method::kHttpSolveBatch,
      [this](const v1::SolveBatchRequest& request,
             v1::SolveBatchResponse* response) {
        OutcomeCounts counts{};
        // The batch runs on the gateway's pool; nothing cancels it
        // (HTTP/1.1 gives no cancellation signal before the answer).
        const Status status = server::HandleSolveBatch(
            request, options_.batch_limits, [] { return false; }, response,
            &counts);
        if (status.ok()) answered_.RecordBatch(request, *response, counts);
        return status;
      });
}

// As the gRPC Solve3 and Solve3Batch (server/service/ik_service.cc).
HttpServerAnswer HttpGateway::HandleSolve3(const HttpServerRequest& http) {
  return ServeJsonCall<v1::Solve3Request, v1::Solve3Response>(
      http, Method::kHttpSolve3,
      [this](const v1::Solve3Request& request, v1::Solve3Response* response) {
        const Status status = server::HandleSolve3(request, response);
        if (status.ok()) answered_.Record(request, *response);
        return status;
      });
}

HttpServerAnswer HttpGateway::HandleSolve3Batch(const HttpServerRequest& http) {
  return ServeJsonCall<v1::Solve3BatchRequest, v1::Solve3BatchResponse>(
      http, Method::kHttpSolve3Batch,
      [this](const v1::Solve3BatchRequest& request,
             v1::Solve3BatchResponse* response) {
        OutcomeCounts counts{};
        const Status status = server::HandleSolve3Batch(
            request, options_.batch_limits, [] { return false; }, response,
            &counts);
        if (status.ok()) answered_.RecordBatch(request, *response, counts);
        return status;
      });
}

// As the gRPC SolveJoints and SolveJointsBatch (server/service/ik_service.cc).
HttpServerAnswer HttpGateway::HandleSolveJoints(const HttpServerRequest& http) {
  return ServeJsonCall<v1::SolveJointsRequest, v1::SolveJointsResponse>(
      http, Method::kHttpSolveJoints,
      [this](const v1::SolveJointsRequest& request,
             v1::SolveJointsResponse* response) {
        const Status status = server::HandleSolveJoints(request, response);
        if (status.ok()) answered_.Record(request, *response);
        return status;
      });
}

HttpServerAnswer HttpGateway::HandleSolveJointsBatch(
    const HttpServerRequest& http) {
  return ServeJsonCall<v1::SolveJointsBatchRequest,
                       v1::SolveJointsBatchResponse>(
      http, Method::kHttpSolveJointsBatch,
      [this](const v1::SolveJointsBatchRequest& request,
             v1::SolveJointsBatchResponse* response) {
        OutcomeCounts counts{};
        const Status status = server::HandleSolveJointsBatch(
            request, options_.batch_limits, [] { return false; }, response,
            &counts);
        if (status.ok()) answered_.RecordBatch(request, *response, counts);
        return status;
      });
}

}  // namespace ik::server
