// ik-verify: checks the analytic IK, in process or on a live server, against
// the independent Ceres verifier, case by case.
//
//   ik-verify --in-process --random 100000 --seed 7
//   ik-verify --server 127.0.0.1:50051 --json run.json --svg run.svg
//   ik-verify --server 127.0.0.1:50051 --cases failures.jsonl --no-catalogue
//
// By default every run checks the planar catalogue, ReachShapingCatalogue()
// (joint limits, stretch, soften) and Catalogue3() (3D limbs with a pole);
// --random N adds N - 2 * (N / 4) planar cases, N / 4 with
// limits/stretch/soften and N / 4 in 3D (--mix planar: all N planar).
// Verification runs on every hardware thread (--threads). Planar cases go
// through Solve, SolveBatch (only those it can carry: no limits/stretch/soften,
// reference direction +x; the others are reported as skipped) and SolveStream;
// 3D cases through Solve3 and Solve3Stream (in process: SolveTwoBone /
// SolveTwoBoneBatch / SolveTwoBone3).
//
// Exit codes: 0 every case passed; 1 some case failed; 2 could not run (bad
// flags, unreadable case file, server unreachable, output not writable).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "CLI/CLI.hpp"
#include "common/version.h"
#include "verify/logging.h"
#include "verify_suite/case_result.h"
#include "verify_suite/case_selection.h"
#include "verify_suite/in_process_source.h"
#include "verify_suite/json_report.h"
#include "verify_suite/run_info.h"
#include "verify_suite/server_source.h"
#include "verify_suite/svg_report.h"
#include "verify_suite/text_report.h"
#include "verify_suite/verify_results.h"

namespace {

constexpr int kExitPass = 0;
constexpr int kExitFail = 1;
constexpr int kExitCouldNotRun = 2;

// Progress on stderr for long runs: one line rewritten in place on a
// terminal, a line every few seconds otherwise (logs stay readable).
class Progress {
 public:
  explicit Progress(bool enabled)
      : enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0) {}
  ~Progress() { Finish(); }

  void Update(std::string_view stage, std::size_t done, std::size_t total) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    const auto interval =
        tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(5000);
    if (now - last_ < interval && done != total) return;
    last_ = now;
    char line[160];
    std::snprintf(line, sizeof line, "ik-verify: %.*s %zu/%zu (%.0f%%)",
                  static_cast<int>(stage.size()), stage.data(), done, total,
                  total ? 100.0 * done / total : 100.0);
    if (tty_) {
      std::fprintf(stderr, "\r%-70s", line);
      dirty_ = true;
    } else {
      std::fprintf(stderr, "%s\n", line);
    }
  }

  void Finish() {
    if (dirty_) std::fprintf(stderr, "\n");
    dirty_ = false;
  }

 private:
  bool enabled_;
  bool tty_;
  bool dirty_ = false;
  std::chrono::steady_clock::time_point last_{};
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Checks two-bone IK answers against an independent numerical "
      "(Ceres) verifier. Exit 0: all pass; 1: failures; 2: could not run."};
  app.set_version_flag("--version", std::string("ik-verify ") + ik::kVersion);
  std::string server;
  bool in_process = false;
  std::size_t random = 0;
  std::uint64_t seed = 1;
  std::string cases_file;
  bool no_catalogue = false;
  std::string json_file;
  std::string svg_file;
  std::size_t worst = 10;
  std::string engine = "tiny";
  ik::verify::ServerConnection connection;
  int connect_seconds = 5;
  int deadline_seconds = 120;
  bool quiet = false;
  bool verbose = false;
  int verify_threads = 0;
  std::string mix = "all";

  auto* server_flag =
      app.add_option("--server", server, "check a live ikd at HOST:PORT");
  auto* in_process_flag = app.add_flag("--in-process", in_process,
                                       "check the analytic library directly");
  server_flag->excludes(in_process_flag);
  app.add_option("--random", random,
                 "add N random cases: N - 2 * (N / 4) planar ones (inside, "
                 "outside, both boundaries of the annulus, near the root), "
                 "N / 4 planar with limits, stretch or soften, N / 4 3D "
                 "(--mix all), or N planar ones (--mix planar)");
  app.add_option("--mix", mix, "which random cases --random adds")
      ->check(CLI::IsMember({"all", "planar"}))
      ->capture_default_str();
  app.add_option("--seed", seed, "seed of the random cases")
      ->capture_default_str();
  app.add_option(
         "--cases", cases_file,
         "add the cases of a CSV or JSONL file (see verify_suite/case_files.h)")
      ->check(CLI::ExistingFile);
  app.add_flag("--no-catalogue", no_catalogue,
               "leave out the built-in catalogues of edge cases (planar, "
               "limits/stretch/soften, 3D)");
  app.add_option("--json", json_file, "write every case to this JSON file");
  app.add_option("--svg", svg_file, "draw the workspace to this SVG file");
  app.add_option("--worst", worst, "failing cases shown in full")
      ->capture_default_str();
  app.add_option("--engine", engine, "Ceres minimiser: tiny or solver")
      ->check(CLI::IsMember({"tiny", "solver"}))
      ->capture_default_str();
  app.add_option("--batch-size", connection.batch_size,
                 "targets per SolveBatch call")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--rpc-threads", connection.solve_threads,
                 "concurrent Solve calls")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--connect-timeout-seconds", connect_seconds,
                 "seconds to wait for the server")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  app.add_option("--deadline-seconds", deadline_seconds, "seconds per RPC")
      ->check(CLI::Range(1, 86400))
      ->capture_default_str();
  // 0.1.0's names of the two, kept for one release; not in --help.
  app.add_option("--connect-timeout", connect_seconds)
      ->group("")
      ->check(CLI::Range(1, 3600));
  app.add_option("--deadline", deadline_seconds)
      ->group("")
      ->check(CLI::Range(1, 86400));
  app.add_option("--threads", verify_threads,
                 "threads that verify answers (0 = one per hardware thread; "
                 "1 with --verbose)")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  app.add_flag("--quiet", quiet, "no progress line on stderr");
  app.add_flag("--verbose", verbose, "let Ceres log (to stderr)");
  try {
    app.parse(argc, argv);
    if (server.empty() && !in_process) {
      throw CLI::RequiredError("one of --server or --in-process");
    }
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return e.get_exit_code() == 0 ? code : kExitCouldNotRun;
  }
  ik::verify::InitLogging(argv[0], verbose);

  ik::verify::RunInfo info;
  ik::verify::CaseSelection selection;
  selection.catalogues = !no_catalogue;
  selection.random = random;
  selection.random_planar_only = mix == "planar";
  selection.seed = seed;
  selection.case_file = cases_file;
  absl::StatusOr<std::vector<ik::verify::CaseResult>> selected =
      ik::verify::SelectCases(selection, info);
  if (!selected.ok()) {
    std::cerr << "ik-verify: " << selected.status().message() << "\n";
    return kExitCouldNotRun;
  }
  std::vector<ik::verify::CaseResult> results = *std::move(selected);
  if (results.empty()) {
    std::cerr << "ik-verify: no cases (--no-catalogue without --random or "
                 "--cases)\n";
    return kExitCouldNotRun;
  }

  std::unique_ptr<ik::verify::AnswerSource> source;
  if (in_process) {
    source = ik::verify::InProcessSource();
  } else {
    connection.address = server;
    connection.connect_timeout = std::chrono::seconds(connect_seconds);
    connection.rpc_deadline = std::chrono::seconds(deadline_seconds);
    absl::StatusOr<std::unique_ptr<ik::verify::AnswerSource>> connected =
        ik::verify::ConnectToServer(connection);
    if (!connected.ok()) {
      std::cerr << "ik-verify: " << connected.status().message() << "\n";
      return kExitCouldNotRun;
    }
    source = *std::move(connected);
  }
  info.source = source->Describe();
  info.engine = engine;

  ik::verify::SuiteOptions suite;
  suite.verifier.minimize.engine = engine == "solver"
                                       ? ik::verify::Engine::kCeresSolver
                                       : ik::verify::Engine::kTinySolver;
  suite.verifier.minimize.verbose = verbose;
  // --verbose keeps to one thread so that Ceres' iteration logs stay readable.
  suite.threads =
      verbose ? 1
      : verify_threads > 0
          ? verify_threads
          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  info.verify_threads = suite.threads;
  Progress progress(!quiet && results.size() >= 2000);
  const auto report = [&progress](std::string_view stage, std::size_t done,
                                  std::size_t total) {
    progress.Update(stage, done, total);
  };
  auto start = std::chrono::steady_clock::now();
  if (absl::Status answered = source->Answer(results, report); !answered.ok()) {
    progress.Finish();
    std::cerr << "ik-verify: " << answered.message() << "\n";
    return kExitCouldNotRun;
  }
  info.answer_seconds = SecondsSince(start);
  start = std::chrono::steady_clock::now();
  ik::verify::VerifyResults(suite, results, report);
  info.verify_seconds = SecondsSince(start);
  progress.Finish();

  ik::verify::WriteText(std::cout, info, results, worst);
  std::cout.flush();
  bool outputs_ok = true;
  if (!json_file.empty()) {
    if (absl::Status s = ik::verify::WriteJson(json_file, info, results);
        !s.ok()) {
      std::cerr << "ik-verify: " << s.message() << "\n";
      outputs_ok = false;
    }
  }
  if (!svg_file.empty()) {
    if (absl::Status s = ik::verify::WriteSvg(svg_file, info, results);
        !s.ok()) {
      std::cerr << "ik-verify: " << s.message() << "\n";
      outputs_ok = false;
    }
  }
  if (!outputs_ok) return kExitCouldNotRun;
  for (const ik::verify::CaseResult& r : results) {
    if (!r.passed()) return kExitFail;
  }
  return kExitPass;
}
