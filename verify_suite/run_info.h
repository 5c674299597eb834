// What an ik-verify run checked and how long it took, for the headers of
// every report.
#ifndef IK_VERIFY_SUITE_RUN_INFO_H_
#define IK_VERIFY_SUITE_RUN_INFO_H_

#include <cstddef>
#include <cstdint>
#include <string>

namespace ik::verify {

struct RunInfo {
  std::string source;  // AnswerSource::Describe()
  // All built-in catalogues: planar, ReachShapingCatalogue(), Catalogue3().
  std::size_t catalogue_cases = 0;
  std::size_t random_cases = 0;
  std::uint64_t seed = 0;
  std::size_t file_cases = 0;
  std::string engine;
  double answer_seconds = 0.0;  // getting the answers
  double verify_seconds = 0.0;  // verifying them (wall time)
  int verify_threads = 1;       // threads that verified
};

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_RUN_INFO_H_
