#include "client/load.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <thread>
#include <vector>

#include "ik/v1/ik.grpc.pb.h"

namespace ik::client {
namespace {

using Clock = std::chrono::steady_clock;

// Targets repeat after this many; offsets between threads are prime.
constexpr std::uint64_t kTargetCycle = std::uint64_t{1} << 20;
constexpr std::uint64_t kThreadTargetOffset = 7919;

// State shared by the load threads.
struct SharedRun {
  Clock::time_point end;
  std::int64_t max_calls = 0;
  std::atomic<std::int64_t> started{0};

  // True when another call may start now.
  bool Acquire() {
    if (Clock::now() >= end) return false;
    if (max_calls > 0 && started.fetch_add(1) >= max_calls) return false;
    return true;
  }
};

// What one thread measured.
struct ThreadStats {
  std::vector<std::uint32_t> latencies_us;
  std::int64_t calls = 0;
  std::int64_t targets = 0;
  std::map<std::string, std::int64_t> errors;
  std::int64_t error_count = 0;

  void Success(Clock::duration latency, std::int64_t answered) {
    const auto us =
        std::chrono::duration_cast<std::chrono::microseconds>(latency).count();
    latencies_us.push_back(static_cast<std::uint32_t>(
        std::clamp<std::int64_t>(us, 0, UINT32_MAX)));
    ++calls;
    targets += answered;
  }
  void Error(const std::string& code, bool is_call) {
    ++errors[code];
    ++error_count;
    if (is_call) ++calls;
  }
};

// Fills `request` for target `index`.
void FillSolveRequest(const LimbOptions& limb, std::uint64_t index,
                      ik::v1::SolveRequest* request) {
  FillLimb(limb, request->mutable_limb());
  request->set_bend(limb.bend);
  request->set_tolerance(limb.tolerance);
  const Point2 target = LoadTarget(limb, index);
  request->mutable_target()->set_x(target.x);
  request->mutable_target()->set_y(target.y);
}

void RunUnaryThread(ik::v1::IkService::Stub& stub,
                    const ConnectionOptions& connection,
                    const LoadCommandOptions& options, int thread,
                    SharedRun& run, ThreadStats& stats) {
  std::uint64_t next_target =
      static_cast<std::uint64_t>(thread) * kThreadTargetOffset;
  ik::v1::SolveRequest solve;
  ik::v1::SolveResponse solve_response;
  ik::v1::SolveBatchRequest batch;
  ik::v1::SolveBatchResponse batch_response;
  if (options.rpc == LoadRpc::kBatch) {
    FillLimb(options.limb, batch.mutable_limb());
    batch.set_bend(options.limb.bend);
    batch.set_tolerance(options.limb.tolerance);
    batch.mutable_answer_fields()->Add(options.answer_fields.begin(),
                                       options.answer_fields.end());
  }
  while (run.Acquire()) {
    std::int64_t targets = 1;
    if (options.rpc == LoadRpc::kBatch) {
      batch.clear_target_x();
      batch.clear_target_y();
      for (int i = 0; i < options.batch_size; ++i) {
        const Point2 target = LoadTarget(options.limb, next_target++);
        batch.add_target_x(target.x);
        batch.add_target_y(target.y);
      }
      targets = options.batch_size;
    } else {
      FillSolveRequest(options.limb, next_target++, &solve);
    }
    grpc::ClientContext context;
    SetDeadline(connection, &context);
    const Clock::time_point start = Clock::now();
    const grpc::Status status =
        options.rpc == LoadRpc::kBatch
            ? stub.SolveBatch(&context, batch, &batch_response)
            : stub.Solve(&context, solve, &solve_response);
    const Clock::duration latency = Clock::now() - start;
    if (status.ok()) {
      stats.Success(latency, targets);
    } else {
      stats.Error(StatusCodeName(status.error_code()), true);
    }
  }
}

void RunStreamThread(ik::v1::IkService::Stub& stub,
                     const ConnectionOptions& connection,
                     const LoadCommandOptions& options, int thread,
                     SharedRun& run, ThreadStats& stats) {
  using Stream =
      grpc::ClientReaderWriter<ik::v1::SolveRequest, ik::v1::SolveResponse>;
  std::uint64_t next_target =
      static_cast<std::uint64_t>(thread) * kThreadTargetOffset;
  std::unique_ptr<grpc::ClientContext> context;
  std::unique_ptr<Stream> stream;
  ik::v1::SolveRequest request;
  ik::v1::SolveResponse response;
  const auto timeout = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(connection.timeout_seconds));
  while (run.Acquire()) {
    if (stream == nullptr) {
      // One deadline for the whole stream: the end of the run plus a call's
      // timeout.
      context = std::make_unique<grpc::ClientContext>();
      const Clock::duration left = run.end - Clock::now() + timeout;
      context->set_deadline(
          std::chrono::system_clock::now() +
          std::chrono::duration_cast<std::chrono::system_clock::duration>(
              left));
      stream = stub.SolveStream(context.get());
    }
    FillSolveRequest(options.limb, next_target++, &request);
    const Clock::time_point start = Clock::now();
    const bool ok = stream->Write(request) && stream->Read(&response);
    const Clock::duration latency = Clock::now() - start;
    if (ok) {
      stats.Success(latency, 1);
      continue;
    }
    const grpc::Status status = stream->Finish();
    stats.Error(status.ok() ? "UNKNOWN" : StatusCodeName(status.error_code()),
                true);
    stream.reset();
    context.reset();
  }
  if (stream != nullptr) {
    stream->WritesDone();
    const grpc::Status status = stream->Finish();
    if (!status.ok()) stats.Error(StatusCodeName(status.error_code()), false);
  }
}

// The nearest-rank percentile `q` in (0, 1] of sorted `values`.
std::int64_t Percentile(const std::vector<std::uint32_t>& sorted, double q) {
  if (sorted.empty()) return 0;
  const auto rank = static_cast<std::size_t>(
      std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

}  // namespace

absl::StatusOr<LoadRpc> ParseLoadRpc(std::string_view flag,
                                     std::string_view text) {
  if (text == "solve") return LoadRpc::kSolve;
  if (text == "batch") return LoadRpc::kBatch;
  if (text == "stream") return LoadRpc::kStream;
  return absl::InvalidArgumentError(std::string(flag) +
                                    ": expected solve, batch or stream, got '" +
                                    std::string(text) + "'");
}

std::string LoadRpcName(LoadRpc rpc) {
  switch (rpc) {
    case LoadRpc::kSolve:
      return "solve";
    case LoadRpc::kBatch:
      return "batch";
    case LoadRpc::kStream:
      return "stream";
  }
  return "?";
}

Point2 LoadTarget(const LimbOptions& limb, std::uint64_t index) {
  // An R2 low-discrepancy sequence over (radius fraction, angle fraction).
  constexpr double kG1 = 0.7548776662466927;
  constexpr double kG2 = 0.5698402909980532;
  const auto i = static_cast<double>(index % kTargetCycle);
  double radius_fraction = std::fmod(0.5 + kG1 * i, 1.0);
  double angle_fraction = std::fmod(0.5 + kG2 * i, 1.0);
  const double radius =
      1.25 * (limb.upper_length + limb.lower_length) * radius_fraction;
  const double angle = 2.0 * std::numbers::pi * angle_fraction;
  return {limb.root.x + radius * std::cos(angle),
          limb.root.y + radius * std::sin(angle)};
}

LoadReport RunLoad(const ConnectionOptions& connection,
                   const LoadCommandOptions& options) {
  const int threads = std::clamp<int>(options.concurrency, 1,
                                      static_cast<int>(kMaxLoadConcurrency));
  const auto stub = ik::v1::IkService::NewStub(MakeChannel(connection));
  SharedRun run;
  run.max_calls = options.max_calls;
  std::vector<ThreadStats> stats(static_cast<std::size_t>(threads));
  const Clock::time_point start = Clock::now();
  run.end = start + std::min(options.duration, kMaxLoadDuration);
  {
    std::vector<std::jthread> workers;
    workers.reserve(static_cast<std::size_t>(threads));
    for (int t = 0; t < threads; ++t) {
      workers.emplace_back([&, t] {
        ThreadStats& mine = stats[static_cast<std::size_t>(t)];
        if (options.rpc == LoadRpc::kStream) {
          RunStreamThread(*stub, connection, options, t, run, mine);
        } else {
          RunUnaryThread(*stub, connection, options, t, run, mine);
        }
      });
    }
  }
  const Clock::time_point stop = Clock::now();

  LoadReport report;
  report.rpc = options.rpc;
  report.concurrency = threads;
  report.elapsed_seconds = std::chrono::duration<double>(stop - start).count();
  std::vector<std::uint32_t> latencies;
  for (const ThreadStats& s : stats) {
    latencies.insert(latencies.end(), s.latencies_us.begin(),
                     s.latencies_us.end());
    report.calls += s.calls;
    report.targets += s.targets;
    report.error_count += s.error_count;
    for (const auto& [code, count] : s.errors) report.errors[code] += count;
  }
  report.ok_calls = static_cast<std::int64_t>(latencies.size());
  std::sort(latencies.begin(), latencies.end());
  report.p50_us = Percentile(latencies, 0.50);
  report.p90_us = Percentile(latencies, 0.90);
  report.p99_us = Percentile(latencies, 0.99);
  report.p999_us = Percentile(latencies, 0.999);
  report.max_us = latencies.empty() ? 0 : latencies.back();
  return report;
}

std::string FormatLoadReport(const LoadReport& report) {
  const double seconds =
      report.elapsed_seconds > 0 ? report.elapsed_seconds : 1e-9;
  std::string out;
  out += "rpc:          " + LoadRpcName(report.rpc) + "\n";
  out += "concurrency:  " + std::to_string(report.concurrency) + "\n";
  out += "elapsed_s:    " + Fixed(report.elapsed_seconds, 3) + "\n";
  out += "calls:        " + std::to_string(report.calls) + " (ok " +
         std::to_string(report.ok_calls) + ")\n";
  out +=
      "calls/s:      " + Fixed(static_cast<double>(report.calls) / seconds, 1) +
      "\n";
  out += "targets:      " + std::to_string(report.targets) + "\n";
  out += "targets/s:    " +
         Fixed(static_cast<double>(report.targets) / seconds, 1) + "\n";
  out += "latency_us:   p50=" + std::to_string(report.p50_us) +
         " p90=" + std::to_string(report.p90_us) +
         " p99=" + std::to_string(report.p99_us) +
         " p99.9=" + std::to_string(report.p999_us) +
         " max=" + std::to_string(report.max_us) + " (successful calls)\n";
  out += "errors:       " + std::to_string(report.error_count);
  if (!report.errors.empty()) {
    out += " (";
    bool first = true;
    for (const auto& [code, count] : report.errors) {
      if (!first) out += ", ";
      first = false;
      out += code + "=" + std::to_string(count);
    }
    out += ")";
  }
  out += "\n";
  return out;
}

CommandResult RunLoadCommand(const ConnectionOptions& connection,
                             const LoadCommandOptions& options,
                             std::ostream& out) {
  const LoadReport report = RunLoad(connection, options);
  out << FormatLoadReport(report);
  out.flush();
  if (report.error_count > 0) {
    return CommandResult::Failure(
        "load: " + std::to_string(report.error_count) +
        " errors (see the errors line)");
  }
  if (!out) return CommandResult::Failure("writing the report failed");
  return CommandResult::Ok();
}

}  // namespace ik::client
