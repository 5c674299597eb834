// ik.v1.IkService on the callback API.
#include "server/ik_service.h"

#include <chrono>
#include <memory>
#include <string>

#include "server/shadow_verifier.h"
#include "server/solve3_handlers.h"
#include "server/solve_handlers.h"
#include "server/wire_codec.h"

namespace ik::server {
namespace {

using grpc::Status;
using grpc::StatusCode;

bool DeadlinePassed(const grpc::CallbackServerContext* context) {
  return context->deadline() < std::chrono::system_clock::now();
}

const Status kDeadlineExceeded(StatusCode::DEADLINE_EXCEEDED,
                               "deadline passed before the call was computed");
const Status kShuttingDown(StatusCode::UNAVAILABLE,
                           "ikd is shutting down; retry on another replica");

// Answers one SolveStream request at a time, in order: read, solve, write,
// read... so a slow reader applies back-pressure instead of queueing answers.
class SolveStreamReactor final
    : public grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer> {
 public:
  // A stream opened while draining is refused at once.
  SolveStreamReactor(ServiceMetrics& metrics, ShadowVerifier* verifier,
                     bool refuse)
      : metrics_(metrics),
        verifier_(verifier),
        recorder_(metrics, Method::kSolveStream) {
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
      status = HandleSolve(request_, &response_);
    }
    if (status.ok()) status = SerializeAnswer(response_, &response_bytes_);
    if (!status.ok()) {
      Finish(Status(status.error_code(), "request[" + std::to_string(index_) +
                                             "]: " + status.error_message()));
      return;
    }
    metrics_.RecordSolves(static_cast<Outcome>(response_.outcome()));
    if (verifier_ != nullptr) verifier_->MaybeVerify(request_, response_);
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

  void Finish(const Status& status) {
    recorder_.Finish(status.error_code());
    grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>::Finish(status);
  }

 private:
  ServiceMetrics& metrics_;
  ShadowVerifier* verifier_;
  CallRecorder recorder_;
  grpc::ByteBuffer request_bytes_;
  grpc::ByteBuffer response_bytes_;
  v1::SolveRequest request_;
  v1::SolveResponse response_;
  std::size_t index_ = 0;
};

// Solve3Stream's reactor: SolveStreamReactor's read, solve, write loop for
// the spatial limb.
class Solve3StreamReactor final
    : public grpc::ServerBidiReactor<v1::Solve3Request, v1::Solve3Response> {
 public:
  Solve3StreamReactor(ServiceMetrics& metrics, bool refuse)
      : metrics_(metrics), recorder_(metrics, Method::kSolve3Stream) {
    if (refuse) {
      Finish(kShuttingDown);
    } else {
      StartRead(&request_);
    }
  }

  void OnReadDone(bool ok) override {
    if (!ok) {
      Finish(Status::OK);
      return;
    }
    response_.Clear();
    const Status status = HandleSolve3(request_, &response_);
    if (!status.ok()) {
      Finish(Status(status.error_code(), "request[" + std::to_string(index_) +
                                             "]: " + status.error_message()));
      return;
    }
    metrics_.RecordSolves(static_cast<Outcome>(response_.outcome()));
    StartWrite(&response_);
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(Status(StatusCode::CANCELLED, "stream closed by the client"));
      return;
    }
    ++index_;
    StartRead(&request_);
  }

  void OnDone() override { delete this; }

  void Finish(const Status& status) {
    recorder_.Finish(status.error_code());
    grpc::ServerBidiReactor<v1::Solve3Request, v1::Solve3Response>::Finish(
        status);
  }

 private:
  ServiceMetrics& metrics_;
  CallRecorder recorder_;
  v1::Solve3Request request_;
  v1::Solve3Response response_;
  std::size_t index_ = 0;
};

}  // namespace

IkService::IkService(const Options& options, ServiceMetrics& metrics,
                     WorkerPool& pool, ShadowVerifier* verifier)
    : options_(options), metrics_(metrics), pool_(pool), verifier_(verifier) {}

grpc::ServerUnaryReactor* IkService::Solve(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes,
    grpc::ByteBuffer* response_bytes) {
  CallRecorder recorder(metrics_, Method::kSolve);
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  v1::SolveRequest request;
  v1::SolveResponse response;
  Status status = draining() ? kShuttingDown
                  : DeadlinePassed(context)
                      ? kDeadlineExceeded
                      : ParseRequest(*request_bytes, &request);
  if (status.ok()) status = HandleSolve(request, &response);
  if (status.ok()) status = SerializeAnswer(response, response_bytes);
  if (status.ok()) {
    metrics_.RecordSolves(static_cast<Outcome>(response.outcome()));
    if (verifier_ != nullptr) verifier_->MaybeVerify(request, response);
  }
  recorder.Finish(status.error_code());
  reactor->Finish(status);
  return reactor;
}

grpc::ServerUnaryReactor* IkService::SolveBatch(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes,
    grpc::ByteBuffer* response_bytes) {
  auto recorder = std::make_shared<CallRecorder>(metrics_, Method::kSolveBatch);
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  if (draining()) {
    recorder->Finish(kShuttingDown.error_code());
    reactor->Finish(kShuttingDown);
    return reactor;
  }
  // The messages live until the (possibly pooled) run has finished the call.
  struct Messages {
    v1::SolveBatchRequest request;
    v1::SolveBatchResponse response;
  };
  auto messages = std::make_shared<Messages>();
  if (Status parsed = ParseRequest(*request_bytes, &messages->request);
      !parsed.ok()) {
    recorder->Finish(parsed.error_code());
    reactor->Finish(parsed);
    return reactor;
  }
  // Runs the batch and finishes the call; `context` stays valid until Finish.
  auto run = [this, context, messages, response_bytes, reactor, recorder] {
    const v1::SolveBatchRequest& request = messages->request;
    v1::SolveBatchResponse& response = messages->response;
    OutcomeCounts counts{};
    Status status = DeadlinePassed(context)
                        ? kDeadlineExceeded
                        : HandleSolveBatch(
                              request, options_.max_batch,
                              [context] { return context->IsCancelled(); },
                              &response, &counts);
    if (status.ok()) status = SerializeAnswer(response, response_bytes);
    if (status.ok()) {
      metrics_.RecordSolves(counts);
      metrics_.RecordBatchSize(
          static_cast<std::size_t>(request.target_x_size()));
      if (verifier_ != nullptr) verifier_->MaybeVerifyBatch(request, response);
    }
    recorder->Finish(status.error_code());
    reactor->Finish(status);
  };
  const auto targets =
      static_cast<std::size_t>(messages->request.target_x_size());
  if (targets <= kInlineBatchLimit || targets > options_.max_batch) {
    run();
  } else if (!pool_.TrySubmit(run)) {
    const Status busy(StatusCode::RESOURCE_EXHAUSTED,
                      "server busy: the batch queue is full, retry later");
    recorder->Finish(busy.error_code());
    reactor->Finish(busy);
  }
  return reactor;
}

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>*
IkService::SolveStream(grpc::CallbackServerContext* context) {
  return new SolveStreamReactor(metrics_, verifier_, draining());
}

grpc::ServerUnaryReactor* IkService::Solve3(
    grpc::CallbackServerContext* context, const v1::Solve3Request* request,
    v1::Solve3Response* response) {
  CallRecorder recorder(metrics_, Method::kSolve3);
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  Status status = draining()                ? kShuttingDown
                  : DeadlinePassed(context) ? kDeadlineExceeded
                                            : HandleSolve3(*request, response);
  if (status.ok()) {
    metrics_.RecordSolves(static_cast<Outcome>(response->outcome()));
  }
  recorder.Finish(status.error_code());
  reactor->Finish(status);
  return reactor;
}

grpc::ServerUnaryReactor* IkService::Solve3Batch(
    grpc::CallbackServerContext* context, const v1::Solve3BatchRequest* request,
    v1::Solve3BatchResponse* response) {
  auto recorder =
      std::make_shared<CallRecorder>(metrics_, Method::kSolve3Batch);
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  auto run = [this, context, request, response, reactor, recorder] {
    OutcomeCounts counts{};
    const Status status =
        DeadlinePassed(context)
            ? kDeadlineExceeded
            : HandleSolve3Batch(
                  *request, options_.max_batch,
                  [context] { return context->IsCancelled(); }, response,
                  &counts);
    if (status.ok()) {
      metrics_.RecordSolves(counts);
      metrics_.RecordBatchSize(
          static_cast<std::size_t>(request->target_x_size()));
    }
    recorder->Finish(status.error_code());
    reactor->Finish(status);
  };
  const auto targets = static_cast<std::size_t>(request->target_x_size());
  if (draining()) {
    recorder->Finish(kShuttingDown.error_code());
    reactor->Finish(kShuttingDown);
  } else if (targets <= kInlineBatchLimit || targets > options_.max_batch) {
    run();
  } else if (!pool_.TrySubmit(run)) {
    const Status busy(StatusCode::RESOURCE_EXHAUSTED,
                      "server busy: the batch queue is full, retry later");
    recorder->Finish(busy.error_code());
    reactor->Finish(busy);
  }
  return reactor;
}

grpc::ServerBidiReactor<v1::Solve3Request, v1::Solve3Response>*
IkService::Solve3Stream(grpc::CallbackServerContext* context) {
  return new Solve3StreamReactor(metrics_, draining());
}

}  // namespace ik::server
