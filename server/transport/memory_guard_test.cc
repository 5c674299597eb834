#include "server/transport/memory_guard.h"

#include <cstdint>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace ik::server {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;
using Reading = MemoryGuard::Reading;

constexpr std::size_t kBound = 1 << 30;
constexpr std::size_t kOver = kBound + 1;

TEST(MemoryGuardTest, ShedsTheConnectionThatReceivedMostFirst) {
  MemoryGuard guard(kBound);
  // The first look under pressure only remembers.
  EXPECT_THAT(guard.Look(kOver, {{1, 0}, {2, 0}, {3, 0}}).shed, IsEmpty());
  const MemoryGuard::Verdict verdict = guard.Look(
      kOver, {{1, 10 * kMinShedBytes}, {2, 500 * kMinShedBytes}, {3, 100}});
  EXPECT_TRUE(verdict.over);
  EXPECT_THAT(verdict.shed, ElementsAre(2u, 1u));
}

TEST(MemoryGuardTest, NeverShedsAConnectionUnderMinShedBytes) {
  MemoryGuard guard(kBound);
  guard.Look(kOver, {{1, 1'000'000}, {2, 0}});
  // Connection 1 has received a lot in all, but only kMinShedBytes - 1
  // since the previous look; 2 exactly kMinShedBytes.
  EXPECT_THAT(
      guard
          .Look(kOver, {{1, 1'000'000 + kMinShedBytes - 1}, {2, kMinShedBytes}})
          .shed,
      ElementsAre(2u));
  EXPECT_THAT(
      guard
          .Look(kOver, {{1, 1'000'000 + kMinShedBytes}, {2, kMinShedBytes + 1}})
          .shed,
      IsEmpty());
}

TEST(MemoryGuardTest, ShedsNothingAtOrUnderTheBound) {
  MemoryGuard guard(kBound);
  guard.Look(kBound, {{1, 0}});
  const MemoryGuard::Verdict at_bound =
      guard.Look(kBound, {{1, 1'000 * kMinShedBytes}});
  EXPECT_FALSE(at_bound.over);
  EXPECT_THAT(at_bound.shed, IsEmpty());
  // Back over it, what was counted near the bound already counts.
  EXPECT_THAT(guard.Look(kOver, {{1, 2'000 * kMinShedBytes}}).shed,
              ElementsAre(1u));
}

TEST(MemoryGuardTest, ACalmSpellForgetsTheCounts) {
  MemoryGuard guard(kBound);
  guard.Look(kOver, {{1, 0}});
  // Below three quarters of the bound: counts forgotten ...
  EXPECT_THAT(guard.Look(kBound / 2, {{1, 100 * kMinShedBytes}}).shed,
              IsEmpty());
  // ... so the first look over the bound again only remembers.
  EXPECT_THAT(guard.Look(kOver, {{1, 200 * kMinShedBytes}}).shed, IsEmpty());
  EXPECT_THAT(guard.Look(kOver, {{1, 300 * kMinShedBytes}}).shed,
              ElementsAre(1u));
}

TEST(MemoryGuardTest, ANewConnectionCountsFromZero) {
  MemoryGuard guard(kBound);
  guard.Look(kOver, {{1, 0}});
  EXPECT_THAT(guard.Look(kOver, {{1, 0}, {7, 3 * kMinShedBytes}}).shed,
              ElementsAre(7u));
}

TEST(MemoryGuardTest, ABoundOfZeroIsOff) {
  MemoryGuard guard(0);
  EXPECT_FALSE(guard.enabled());
  guard.Look(~std::size_t{0}, {{1, 0}});
  const MemoryGuard::Verdict verdict =
      guard.Look(~std::size_t{0}, {{1, 1'000 * kMinShedBytes}});
  EXPECT_FALSE(verdict.over);
  EXPECT_THAT(verdict.shed, IsEmpty());
}

}  // namespace
}  // namespace ik::server
