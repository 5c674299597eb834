// ikd's HTTP/JSON gateway on civetweb; see http_gateway.h.
#include "server/http_gateway.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <functional>
#include <future>
#include <string>
#include <vector>

#include "civetweb.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "server/listener_waker.h"
#include "server/solve3_handlers.h"
#include "server/solve_handlers.h"
#include "server/web_assets.h"

namespace ik::server {
namespace {

using grpc::Status;
using grpc::StatusCode;

constexpr std::size_t kBodyBytesPerTarget = 64;
constexpr std::size_t kBody3BytesPerTarget = 192;
constexpr std::size_t kBodyHeadroomBytes = 64 * 1024;

const Status kShuttingDown(StatusCode::UNAVAILABLE,
                           "ikd is shutting down; retry on another replica");

// "host" part of "host:port" (IPv6 hosts keep their brackets).
std::string HostOf(const std::string& address) {
  const std::size_t colon = address.rfind(':');
  return colon == std::string::npos ? address : address.substr(0, colon);
}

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

void Send(mg_connection* connection, int http_status,
          std::string_view content_type, std::string_view body,
          const char* allow = nullptr) {
  mg_response_header_start(connection, http_status);
  mg_response_header_add(connection, "Content-Type", content_type.data(),
                         static_cast<int>(content_type.size()));
  const std::string length = std::to_string(body.size());
  mg_response_header_add(connection, "Content-Length", length.c_str(), -1);
  mg_response_header_add(connection, "Cache-Control", "no-store", -1);
  mg_response_header_add(connection, "X-Content-Type-Options", "nosniff", -1);
  if (allow != nullptr) mg_response_header_add(connection, "Allow", allow, -1);
  mg_response_header_send(connection);
  const mg_request_info* request = mg_get_request_info(connection);
  if (std::strcmp(request->request_method, "HEAD") != 0 && !body.empty()) {
    mg_write(connection, body.data(), body.size());
  }
}

// Answers `status` (not OK) with its JSON error body `error_json`.
int SendErrorJson(mg_connection* connection, const Status& status,
                  const std::string& error_json, const char* allow = nullptr) {
  const int http_status = HttpStatusFor(status.error_code());
  Send(connection, http_status, "application/json", error_json, allow);
  return http_status;
}

// Said when the pool cannot take the work (it never should: it has a thread
// per civetweb worker); a constant, so that no JSON printing is needed.
constexpr char kBusyJson[] =
    "{\"code\":\"UNAVAILABLE\",\"message\":\"HTTP gateway busy, retry "
    "later\"}\n";

// Reads the request body, at most `limit` bytes: RESOURCE_EXHAUSTED when the
// body (declared or actual) is larger.
Status ReadBody(mg_connection* connection, std::size_t limit,
                std::size_t max_batch, std::string* body) {
  const mg_request_info* request = mg_get_request_info(connection);
  const auto too_large = [&](const std::string& size) {
    return Status(StatusCode::RESOURCE_EXHAUSTED,
                  "request body of " + size + " exceeds the limit of " +
                      std::to_string(limit) +
                      " bytes (set by the server's --max-batch of " +
                      std::to_string(max_batch) + ")");
  };
  if (request->content_length > 0 &&
      static_cast<unsigned long long>(request->content_length) > limit) {
    return too_large(std::to_string(request->content_length) + " bytes");
  }
  body->clear();
  // On the heap: civetweb's worker threads have small stacks.
  std::vector<char> buffer(16384);
  while (true) {
    const int n = mg_read(connection, buffer.data(), buffer.size());
    if (n <= 0) break;
    body->append(buffer.data(), static_cast<std::size_t>(n));
    if (body->size() > limit) return too_large("more than that");
  }
  return Status::OK;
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

std::size_t MaxHttpBodyBytes(std::size_t max_batch) {
  return max_batch * kBodyBytesPerTarget + kBodyHeadroomBytes;
}

std::size_t MaxHttp3BodyBytes(std::size_t max_batch) {
  return max_batch * kBody3BytesPerTarget + kBodyHeadroomBytes;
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
                         ShadowVerifier* verifier)
    : options_(options),
      metrics_(metrics),
      answered_(metrics, verifier),
      pool_(std::make_unique<WorkerPool>(
          static_cast<std::size_t>(std::max(1, options.threads)),
          static_cast<std::size_t>(std::max(1, options.threads)))) {}

HttpGateway::~HttpGateway() { Stop(); }

grpc::Status HttpGateway::Start(const Options& options, ServiceMetrics& metrics,
                                ShadowVerifier* verifier,
                                std::unique_ptr<HttpGateway>* gateway) {
  gateway->reset();
  mg_init_library(0);
  std::unique_ptr<HttpGateway> created(
      new HttpGateway(options, metrics, verifier));
  const std::string threads = std::to_string(std::max(1, options.threads));
  // No document_root: civetweb serves no files of its own, only the
  // handler's answers.
  const char* configuration[] = {"listening_ports",
                                 options.listen.c_str(),
                                 "num_threads",
                                 threads.c_str(),
                                 "request_timeout_ms",
                                 "30000",
                                 "enable_keep_alive",
                                 "yes",
                                 nullptr};
  mg_callbacks callbacks{};
  // civetweb would print its errors on stderr; they are in `error` instead.
  callbacks.log_message = [](const mg_connection*, const char*) { return 1; };
  mg_init_data init{};
  init.callbacks = &callbacks;
  init.user_data = created.get();
  init.configuration_options = configuration;
  char error_text[256] = "";
  unsigned error_code = 0;
  mg_error_data error{&error_code, error_text, sizeof error_text};
  created->context_ = mg_start2(&init, &error);
  if (created->context_ == nullptr) {
    mg_exit_library();
    return Status(
        StatusCode::UNAVAILABLE,
        "cannot serve HTTP on " + options.listen + ": " +
            (error_text[0] != '\0' ? error_text : "address in use or invalid"));
  }
  mg_set_request_handler(created->context_, "/", &HttpGateway::HandleRequest,
                         created.get());
  mg_server_port ports[4];
  const int count = mg_get_server_ports(created->context_, 4, ports);
  created->address_ = HostOf(options.listen) + ":" +
                      std::to_string(count > 0 ? ports[0].port : 0);
  *gateway = std::move(created);
  return Status::OK;
}

void HttpGateway::Stop() {
  if (context_ == nullptr) return;
  mg_context* context = context_;
  context_ = nullptr;
  RunWhileWakingListener(address_, [context] { mg_stop(context); });
  mg_exit_library();
}

int HttpGateway::HandleRequest(mg_connection* connection, void* gateway) {
  auto* self = static_cast<HttpGateway*>(gateway);
  int http_status = 0;
  // The whole request, reading and writing included, runs on the pool (the
  // connection is not touched by civetweb meanwhile: this thread waits).
  if (!self->RunOnPool([&] { http_status = self->Handle(connection); })) {
    mg_send_http_error(connection, 503, "%s", kBusyJson);
    return 503;
  }
  return http_status;
}

int HttpGateway::Handle(mg_connection* connection) {
  const mg_request_info* request = mg_get_request_info(connection);
  const std::string_view method = request->request_method;
  const std::string_view path =
      request->local_uri != nullptr ? request->local_uri : "";
  const bool is_get = method == "GET" || method == "HEAD";
  const auto wrong_method = [&](const char* allow) {
    return SendError(
        connection,
        Status(StatusCode::UNIMPLEMENTED,
               "method " + std::string(method) + " is not " + "allowed on " +
                   std::string(path) + "; use " + allow),
        allow);
  };
  if (path == "/v1/solve" || path == "/v1/solve:batch" ||
      path == "/v1/solve3" || path == "/v1/solve3:batch") {
    if (method != "POST") return wrong_method("POST");
    if (path == "/v1/solve") return HandleSolve(connection);
    if (path == "/v1/solve:batch") return HandleSolveBatch(connection);
    if (path == "/v1/solve3") return HandleSolve3(connection);
    return HandleSolve3Batch(connection);
  }
  if (path == "/healthz") {
    if (!is_get) return wrong_method("GET, HEAD");
    const bool serving = serving_.load(std::memory_order_acquire);
    Send(connection, serving ? 200 : 503, "application/json",
         serving ? "{\"status\":\"SERVING\"}\n"
                 : "{\"status\":\"NOT_SERVING\"}\n");
    return serving ? 200 : 503;
  }
  if (const WebAsset* asset = FindAsset(path); asset != nullptr) {
    if (!is_get) return wrong_method("GET, HEAD");
    Send(connection, 200, ContentTypeFor(asset->path), asset->body);
    return 200;
  }
  return SendError(
      connection,
      Status(StatusCode::NOT_FOUND,
             "no such path: " + std::string(path) +
                 " (the API is POST /v1/solve, /v1/solve:batch, /v1/solve3 "
                 "and /v1/solve3:batch)"));
}

bool HttpGateway::RunOnPool(const std::function<void()>& work) {
  std::promise<void> done;
  if (!pool_->TrySubmit([&work, &done] {
        work();
        done.set_value();
      })) {
    return false;
  }
  done.get_future().wait();
  return true;
}

int HttpGateway::SendError(mg_connection* connection, const Status& status,
                           const char* allow) {
  return SendErrorJson(connection, status, ErrorJson(status), allow);
}

template <typename Request, typename Response, typename Solve>
int HttpGateway::ServeJsonCall(mg_connection* connection, Method method,
                               std::size_t body_limit, Solve solve) {
  CallRecorder recorder(metrics_, method);
  std::string body;
  Status status =
      draining_.load(std::memory_order_acquire) ? kShuttingDown : Status::OK;
  if (status.ok()) {
    status = ReadBody(connection, body_limit, options_.max_batch, &body);
  }
  std::string answer;
  if (status.ok()) {
    Request request;
    Response response;
    status = ParseJson(body, &request);
    if (status.ok()) status = solve(request, &response);
    if (status.ok()) answer = ToJson(response);
  }
  if (!status.ok()) answer = ErrorJson(status);
  recorder.Finish(status.error_code());
  if (!status.ok()) return SendErrorJson(connection, status, answer);
  Send(connection, 200, "application/json", answer);
  return 200;
}

int HttpGateway::HandleSolve(mg_connection* connection) {
  return ServeJsonCall<v1::SolveRequest, v1::SolveResponse>(
      connection, Method::kHttpSolve, MaxHttpBodyBytes(options_.max_batch),
      [this](const v1::SolveRequest& request, v1::SolveResponse* response) {
        const Status status = server::HandleSolve(request, response);
        if (status.ok()) answered_.Record(request, *response);
        return status;
      });
}

int HttpGateway::HandleSolveBatch(mg_connection* connection) {
  return ServeJsonCall<v1::SolveBatchRequest, v1::SolveBatchResponse>(
      connection, Method::kHttpSolveBatch, MaxHttpBodyBytes(options_.max_batch),
      [this](const v1::SolveBatchRequest& request,
             v1::SolveBatchResponse* response) {
        OutcomeCounts counts{};
        // The batch runs on this civetweb thread; nothing cancels it
        // (HTTP/1.1 gives no cancellation signal before the answer).
        const Status status = server::HandleSolveBatch(
            request, options_.max_batch, [] { return false; }, response,
            &counts);
        if (status.ok()) answered_.RecordBatch(request, *response, counts);
        return status;
      });
}

// As the gRPC Solve3 and Solve3Batch (server/ik_service.cc).
int HttpGateway::HandleSolve3(mg_connection* connection) {
  return ServeJsonCall<v1::Solve3Request, v1::Solve3Response>(
      connection, Method::kHttpSolve3, MaxHttp3BodyBytes(options_.max_batch),
      [this](const v1::Solve3Request& request, v1::Solve3Response* response) {
        const Status status = server::HandleSolve3(request, response);
        if (status.ok()) answered_.Record(request, *response);
        return status;
      });
}

int HttpGateway::HandleSolve3Batch(mg_connection* connection) {
  return ServeJsonCall<v1::Solve3BatchRequest, v1::Solve3BatchResponse>(
      connection, Method::kHttpSolve3Batch,
      MaxHttp3BodyBytes(options_.max_batch),
      [this](const v1::Solve3BatchRequest& request,
             v1::Solve3BatchResponse* response) {
        OutcomeCounts counts{};
        const Status status = server::HandleSolve3Batch(
            request, options_.max_batch, [] { return false; }, response,
            &counts);
        if (status.ok()) answered_.RecordBatch(request, *response, counts);
        return status;
      });
}

}  // namespace ik::server
