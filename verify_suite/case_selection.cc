// Gathers a run's cases.
#include "verify_suite/case_selection.h"

#include <utility>

#include "verify_suite/case_files.h"
#include "verify_suite/catalogue.h"
#include "verify_suite/random_cases.h"

namespace ik::verify {
namespace {

void AddPlanar(std::vector<NamedCase> cases, std::vector<CaseResult>& results) {
  for (NamedCase& c : cases) {
    CaseResult result;
    result.named = std::move(c);
    results.push_back(std::move(result));
  }
}

void Add3(std::vector<NamedCase3> cases, std::vector<CaseResult>& results) {
  for (NamedCase3& c : cases) results.push_back(CaseResultFor3(std::move(c)));
}

void AddJoints(std::vector<NamedJointsCase> cases,
               std::vector<CaseResult>& results) {
  for (NamedJointsCase& c : cases) {
    results.push_back(CaseResultForJoints(std::move(c)));
  }
}

}  // namespace

absl::StatusOr<std::vector<CaseResult>> SelectCases(
    const CaseSelection& selection, RunInfo& info) {
  std::vector<CaseResult> results;
  if (selection.catalogues) {
    std::vector<NamedCase> planar = Catalogue();
    std::vector<NamedCase> reach_shaping = ReachShapingCatalogue();
    std::vector<NamedCase3> spatial = Catalogue3();
    std::vector<NamedJointsCase> joints = JointsCatalogue();
    info.catalogue_cases =
        planar.size() + reach_shaping.size() + spatial.size() + joints.size();
    AddPlanar(std::move(planar), results);
    AddPlanar(std::move(reach_shaping), results);
    Add3(std::move(spatial), results);
    AddJoints(std::move(joints), results);
  }
  if (selection.random > 0) {
    const std::size_t quarter =
        selection.random_planar_only ? 0 : selection.random / 4;
    info.random_cases = selection.random;
    info.seed = selection.seed;
    AddPlanar(RandomCases(selection.random - 2 * quarter, selection.seed),
              results);
    AddPlanar(RandomReachShapingCases(quarter, selection.seed), results);
    Add3(RandomCases3(quarter, selection.seed), results);
  }
  if (!selection.case_file.empty()) {
    absl::StatusOr<std::vector<NamedCase>> loaded =
        LoadCases(selection.case_file);
    if (!loaded.ok()) return loaded.status();
    info.file_cases = loaded->size();
    AddPlanar(*std::move(loaded), results);
  }
  return results;
}

}  // namespace ik::verify
