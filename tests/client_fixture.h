// Test support for the `ik` client tests: a live ikd on ephemeral loopback
// ports, the real `ik` binary run against it as a child process, direct gRPC
// calls to it as the reference answers, and small helpers for reading the
// client's text and CSV output.
#ifndef IK_TESTS_CLIENT_FIXTURE_H_
#define IK_TESTS_CLIENT_FIXTURE_H_

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "tests/process_util.h"

namespace ik::testing {

// `text` split into lines, without the '\n's.
std::vector<std::string> Lines(const std::string& text);

// One CSV line split at its commas (no quoting: the client writes none).
std::vector<std::string> SplitCsv(const std::string& line);

// The first number after `label` (e.g. "shoulder_angle:") at or after
// `from`; NaN when `label` is absent.
double NumberAfter(const std::string& text, const std::string& label,
                   std::size_t from = 0);

// The whole file at `path` ("" when unreadable), and whether it exists.
std::string ReadFile(const std::string& path);
bool FileExists(const std::string& path);

// A loopback port that refuses connections: bound but never listening.
class DeadPort {
 public:
  DeadPort();
  ~DeadPort();
  DeadPort(const DeadPort&) = delete;
  DeadPort& operator=(const DeadPort&) = delete;
  // "127.0.0.1:PORT"; empty when no port could be bound.
  const std::string& address() const { return address_; }

 private:
  int fd_ = -1;
  std::string address_;
};

// One live ikd per test (metrics off: the client tests need none, and ikd
// stops faster) and a plaintext stub to it.
class IkClientFixture : public ::testing::Test {
 protected:
  void SetUp() override;

  // Runs `ik args... --server <the live ikd>`, feeding `stdin_text`.
  ProcessResult Ik(std::vector<std::string> args,
                   const std::string& stdin_text = "") const;

  // Runs `ik args...` exactly as given.
  static ProcessResult IkAt(std::vector<std::string> args,
                            const std::string& stdin_text = "");

  // Direct calls with a 10 s deadline, the reference for the client's
  // output; a failed call fails the test (and answers a default response).
  v1::SolveResponse DirectSolve(const v1::SolveRequest& request) const;
  v1::Solve3Response DirectSolve3(const v1::Solve3Request& request) const;

  // A path under the test temporary directory, unique to this test and
  // process, ending in `name`.
  static std::string TempPath(const std::string& name);

  IkdProcess ikd_{{"--metrics-listen", ""}};
  std::unique_ptr<v1::IkService::Stub> stub_;
};

}  // namespace ik::testing

#endif  // IK_TESTS_CLIENT_FIXTURE_H_
