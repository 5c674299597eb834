// Test support for the `ik` client tests; see client_fixture.h.
#include "tests/client_fixture.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>

#include "grpcpp/grpcpp.h"
#include "tests/hardening_util.h"

namespace ik::testing {
namespace {

// Deadline of every direct call.
constexpr std::chrono::seconds kDirectCallTimeout{10};

}  // namespace

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream in(line);
  for (std::string field; std::getline(in, field, ',');) {
    fields.push_back(field);
  }
  return fields;
}

double NumberAfter(const std::string& text, const std::string& label,
                   std::size_t from) {
  const std::size_t at = text.find(label, from);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + at + label.size(), nullptr);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

bool FileExists(const std::string& path) { return std::ifstream(path).good(); }

DeadPort::DeadPort() {
  fd_ = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof addr;
  if (fd_ >= 0 &&
      bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &length) == 0) {
    address_ = "127.0.0.1:" + std::to_string(ntohs(addr.sin_port));
  }
}

DeadPort::~DeadPort() {
  if (fd_ >= 0) close(fd_);
}

void IkClientFixture::SetUp() {
  ASSERT_TRUE(ikd_.ok()) << ikd_.stderr_text();
  stub_ = v1::IkService::NewStub(grpc::CreateChannel(
      ikd_.grpc_address(), grpc::InsecureChannelCredentials()));
}

ProcessResult IkClientFixture::Ik(std::vector<std::string> args,
                                  const std::string& stdin_text) const {
  args.push_back("--server");
  args.push_back(ikd_.grpc_address());
  return IkAt(std::move(args), stdin_text);
}

ProcessResult IkClientFixture::IkAt(std::vector<std::string> args,
                                    const std::string& stdin_text) {
  args.insert(args.begin(), BinaryPath("client/ik"));
  return RunProcess(args, stdin_text);
}

v1::SolveResponse IkClientFixture::DirectSolve(
    const v1::SolveRequest& request) const {
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(kDirectCallTimeout));
  v1::SolveResponse response;
  const grpc::Status status = stub_->Solve(&context, request, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return response;
}

v1::Solve3Response IkClientFixture::DirectSolve3(
    const v1::Solve3Request& request) const {
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(kDirectCallTimeout));
  v1::Solve3Response response;
  const grpc::Status status = stub_->Solve3(&context, request, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return response;
}

std::string IkClientFixture::TempPath(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test = std::string(info->test_suite_name()) + "_" + info->name();
  for (char& c : test) {
    if (c == '/') c = '_';  // Parameterised tests: "Suite/Test/0".
  }
  return ::testing::TempDir() + test + "_" + std::to_string(getpid()) + "_" +
         name;
}

}  // namespace ik::testing
