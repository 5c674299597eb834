// Case files, the catalogue and the random generator.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <string>

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "verify/geometry.h"
#include "verify_suite/case_files.h"
#include "verify_suite/catalogue.h"
#include "verify_suite/random_cases.h"

namespace ik::verify {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameCase(const Case& a, const Case& b) {
  EXPECT_TRUE(SameBits(a.limb.root.x, b.limb.root.x));
  EXPECT_TRUE(SameBits(a.limb.root.y, b.limb.root.y));
  EXPECT_TRUE(SameBits(a.limb.upper_length, b.limb.upper_length));
  EXPECT_TRUE(SameBits(a.limb.lower_length, b.limb.lower_length));
  EXPECT_TRUE(SameBits(a.target.x, b.target.x));
  EXPECT_TRUE(SameBits(a.target.y, b.target.y));
  EXPECT_EQ(a.bend, b.bend);
  EXPECT_TRUE(SameBits(a.tolerance, b.tolerance));
  EXPECT_TRUE(SameBits(a.reference_direction.x, b.reference_direction.x));
  EXPECT_TRUE(SameBits(a.reference_direction.y, b.reference_direction.y));
}

TEST(CaseJsonTest, EveryCatalogueCaseRoundTripsBitForBit) {
  std::string jsonl;
  for (const NamedCase& named : Catalogue()) {
    jsonl += CaseToJson(named).dump() + "\n";
  }
  absl::StatusOr<std::vector<NamedCase>> parsed =
      ParseCases(jsonl, CaseFormat::kAuto);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  const std::vector<NamedCase> catalogue = Catalogue();
  ASSERT_EQ(parsed->size(), catalogue.size());
  for (std::size_t i = 0; i < catalogue.size(); ++i) {
    EXPECT_EQ((*parsed)[i].name, catalogue[i].name);
    ExpectSameCase((*parsed)[i].c, catalogue[i].c);
  }
}

// Limits, stretch and soften survive a case file (JSONL and CSV), so a
// shadow-verifier failure line of such a request replays as it was asked.
TEST(CaseJsonTest, ReachShapingCasesRoundTripInBothFormats) {
  const std::vector<NamedCase> features = ReachShapingCatalogue();
  std::string jsonl;
  std::string csv =
      "name,bend,upper,lower,target_x,target_y,shoulder_min,shoulder_max,"
      "elbow_min,elbow_max,stretch_max_ratio,soften\n";
  const auto number = [](bool present, double v) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%a", v);
    return present ? std::string(buffer) : std::string();
  };
  for (const NamedCase& named : features) {
    jsonl += CaseToJson(named).dump() + "\n";
    const Case& c = named.c;
    const JointLimits l = c.limits.value_or(JointLimits{});
    csv += named.name + "," + std::string(BendName(c.bend)) + "," +
           number(true, c.limb.upper_length) + "," +
           number(true, c.limb.lower_length) + "," + number(true, c.target.x) +
           "," + number(true, c.target.y) + "," +
           number(c.limits.has_value(), l.shoulder_min_rad) + "," +
           number(c.limits.has_value(), l.shoulder_max_rad) + "," +
           number(c.limits.has_value(), l.elbow_min_rad) + "," +
           number(c.limits.has_value(), l.elbow_max_rad) + "," +
           number(c.stretch.enabled, c.stretch.max_ratio) + "," +
           number(c.soften != 0.0, c.soften) + "\n";
  }
  for (const std::string& text : {jsonl, csv}) {
    absl::StatusOr<std::vector<NamedCase>> parsed =
        ParseCases(text, CaseFormat::kAuto);
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    ASSERT_EQ(parsed->size(), features.size());
    for (std::size_t i = 0; i < features.size(); ++i) {
      const Case& a = (*parsed)[i].c;
      const Case& b = features[i].c;
      SCOPED_TRACE(features[i].name);
      ExpectSameCase(a, b);
      ASSERT_EQ(a.limits.has_value(), b.limits.has_value());
      if (a.limits) {
        EXPECT_EQ(a.limits->shoulder_min_rad, b.limits->shoulder_min_rad);
        EXPECT_EQ(a.limits->shoulder_max_rad, b.limits->shoulder_max_rad);
        EXPECT_EQ(a.limits->elbow_min_rad, b.limits->elbow_min_rad);
        EXPECT_EQ(a.limits->elbow_max_rad, b.limits->elbow_max_rad);
      }
      // A disabled stretch is written as none.
      EXPECT_EQ(a.stretch.enabled, b.stretch.enabled);
      if (b.stretch.enabled) {
        EXPECT_EQ(a.stretch.max_ratio, b.stretch.max_ratio);
      }
      EXPECT_EQ(a.soften, b.soften);
    }
  }
  EXPECT_FALSE(ParseCases(R"({"upper":1,"lower":1,"target_x":1,)"
                          R"("target_y":0,"shoulder_min":0})",
                          CaseFormat::kJsonl)
                   .ok());
}

TEST(CaseJsonTest, NegativeZeroSurvives) {
  NamedCase named{"z", {}};
  named.c.target = {-0.0, 1.0};
  named.c.limb.root = {-0.0, -0.0};
  absl::StatusOr<NamedCase> back = CaseFromJson(CaseToJson(named));
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(std::signbit(back->c.target.x));
  EXPECT_TRUE(std::signbit(back->c.limb.root.y));
}

TEST(CaseJsonTest, ExtraFieldsAreIgnoredAndDefaultsApply) {
  absl::StatusOr<std::vector<NamedCase>> parsed = ParseCases(
      R"({"event":"ik_verification_failure","upper":1,"lower":2,)"
      R"("target_x":0.5,"target_y":-1,"claim":{"outcome":"reached"}})",
      CaseFormat::kJsonl);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->size(), 1u);
  const Case& c = (*parsed)[0].c;
  EXPECT_EQ(c.limb.root.x, 0);
  EXPECT_EQ(c.bend, Bend::kPositive);
  EXPECT_EQ(c.tolerance, 0);
  EXPECT_EQ(c.reference_direction.x, 1);
  EXPECT_EQ((*parsed)[0].name, "line 1");
}

TEST(CaseCsvTest, ParsesHeaderColumnsInAnyOrderWithHexFloats) {
  const std::string csv =
      "# my cases\n"
      "target_x, target_y, upper, lower, bend, name, tolerance\n"
      "225, 0, 104, 185, negative, classic, 0\n"
      "\n"
      "0x1.21000004d9b7ep+8, -0, 104, 185, positive, hex, 0\n";
  absl::StatusOr<std::vector<NamedCase>> parsed =
      ParseCases(csv, CaseFormat::kAuto);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->size(), 2u);
  EXPECT_EQ((*parsed)[0].name, "classic");
  EXPECT_EQ((*parsed)[0].c.bend, Bend::kNegative);
  EXPECT_EQ((*parsed)[0].c.target.x, 225);
  EXPECT_EQ((*parsed)[1].c.target.x, 0x1.21000004d9b7ep+8);
  EXPECT_TRUE(std::signbit((*parsed)[1].c.target.y));
}

TEST(CaseFileTest, ErrorsNameTheLineAndField) {
  const auto error = [](const std::string& text, CaseFormat format) {
    absl::StatusOr<std::vector<NamedCase>> parsed = ParseCases(text, format);
    EXPECT_FALSE(parsed.ok());
    return std::string(parsed.status().message());
  };
  EXPECT_NE(error("upper,lower,target_x,target_y\n1,1,x,0\n", CaseFormat::kCsv)
                .find("line 2"),
            std::string::npos);
  EXPECT_NE(
      error("upper,lower,target_x\n1,1,0\n", CaseFormat::kCsv).find("target_y"),
      std::string::npos);
  EXPECT_NE(error("upper,lower,target_x,target_y\n-1,1,0,0\n", CaseFormat::kCsv)
                .find("upper_length"),
            std::string::npos);
  EXPECT_NE(error("{\"upper\":1}\n", CaseFormat::kJsonl).find("line 1"),
            std::string::npos);
  EXPECT_NE(error("{not json\n", CaseFormat::kJsonl).find("JSON"),
            std::string::npos);
  EXPECT_NE(
      error(R"({"upper":1,"lower":1,"target_x":0,"target_y":0,"bend":"up"})",
            CaseFormat::kJsonl)
          .find("bend"),
      std::string::npos);
  EXPECT_FALSE(LoadCases("/nonexistent/cases.csv").ok());
}

TEST(RandomCasesTest, DeterministicValidAndSpreadOverEveryRegion) {
  const std::vector<NamedCase> a = RandomCases(5000, 42);
  const std::vector<NamedCase> b = RandomCases(5000, 42);
  ASSERT_EQ(a.size(), 5000u);
  std::set<std::string> kinds;
  std::set<EdgeClass> classes;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    ExpectSameCase(a[i].c, b[i].c);
    EXPECT_TRUE(ValidateCase(a[i].c).ok()) << a[i].name;
    kinds.insert(a[i].name.substr(a[i].name.find('_', 7) + 1));
    classes.insert(ClassifyGeometry(MeasureGeometry(a[i].c)));
  }
  for (const char* kind : {"inside", "beyond", "hole", "outer_boundary",
                           "inner_boundary", "root", "exact_boundary"}) {
    bool found = false;
    for (const std::string& k : kinds) found |= k.ends_with(kind);
    EXPECT_TRUE(found) << kind;
  }
  EXPECT_EQ(classes.size(), static_cast<std::size_t>(kNumEdgeClasses));
  EXPECT_NE(RandomCases(10, 43)[0].c.target.x, a[0].c.target.x);
}

}  // namespace
}  // namespace ik::verify
