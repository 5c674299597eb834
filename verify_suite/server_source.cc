// Answers from a live ikd: Solve, SolveBatch, SolveStream, Solve3,
// Solve3Stream, SolveJoints and SolveJointsBatch over gRPC.
#include "verify_suite/server_source.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "ik/v1/ik.grpc.pb.h"
#include "verify/text.h"
#include "verify_suite/batch_grouping.h"
#include "verify_suite/proto_convert.h"

namespace ik::verify {
namespace {

std::string StatusText(const grpc::Status& status) {
  return text::Cat("rpc failed: ", static_cast<int>(status.error_code()), " ",
                   status.error_message());
}

class Server : public AnswerSource {
 public:
  Server(const ServerConnection& connection,
         std::shared_ptr<grpc::Channel> channel)
      : connection_(connection),
        channel_(std::move(channel)),
        stub_(v1::IkService::NewStub(channel_)) {}

  std::string Describe() const override {
    return "server " + connection_.address;
  }

  absl::Status Answer(std::vector<CaseResult>& results,
                      const ProgressFn& progress) override {
    std::vector<std::size_t> planar, spatial, joints;
    for (std::size_t i = 0; i < results.size(); ++i) {
      (results[i].case_joints ? joints
       : results[i].case_3d   ? spatial
                              : planar)
          .push_back(i);
    }
    MarkBatchSkipped(results);
    std::vector<PathResult> solve(results.size()), batch(results.size()),
        stream(results.size());
    std::vector<bool> in_batch(results.size(), false);
    // Paths the server does not implement (an ikd without SolveJoints).
    std::vector<bool> unimplemented(results.size(), false);
    AnswerUnary(results, planar, solve, unimplemented, progress);
    AnswerBatch(results, batch, in_batch, progress);
    AnswerStream(results, planar, stream, progress);
    AnswerUnary(results, spatial, solve, unimplemented, progress);
    AnswerStream(results, spatial, stream, progress);
    AnswerUnary(results, joints, solve, unimplemented, progress);
    std::vector<bool> batch_unimplemented(results.size(), false);
    AnswerJointsBatch(results, joints, batch, batch_unimplemented, progress);
    for (std::size_t i = 0; i < results.size(); ++i) {
      CaseResult& r = results[i];
      if (!r.case_joints) {
        r.paths.push_back(std::move(solve[i]));
        if (in_batch[i]) r.paths.push_back(std::move(batch[i]));
        r.paths.push_back(std::move(stream[i]));
        continue;
      }
      for (auto [answer, skip] :
           {std::pair{&solve[i], unimplemented[i]},
            std::pair{&batch[i], batch_unimplemented[i]}}) {
        if (skip) {
          r.skipped.push_back(answer->path);
        } else {
          r.paths.push_back(std::move(*answer));
        }
      }
    }
    return absl::OkStatus();
  }

 private:
  std::chrono::system_clock::time_point Deadline() const {
    return std::chrono::system_clock::now() + connection_.rpc_deadline;
  }

  // Solve (planar), Solve3 (spatial) or SolveJoints (joint frames) for
  // results[indices[k]], into out[indices[k]]; all indices of one kind. An
  // UNIMPLEMENTED answer sets unimplemented[indices[k]].
  void AnswerUnary(const std::vector<CaseResult>& results,
                   const std::vector<std::size_t>& indices,
                   std::vector<PathResult>& out,
                   std::vector<bool>& unimplemented,
                   const ProgressFn& progress) {
    if (indices.empty()) return;
    const bool joints = results[indices[0]].case_joints.has_value();
    const bool spatial = results[indices[0]].case_3d.has_value();
    const std::string_view stage = PathName(joints    ? Path::kSolveJoints
                                            : spatial ? Path::kSolve3
                                                      : Path::kSolve);
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::mutex progress_mutex;
    const auto work = [&] {
      for (std::size_t k = next++; k < indices.size(); k = next++) {
        const std::size_t i = indices[k];
        grpc::ClientContext context;
        context.set_deadline(Deadline());
        PathResult& r = out[i];
        grpc::Status status;
        if (joints) {
          r.path = Path::kSolveJoints;
          v1::SolveJointsResponse response;
          status = stub_->SolveJoints(
              &context, ToSolveJointsRequest(*results[i].case_joints),
              &response);
          if (status.ok()) r.claim_joints = JointsClaimFromResponse(response);
        } else if (spatial) {
          r.path = Path::kSolve3;
          v1::Solve3Response response;
          status = stub_->Solve3(&context, ToSolve3Request(*results[i].case_3d),
                                 &response);
          if (status.ok()) r.claim_3d = Claim3FromResponse(response);
        } else {
          r.path = Path::kSolve;
          v1::SolveResponse response;
          status = stub_->Solve(&context, ToSolveRequest(results[i].named.c),
                                &response);
          if (status.ok()) r.claim = ClaimFromResponse(response);
        }
        if (status.ok()) {
          r.answered = true;
        } else {
          r.error = StatusText(status);
          unimplemented[i] =
              status.error_code() == grpc::StatusCode::UNIMPLEMENTED;
        }
        const std::size_t d = ++done;
        if (progress && d % kProgressEveryCases == 0) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress(stage, d, indices.size());
        }
      }
    };
    std::vector<std::thread> threads;
    for (int t = 1; t < std::max(1, connection_.solve_threads); ++t) {
      threads.emplace_back(work);
    }
    work();
    for (std::thread& t : threads) t.join();
  }

  void AnswerBatch(const std::vector<CaseResult>& results,
                   std::vector<PathResult>& out, std::vector<bool>& in_batch,
                   const ProgressFn& progress) {
    std::size_t done = 0;
    const std::size_t chunk = std::max<std::size_t>(1, connection_.batch_size);
    for (const auto& [key, indices] : GroupForBatch(results)) {
      for (std::size_t begin = 0; begin < indices.size(); begin += chunk) {
        const std::size_t end = std::min(indices.size(), begin + chunk);
        std::vector<Vec2> targets;
        for (std::size_t k = begin; k < end; ++k) {
          targets.push_back(results[indices[k]].named.c.target);
        }
        const Case& first = results[indices[begin]].named.c;
        grpc::ClientContext context;
        context.set_deadline(Deadline());
        v1::SolveBatchResponse response;
        const grpc::Status status = stub_->SolveBatch(
            &context,
            ToBatchRequest(first.limb, first.bend, first.tolerance, targets),
            &response);
        for (std::size_t k = begin; k < end; ++k) {
          PathResult& r = out[indices[k]];
          in_batch[indices[k]] = true;
          r.path = Path::kBatch;
          if (!status.ok()) {
            r.error = StatusText(status);
            continue;
          }
          std::optional<Claim> claim = ClaimFromBatch(response, k - begin);
          if (!claim) {
            r.error = "SolveBatch answered fewer entries than targets";
            continue;
          }
          r.answered = true;
          r.claim = *claim;
        }
        done += end - begin;
        if (progress) progress("SolveBatch", done, results.size());
      }
    }
  }

  // SolveJointsBatch for results[indices[k]] in chunks of batch_size, into
  // out[indices[k]]; an UNIMPLEMENTED answer sets unimplemented[...].
  void AnswerJointsBatch(const std::vector<CaseResult>& results,
                         const std::vector<std::size_t>& indices,
                         std::vector<PathResult>& out,
                         std::vector<bool>& unimplemented,
                         const ProgressFn& progress) {
    const std::size_t chunk = std::max<std::size_t>(1, connection_.batch_size);
    for (std::size_t begin = 0; begin < indices.size(); begin += chunk) {
      const std::size_t end = std::min(indices.size(), begin + chunk);
      v1::SolveJointsBatchRequest request;
      for (std::size_t k = begin; k < end; ++k) {
        *request.add_chains() =
            ToSolveJointsRequest(*results[indices[k]].case_joints);
      }
      grpc::ClientContext context;
      context.set_deadline(Deadline());
      v1::SolveJointsBatchResponse response;
      const grpc::Status status =
          stub_->SolveJointsBatch(&context, request, &response);
      for (std::size_t k = begin; k < end; ++k) {
        PathResult& r = out[indices[k]];
        r.path = Path::kJointsBatch;
        if (!status.ok()) {
          r.error = StatusText(status);
          unimplemented[indices[k]] =
              status.error_code() == grpc::StatusCode::UNIMPLEMENTED;
          continue;
        }
        const int entry = static_cast<int>(k - begin);
        if (entry >= response.chains_size()) {
          r.error = "SolveJointsBatch answered fewer chains than asked";
          continue;
        }
        r.answered = true;
        r.claim_joints = JointsClaimFromResponse(response.chains(entry));
      }
      if (progress) progress("SolveJointsBatch", end, indices.size());
    }
  }

  // One SolveStream (planar) or Solve3Stream (spatial) call for all of
  // `indices`, answered in order.
  void AnswerStream(const std::vector<CaseResult>& results,
                    const std::vector<std::size_t>& indices,
                    std::vector<PathResult>& out, const ProgressFn& progress) {
    if (indices.empty()) return;
    if (results[indices[0]].case_3d) {
      RunStream<v1::Solve3Request, v1::Solve3Response>(
          Path::kStream3,
          [&](grpc::ClientContext* context) {
            return stub_->Solve3Stream(context);
          },
          [&](std::size_t i) { return ToSolve3Request(*results[i].case_3d); },
          [](const v1::Solve3Response& response, PathResult& r) {
            r.claim_3d = Claim3FromResponse(response);
          },
          indices, out, progress);
    } else {
      RunStream<v1::SolveRequest, v1::SolveResponse>(
          Path::kStream,
          [&](grpc::ClientContext* context) {
            return stub_->SolveStream(context);
          },
          [&](std::size_t i) { return ToSolveRequest(results[i].named.c); },
          [](const v1::SolveResponse& response, PathResult& r) {
            r.claim = ClaimFromResponse(response);
          },
          indices, out, progress);
    }
  }

  template <typename Request, typename Response, typename Open,
            typename MakeRequest, typename TakeResponse>
  void RunStream(Path path, const Open& open, const MakeRequest& make_request,
                 const TakeResponse& take_response,
                 const std::vector<std::size_t>& indices,
                 std::vector<PathResult>& out, const ProgressFn& progress) {
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    auto stream = open(&context);
    // Writing and reading at once keeps the pipe full without unbounded
    // buffering on either side.
    std::thread writer([&] {
      for (std::size_t i : indices) {
        if (!stream->Write(make_request(i))) break;
      }
      stream->WritesDone();
    });
    std::size_t k = 0;
    Response response;
    for (; k < indices.size() && stream->Read(&response); ++k) {
      PathResult& r = out[indices[k]];
      r.path = path;
      r.answered = true;
      take_response(response, r);
      if (progress && k % kProgressEveryCases == 0) {
        progress(PathName(path), k, indices.size());
      }
    }
    // Drain anything unexpected so Finish() can complete.
    while (stream->Read(&response)) {
    }
    writer.join();
    const grpc::Status status = stream->Finish();
    for (; k < indices.size(); ++k) {
      PathResult& r = out[indices[k]];
      r.path = path;
      r.error = status.ok()
                    ? text::Cat(PathName(path), " ended before answering")
                    : StatusText(status);
    }
  }

  ServerConnection connection_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::IkService::Stub> stub_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<AnswerSource>> ConnectToServer(
    const ServerConnection& connection) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  auto channel = grpc::CreateCustomChannel(
      connection.address, grpc::InsecureChannelCredentials(), args);
  if (!channel->WaitForConnected(std::chrono::system_clock::now() +
                                 connection.connect_timeout)) {
    return absl::UnavailableError(
        text::Cat("cannot connect to ", connection.address, " within ",
                  static_cast<long>(connection.connect_timeout.count()), " s"));
  }
  return std::unique_ptr<AnswerSource>(
      std::make_unique<Server>(connection, std::move(channel)));
}

}  // namespace ik::verify
