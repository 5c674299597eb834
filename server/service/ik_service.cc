// ik.v1.IkService on the callback API.
#include "server/service/ik_service.h"

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "server/service/message_shapes.h"
#include "server/service/request_validation.h"
#include "server/service/solve_3d_handlers.h"
#include "server/service/solve_handlers.h"
#include "server/service/solve_joints_handlers.h"
#include "server/service/wire_codec.h"

namespace ik::server {
namespace {

using grpc::Status;
using grpc::StatusCode;

bool DeadlinePassed(const grpc::CallbackServerContext* context) {
  return context->deadline() < std::chrono::system_clock::now();
}

// A client's deadline usually ends its call from the client's side (gRPC
// sends a cancellation) before ikd's copy of the deadline passes: gRPC
// rounds the timeout it sends up (by up to 1%), and ikd counts it from when
// it read the call's headers, which on a busy machine was seen to be more
// than 100 ms after the client wrote them. A call that ends this close to
// its deadline is counted as ended by it.
constexpr std::chrono::milliseconds kDeadlineSlack{500};

// What ended a call that has ended: DEADLINE_EXCEEDED when that happened at
// its deadline (see kDeadlineSlack), else CANCELLED (the client cancelled,
// or its connection went).
StatusCode EndedCode(std::chrono::system_clock::time_point deadline) {
  return deadline < std::chrono::system_clock::now() + kDeadlineSlack
             ? StatusCode::DEADLINE_EXCEEDED
             : StatusCode::CANCELLED;
}

const Status kDeadlineExceeded(StatusCode::DEADLINE_EXCEEDED,
                               "deadline passed before the call was computed");
const Status kCancelled(StatusCode::CANCELLED,
                        "call cancelled before it was computed");
const Status kShuttingDown(StatusCode::UNAVAILABLE,
                           "ikd is shutting down; retry on another replica");
const Status kCancelledEarly(StatusCode::CANCELLED,
                             "the call was cancelled before its request "
                             "arrived");

// A unary call whose client reset the stream before (or while) sending its
// request reaches the handler with no request bytes at all (gRPC 1.51 hands
// an invalid ByteBuffer); a request of zero bytes is a valid, empty buffer.
// Such calls are answered CANCELLED at once, without parsing, so that a
// rapid-reset client costs as little as possible and is counted as what it
// is (code "cancelled", not "invalid_argument").
bool CancelledBeforeRequest(const grpc::CallbackServerContext* context,
                            const grpc::ByteBuffer* request_bytes) {
  return request_bytes == nullptr || !request_bytes->Valid() ||
         context->IsCancelled();
}

// Why a call that reached its handler should not be computed: its deadline
// has passed, or it has ended (as far as gRPC has reported yet). OK
// otherwise.
Status EndedBeforeComputed(const grpc::CallbackServerContext* context) {
  if (DeadlinePassed(context)) return kDeadlineExceeded;
  if (!context->IsCancelled()) return Status::OK;
  return EndedCode(context->deadline()) == StatusCode::DEADLINE_EXCEEDED
             ? kDeadlineExceeded
             : kCancelled;
}

// gRPC 1.51 runs a unary handler with no request bytes when the call ended
// before its request arrived (deadline, cancellation), and may report the
// cancellation only after the handler has started. So such a call is
// recorded once gRPC is done with it, by what ended it; a client that
// closed its side without sending a request gets INVALID_ARGUMENT.
class NoRequestReactor final : public grpc::ServerUnaryReactor {
 public:
  NoRequestReactor(ServiceMetrics& metrics, Method method,
                   const grpc::CallbackServerContext* context,
                   CallTracker* calls)
      : tracked_(calls),
        recorder_(metrics, method),
        deadline_(context->deadline()) {
    Status status = EndedBeforeComputed(context);
    if (status.ok()) {
      status = Status(StatusCode::INVALID_ARGUMENT,
                      "the call ended without a request message");
    }
    Finish(status);
  }

  void OnCancel() override { cancelled_ = true; }
  bool InternalInlineable() override { return kInlineReactions; }

  // After OnCancel when the call was cancelled.
  void OnDone() override {
    recorder_.Finish(cancelled_ ? EndedCode(deadline_)
                                : StatusCode::INVALID_ARGUMENT);
    delete this;
  }

 private:
  const CallTracker::Scope tracked_;
  CallRecorder recorder_;
  const std::chrono::system_clock::time_point deadline_;
  std::atomic<bool> cancelled_{false};
};

// A batch its handler stopped between chunks (CANCELLED) because its call
// had ended: DEADLINE_EXCEEDED when its deadline ended it.
Status WithDeadlineCause(const grpc::CallbackServerContext* context,
                         const Status& status) {
  if (status.error_code() != StatusCode::CANCELLED ||
      EndedCode(context->deadline()) != StatusCode::DEADLINE_EXCEEDED) {
    return status;
  }
  return Status(StatusCode::DEADLINE_EXCEEDED,
                "deadline passed; " + status.error_message());
}

// The targets (chains) of a parsed batch request.
std::size_t BatchTargets(const v1::SolveBatchRequest& request) {
  return static_cast<std::size_t>(request.target_x_size());
}
std::size_t BatchTargets(const v1::Solve3BatchRequest& request) {
  return static_cast<std::size_t>(request.target_x_size());
}
std::size_t BatchTargets(const v1::SolveJointsBatchRequest& request) {
  return static_cast<std::size_t>(request.chains_size());
}

// The table of message_shapes.h describing a batch request on the wire: its
// first request array has one entry per target (per chain).
template <typename Request>
constexpr const BatchShape* kShapeOf = nullptr;
template <>
constexpr const BatchShape* kShapeOf<v1::SolveBatchRequest> = &kSolveBatchShape;
template <>
constexpr const BatchShape* kShapeOf<v1::Solve3BatchRequest> =
    &kSolve3BatchShape;
template <>
constexpr const BatchShape* kShapeOf<v1::SolveJointsBatchRequest> =
    &kSolveJointsBatchShape;

// A batch whose bytes hold more targets (chains) than its shape's cap under
// `limits`, refused before it is parsed: RESOURCE_EXHAUSTED naming the flag
// that binds and the count, as validation says it (the receive limit is sized
// for the largest method's request, so a smaller method's batch several times
// --max-batch gets this far). Every target takes at least 8 bytes of a packed
// double array, every chain at least the 2 bytes of its record's tag and
// length, so shorter requests are not read. OK when the count is within the
// limit, or cannot be read (the parse then says why).
template <typename Request>
Status CheckBatchSizeOnTheWire(const grpc::ByteBuffer& bytes,
                               const BatchLimits& limits) {
  constexpr const BatchShape& shape = *kShapeOf<Request>;
  constexpr const PerTargetArray& counted = shape.request.arrays.front();
  constexpr bool records = counted.encoding == ArrayEncoding::kRecords;
  constexpr std::size_t kFewestEntryBytes = records ? 2 : sizeof(double);
  const std::size_t max_entries = BindingCapOf(shape, limits).entries;
  if (bytes.Length() <= max_entries * kFewestEntryBytes) return Status::OK;
  const std::optional<std::size_t> targets =
      records ? CountRepeatedMessages(bytes, counted.field_number)
              : CountRepeatedDoubles(bytes, counted.field_number);
  return targets ? CheckBatchSize(*targets, shape, limits) : Status::OK;
}

}  // namespace

// Answers one stream request at a time, in order: read, parse, solve, write,
// read... so a slow reader applies back-pressure instead of queueing answers.
template <typename Request, typename Response>
class StreamReactor final
    : public grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer> {
 public:
  using Handler = Status (*)(const Request&, Response*);

  // A stream opened while draining is refused at once.
  StreamReactor(IkService& service, Method method, Handler handle, bool refuse)
      : tracked_(service.options_.calls),
        service_(service),
        handle_(handle),
        recorder_(service.metrics_, method) {
    if (refuse) {
      Finish(kShuttingDown);
    } else {
      StartRead(&request_bytes_);
    }
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the client half-closed (or the call ended)
      Finish(Status::OK);
      return;
    }
    Status status = ParseRequest(request_bytes_, &request_);
    if (status.ok()) {
      response_.Clear();
      status = handle_(request_, &response_);
    }
    if (status.ok()) status = SerializeAnswer(response_, &response_bytes_);
    if (!status.ok()) {
      Finish(Status(status.error_code(), "request[" + std::to_string(index_) +
                                             "]: " + status.error_message()));
      return;
    }
    service_.answered_.Record(request_, response_);
    StartWrite(&response_bytes_);
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(Status(StatusCode::CANCELLED, "stream closed by the client"));
      return;
    }
    ++index_;
    StartRead(&request_bytes_);
  }

  void OnDone() override { delete this; }

 private:
  void Finish(const Status& status) {
    recorder_.Finish(status.error_code());
    grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>::Finish(status);
  }

  const CallTracker::Scope tracked_;
  IkService& service_;
  const Handler handle_;
  CallRecorder recorder_;
  grpc::ByteBuffer request_bytes_;
  grpc::ByteBuffer response_bytes_;
  Request request_;
  Response response_;
  std::size_t index_ = 0;
};

IkService::IkService(const Options& options, ServiceMetrics& metrics,
                     WorkerPool& pool, AnswerSampler* sampler)
    : options_(options),
      metrics_(metrics),
      pool_(pool),
      answered_(metrics, sampler) {}

template <typename Request, typename Response>
grpc::ServerUnaryReactor* IkService::ServeUnary(
    Method method, Status (*handle)(const Request&, Response*),
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes,
    grpc::ByteBuffer* response_bytes) {
  if (!request_bytes->Valid() && !draining()) {
    return new NoRequestReactor(metrics_, method, context, options_.calls);
  }
  CallRecorder recorder(metrics_, method);
  grpc::ServerUnaryReactor* reactor = new TrackedUnaryReactor(options_.calls);
  if (CancelledBeforeRequest(context, request_bytes)) {
    recorder.Finish(kCancelledEarly.error_code());
    reactor->Finish(kCancelledEarly);
    return reactor;
  }
  Request request;
  Response response;
  Status status = draining() ? kShuttingDown : EndedBeforeComputed(context);
  if (status.ok()) status = ParseRequest(*request_bytes, &request);
  if (status.ok()) status = handle(request, &response);
  if (status.ok()) status = SerializeAnswer(response, response_bytes);
  if (status.ok()) answered_.Record(request, response);
  recorder.Finish(status.error_code());
  reactor->Finish(status);
  return reactor;
}

template <typename Request, typename Response>
grpc::ServerUnaryReactor* IkService::ServeBatch(
    Method method,
    Status (*handle)(const Request&, const BatchLimits&,
                     const std::function<bool()>&, Response*, OutcomeCounts*),
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes,
    grpc::ByteBuffer* response_bytes) {
  if (!request_bytes->Valid() && !draining()) {
    return new NoRequestReactor(metrics_, method, context, options_.calls);
  }
  auto recorder = std::make_shared<CallRecorder>(metrics_, method);
  grpc::ServerUnaryReactor* reactor = new TrackedUnaryReactor(options_.calls);
  if (CancelledBeforeRequest(context, request_bytes)) {
    recorder->Finish(kCancelledEarly.error_code());
    reactor->Finish(kCancelledEarly);
    return reactor;
  }
  if (draining()) {
    recorder->Finish(kShuttingDown.error_code());
    reactor->Finish(kShuttingDown);
    return reactor;
  }
  // The messages live until the (possibly pooled) run has finished the call.
  struct Messages {
    Request request;
    Response response;
  };
  auto messages = std::make_shared<Messages>();
  Status parsed = EndedBeforeComputed(context);
  if (parsed.ok()) {
    parsed =
        CheckBatchSizeOnTheWire<Request>(*request_bytes, options_.batch_limits);
  }
  if (parsed.ok()) parsed = ParseRequest(*request_bytes, &messages->request);
  if (!parsed.ok()) {
    recorder->Finish(parsed.error_code());
    reactor->Finish(parsed);
    return reactor;
  }
  // Runs the batch and finishes the call; `context` stays valid until Finish.
  auto run = [this, handle, context, messages, response_bytes, reactor,
              recorder] {
    const Request& request = messages->request;
    Response& response = messages->response;
    OutcomeCounts counts{};
    Status status = EndedBeforeComputed(context);
    if (status.ok()) {
      status = handle(
          request, options_.batch_limits,
          [context] { return context->IsCancelled(); }, &response, &counts);
      if (status.error_code() == StatusCode::CANCELLED) {
        status = WithDeadlineCause(context, status);
        metrics_.RecordBatchStopped(status.error_code());
      }
    }
    if (status.ok()) status = SerializeAnswer(response, response_bytes);
    if (status.ok()) answered_.RecordBatch(request, response, counts);
    recorder->Finish(status.error_code());
    reactor->Finish(status);
  };
  const std::size_t targets = BatchTargets(messages->request);
  if (targets <= kInlineBatchLimit ||
      targets >
          BindingCapOf(*kShapeOf<Request>, options_.batch_limits).entries) {
    run();
  } else if (!pool_.TrySubmit(run)) {
    const Status busy(StatusCode::RESOURCE_EXHAUSTED,
                      "server busy: the batch queue is full, retry later");
    recorder->Finish(busy.error_code());
    reactor->Finish(busy);
  }
  return reactor;
}

grpc::ServerUnaryReactor* IkService::Solve(grpc::CallbackServerContext* context,
                                           const grpc::ByteBuffer* request,
                                           grpc::ByteBuffer* response) {
  return ServeUnary(Method::kSolve, &HandleSolve, context, request, response);
}

grpc::ServerUnaryReactor* IkService::SolveBatch(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request,
    grpc::ByteBuffer* response) {
  return ServeBatch(Method::kSolveBatch, &HandleSolveBatch, context, request,
                    response);
}

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>*
IkService::SolveStream(grpc::CallbackServerContext* /*context*/) {
  return new StreamReactor<v1::SolveRequest, v1::SolveResponse>(
      *this, Method::kSolveStream, &HandleSolve, draining());
}

grpc::ServerUnaryReactor* IkService::Solve3(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request,
    grpc::ByteBuffer* response) {
  return ServeUnary(Method::kSolve3, &HandleSolve3, context, request, response);
}

grpc::ServerUnaryReactor* IkService::Solve3Batch(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request,
    grpc::ByteBuffer* response) {
  return ServeBatch(Method::kSolve3Batch, &HandleSolve3Batch, context, request,
                    response);
}

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>*
IkService::Solve3Stream(grpc::CallbackServerContext* /*context*/) {
  return new StreamReactor<v1::Solve3Request, v1::Solve3Response>(
      *this, Method::kSolve3Stream, &HandleSolve3, draining());
}

grpc::ServerUnaryReactor* IkService::SolveJoints(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request,
    grpc::ByteBuffer* response) {
  return ServeUnary(Method::kSolveJoints, &HandleSolveJoints, context, request,
                    response);
}

grpc::ServerUnaryReactor* IkService::SolveJointsBatch(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request,
    grpc::ByteBuffer* response) {
  return ServeBatch(Method::kSolveJointsBatch, &HandleSolveJointsBatch, context,
                    request, response);
}

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>*
IkService::SolveJointsStream(grpc::CallbackServerContext* /*context*/) {
  return new StreamReactor<v1::SolveJointsRequest, v1::SolveJointsResponse>(
      *this, Method::kSolveJointsStream, &HandleSolveJoints, draining());
}

}  // namespace ik::server
