// The verifier library shares no code with what it checks: no source of
// verify/ (every .h and .cc but the tests, the same set CMake builds into
// ik_verify) includes a solver, server, client or API header, the runner in
// verify_suite/, or anything of gRPC.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "gtest/gtest.h"

namespace {

namespace fs = std::filesystem;

// Include prefixes of the code the verifier must stay independent of: the
// solver's public (ik/, which also holds the API's generated ik/v1/) and
// internal headers, the service, the client and the runner.
constexpr std::string_view kForbiddenIncludes[] = {
    "#include \"ik/",     "#include \"solver/", "#include \"server/",
    "#include \"client/", "#include \"proto/",  "#include \"verify_suite/",
};

bool IsTest(const fs::path& path) {
  return path.stem().string().ends_with("_test");
}

// Every library source of verify/, sorted.
std::vector<fs::path> LibrarySources() {
  std::vector<fs::path> sources;
  for (const fs::directory_entry& entry :
       fs::directory_iterator(IK_VERIFY_SOURCE_DIR)) {
    const fs::path& path = entry.path();
    const std::string ext = path.extension().string();
    if (entry.is_regular_file() && (ext == ".h" || ext == ".cc") &&
        !IsTest(path)) {
      sources.push_back(path);
    }
  }
  std::sort(sources.begin(), sources.end());
  return sources;
}

std::string Read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The scan sees the whole library, the files added last included, so an
// empty or wrong directory cannot pass.
TEST(IndependenceTest, ScansEveryLibrarySource) {
  const std::vector<fs::path> sources = LibrarySources();
  std::vector<std::string> names;
  for (const fs::path& p : sources) names.push_back(p.filename().string());
  for (const char* expected :
       {"verifier.cc", "rigid_verifier.cc", "reach_shaping_checks.cc",
        "verifier_3d.cc", "joints_verifier.cc", "report.h", "numerical_ik.cc",
        "geometry.cc"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end())
        << expected << " not found in " << IK_VERIFY_SOURCE_DIR;
  }
}

TEST(IndependenceTest, NoLibrarySourceIncludesSolverServerOrGrpcCode) {
  for (const fs::path& path : LibrarySources()) {
    const std::string text = Read(path);
    ASSERT_FALSE(text.empty()) << path;
    for (std::string_view include : kForbiddenIncludes) {
      EXPECT_EQ(text.find(include), std::string::npos)
          << path.filename() << " has " << include;
    }
    EXPECT_EQ(text.find("grpc"), std::string::npos)
        << path.filename() << " mentions grpc";
  }
}

}  // namespace
