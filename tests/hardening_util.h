// Test support for the hardening tests (limits, TLS, load, shutdown): metric
// scrapes, process memory, per-test connections, bounded waits and answers
// checked against the solver linked into the test.
#ifndef IK_TESTS_HARDENING_UTIL_H_
#define IK_TESTS_HARDENING_UTIL_H_

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/sanitizer_build.h"

namespace ik::testing {

// `ik_rpc_requests_total{code="<code>",method="<method>"}`.
std::string RequestsKey(const std::string& method, const std::string& code);

// AddressSanitizer keeps freed memory in quarantine (scripts/test.sh caps it
// at 16 MiB per process) and larger allocator caches, so memory bounds allow
// this much more in an ASan build, in MiB; 0 in every other build.
inline constexpr long kSanitizerRssAllowanceMib =
    kAddressSanitizerBuild ? 64 : 0;

// Minor page faults of `pid` so far (field 10 of /proc/PID/stat), -1 when
// the process is gone.
long MinorFaults(pid_t pid);

// Resident set size of `pid` in KiB (VmRSS of /proc/PID/status), -1 when
// unreadable.
long VmRssKib(pid_t pid);

// A plaintext channel with its own TCP connection (not shared with other
// channels to the same address through gRPC's global subchannel pool) and no
// receive limit.
std::shared_ptr<grpc::Channel> OwnChannel(const std::string& address);

// now + `timeout`, for ClientContext::set_deadline.
std::chrono::system_clock::time_point DeadlineIn(
    std::chrono::milliseconds timeout);

// Polls `done` every `interval` until it returns true or `timeout` passed;
// returns its last result.
bool WaitUntil(
    const std::function<bool()>& done, std::chrono::milliseconds timeout,
    std::chrono::milliseconds interval = std::chrono::milliseconds(10));

// The limb the hardening tests use: upper 104, lower 185, rooted at (1, -2).
void FillTestLimb(v1::Limb2* limb);

// A Solve request for the test limb; target `index` of a deterministic spread
// covering every outcome.
v1::SolveRequest TestSolveRequest(std::size_t index);

// A SolveBatch of `n` such targets, starting at `first`.
v1::SolveBatchRequest TestBatchRequest(std::size_t n, std::size_t first = 0);

// `response` is the solver's answer to `request`, field by field and bit for
// bit (the server runs the same scalar solver). The expected answer is the
// solver's for the test limb and the request's target and bend, written out
// here, not converted from `request` with the service's converters; a request
// that is not TestSolveRequest's (another limb, an option) fails.
::testing::AssertionResult SolveIsCorrect(const v1::SolveRequest& request,
                                          const v1::SolveResponse& response);

// One request/response round trip (TestSolveRequest(index)) on an open
// SolveStream; true when both succeed and the answer is correct.
bool StreamRoundTripIsCorrect(
    grpc::ClientReaderWriter<v1::SolveRequest, v1::SolveResponse>* stream,
    std::size_t index);

// `response` answers every target of `request` (sizes match) and every
// `stride`-th target agrees with the scalar solver: same outcome, values
// within 1e-12 of the limb's span (the batch kernel is vectorised). As
// SolveIsCorrect, for TestBatchRequest's batches only.
::testing::AssertionResult BatchIsCorrect(
    const v1::SolveBatchRequest& request,
    const v1::SolveBatchResponse& response, std::size_t stride = 1);

// Path of tests/make_test_certs.sh (compiled in by tests/CMakeLists.txt).
std::string CertScriptPath();

}  // namespace ik::testing

#endif  // IK_TESTS_HARDENING_UTIL_H_
