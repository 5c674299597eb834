// GET /metrics on ikd's HTTP server; see metrics_endpoint.h.
#include "server/gateway/metrics_endpoint.h"

#include <utility>

#include "prometheus/text_serializer.h"

namespace ik::server {
namespace {

// The Prometheus text exposition format, version 0.0.4.
constexpr char kTextFormat[] = "text/plain; version=0.0.4; charset=utf-8";
// A scrape has no body.
constexpr std::size_t kMaxBodyBytes = 0;

}  // namespace

absl::StatusOr<std::unique_ptr<MetricsEndpoint>> MetricsEndpoint::Start(
    const Options& options, prometheus::Registry& registry,
    ConnectionMetrics* connections) {
  std::unique_ptr<MetricsEndpoint> created(new MetricsEndpoint());
  HttpServer::Options server_options;
  server_options.listen = options.listen;
  server_options.frontend = Frontend::kMetrics;
  server_options.limits = options.limits;
  server_options.body_limit = [](std::string_view) { return kMaxBodyBytes; };
  server_options.overloaded =
      PlainTextAnswer(503, "too many connections to /metrics, retry later\n");
  // Serialising the registry takes well under a millisecond: it runs on the
  // event loop.
  auto handler = [&registry](HttpServerRequest request,
                             HttpServer::Respond respond) {
    if (request.path != "/metrics") {
      respond(PlainTextAnswer(404, "no such path: " + request.path +
                                       " (metrics are at /metrics)\n"));
      return;
    }
    if (request.method != "GET" && request.method != "HEAD") {
      HttpServerAnswer answer = PlainTextAnswer(405, "use GET /metrics\n");
      answer.headers.emplace_back("Allow", "GET, HEAD");
      respond(std::move(answer));
      return;
    }
    if (request.body_too_large) {
      respond(PlainTextAnswer(413, "a scrape has no body\n"));
      return;
    }
    HttpServerAnswer answer;
    answer.content_type = kTextFormat;
    answer.body = prometheus::TextSerializer().Serialize(registry.Collect());
    respond(std::move(answer));
  };
  absl::StatusOr<std::unique_ptr<HttpServer>> server = HttpServer::Start(
      std::move(server_options), std::move(handler), connections);
  if (!server.ok()) return server.status();
  created->server_ = *std::move(server);
  return created;
}

}  // namespace ik::server
