// Where ik-verify's answers come from: the interface both sources (in
// process, in_process_source.h; over gRPC, server_source.h) implement.
#ifndef IK_VERIFY_SUITE_ANSWER_SOURCE_H_
#define IK_VERIFY_SUITE_ANSWER_SOURCE_H_

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "verify_suite/case_result.h"

namespace ik::verify {

// Called now and then during long runs with (stage, done, total).
using ProgressFn = std::function<void(std::string_view stage, std::size_t done,
                                      std::size_t total)>;
// How many cases pass between two progress calls.
inline constexpr std::size_t kProgressEveryCases = 512;

// Where answers come from.
class AnswerSource {
 public:
  virtual ~AnswerSource() = default;
  // "in-process" or "server 127.0.0.1:50051".
  virtual std::string Describe() const = 0;
  // Appends one PathResult per path to each results[i] (results[i].named is
  // cases[i]); a path that cannot carry a case (SolveBatch with a reference
  // direction other than +x) is left out for it. Fails only when nothing
  // could be asked at all.
  virtual absl::Status Answer(std::vector<CaseResult>& results,
                              const ProgressFn& progress) = 0;
};

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_ANSWER_SOURCE_H_
