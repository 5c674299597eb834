#include "server/server_limits.h"

#include <climits>
#include <cmath>
#include <functional>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace ik::server {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(CheckServerLimitsTest, DefaultsAreUsable) {
  EXPECT_TRUE(CheckServerLimits(ServerOptions{}).ok());
}

TEST(CheckServerLimitsTest, ZeroTurnsConnectionTimesAndTheQuotaOff) {
  ServerOptions options;
  options.keepalive_seconds = 0;
  options.max_connection_idle_seconds = 0;
  options.max_connection_age_seconds = 0;
  options.grace_period_seconds = 0;
  options.max_memory_mb = 0;
  options.verify_sample = 1.0;
  EXPECT_TRUE(CheckServerLimits(options).ok());
}

struct BadLimit {
  const char* name;
  std::function<void(ServerOptions&)> set;
  // The message starts with this (the flag and the rule) ...
  std::string prefix;
  // ... and ends with this (the value given).
  std::string suffix;
};

class CheckServerLimitsBadTest : public ::testing::TestWithParam<BadLimit> {};

TEST_P(CheckServerLimitsBadTest, IsInvalidArgumentNamingFlagAndValue) {
  ServerOptions options;
  GetParam().set(options);
  const absl::Status status = CheckServerLimits(options);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), StartsWith(GetParam().prefix));
  EXPECT_THAT(std::string(status.message()),
              ::testing::EndsWith(GetParam().suffix));
}

const double kNan = std::nan("");

INSTANTIATE_TEST_SUITE_P(
    Flags, CheckServerLimitsBadTest,
    ::testing::Values(
        BadLimit{"max_batch_zero", [](ServerOptions& o) { o.max_batch = 0; },
                 "--max-batch must be in [1, " +
                     std::to_string(MaxBatchLimit()) + "]",
                 ", got 0"},
        BadLimit{"max_batch_too_large",
                 [](ServerOptions& o) { o.max_batch = MaxBatchLimit() + 1; },
                 "--max-batch must be in [1, ",
                 "got " + std::to_string(MaxBatchLimit() + 1)},
        BadLimit{"max_chains_zero", [](ServerOptions& o) { o.max_chains = 0; },
                 "--max-chains must be in [1, " +
                     std::to_string(MaxChainsLimit()) + "]",
                 ", got 0"},
        BadLimit{"max_chains_too_large",
                 [](ServerOptions& o) { o.max_chains = MaxChainsLimit() + 1; },
                 "--max-chains must be in [1, ",
                 "got " + std::to_string(MaxChainsLimit() + 1)},
        BadLimit{"max_concurrent_streams_zero",
                 [](ServerOptions& o) { o.max_concurrent_streams = 0; },
                 "--max-concurrent-streams must be in [1, " +
                     std::to_string(INT_MAX) + "]",
                 ", got 0"},
        BadLimit{"max_memory_mb_too_small",
                 [](ServerOptions& o) { o.max_memory_mb = 1; },
                 "--max-memory-mb 1 cannot hold one --max-batch request of "
                 "1000000 targets (46 MiB)",
                 "; raise it or lower --max-batch"},
        BadLimit{"max_memory_mb_too_small_for_the_chains",
                 [](ServerOptions& o) {
                   o.max_chains = 1'000'000;
                   o.max_memory_mb = 46;
                 },
                 "--max-memory-mb 46 cannot hold one --max-chains request of "
                 "1000000 chains (522 MiB)",
                 "; raise it or lower --max-chains"},
        BadLimit{"keepalive_seconds_negative",
                 [](ServerOptions& o) { o.keepalive_seconds = -1; },
                 "--keepalive-seconds must be >= 0 and at most ", ", got -1"},
        BadLimit{"keepalive_timeout_zero",
                 [](ServerOptions& o) { o.keepalive_timeout_seconds = 0; },
                 "--keepalive-timeout-seconds must be > 0 and at most ",
                 ", got 0"},
        BadLimit{"max_connection_idle_nan",
                 [](ServerOptions& o) { o.max_connection_idle_seconds = kNan; },
                 "--max-connection-idle-seconds must be >= 0", ", got nan"},
        BadLimit{"max_connection_age_too_long",
                 [](ServerOptions& o) { o.max_connection_age_seconds = 1e10; },
                 "--max-connection-age-seconds must be >= 0 and at most ",
                 ", got 1e+10"},
        BadLimit{"grace_period_infinite",
                 [](ServerOptions& o) { o.grace_period_seconds = INFINITY; },
                 "--grace-period-seconds must be >= 0", ", got inf"},
        BadLimit{"handshake_timeout_zero",
                 [](ServerOptions& o) { o.handshake_timeout_seconds = 0; },
                 "--handshake-timeout-seconds must be > 0", ", got 0"},
        BadLimit{
            "http_header_timeout_zero",
            [](ServerOptions& o) { o.http_limits.header_timeout_seconds = 0; },
            "--http-header-timeout-seconds must be > 0", ", got 0"},
        BadLimit{"metrics_write_timeout_negative",
                 [](ServerOptions& o) {
                   o.metrics_limits.write_timeout_seconds = -2;
                 },
                 "--metrics-write-timeout-seconds must be > 0", ", got -2"},
        BadLimit{"verify_sample_above_one",
                 [](ServerOptions& o) { o.verify_sample = 1.5; },
                 "--verify-sample must be in [0, 1]", ", got 1.500000"},
        BadLimit{"verify_sample_nan",
                 [](ServerOptions& o) { o.verify_sample = kNan; },
                 "--verify-sample must be in [0, 1]", ", got nan"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

// The figures at the defaults (--max-batch 1,000,000, --max-chains 10,000),
// as docs/operations.md gives them: the spatial targets' sizes decide.
TEST(CheckServerLimitsTest, TheDefaultsNeedAQuotaOf46MiB) {
  ServerOptions options;
  options.max_memory_mb = 46;
  EXPECT_TRUE(CheckServerLimits(options).ok());
  options.max_memory_mb = 45;
  EXPECT_FALSE(CheckServerLimits(options).ok());
  EXPECT_EQ(MaxBatchLimit(), 26'511'333u);
  EXPECT_EQ(MaxChainsLimit(), 3'787'333u);
}

TEST(CheckServerLimitsTest, MaxChainsAboveMaxBatchIsUsable) {
  ServerOptions options;
  options.max_batch = 1'000;
  options.max_chains = MaxChainsLimit();
  options.max_memory_mb = 2;
  EXPECT_TRUE(CheckServerLimits(options).ok());
}

TEST(MemoryGuardBytesTest, IsOffWithoutAQuota) {
  EXPECT_EQ(MemoryGuardBytes(0, BatchLimits{}, 8), 0u);
}

TEST(MemoryGuardBytesTest, IsTheQuotaPlusAllowancesPlusThePoolsBatches) {
  const BatchLimits limits{.max_batch = 1000, .max_chains = 100};
  const std::size_t batch_bytes =
      MaxReceiveMessageBytes(limits) + MaxSendMessageBytes(limits);
  const std::size_t allowance_mb =
      kMemoryGuardAllowanceMb + kMemoryGuardSanitizerAllowanceMb;
  EXPECT_EQ(MemoryGuardBytes(128, limits, 2),
            ((128 + allowance_mb) << 20) +
                2 * (kQueuedBatchesPerWorker + 1) * batch_bytes);
}

}  // namespace
}  // namespace ik::server
