// Test support: the API's bad-input rows (docs/api.md, bad input) as one
// table per request type, so that every transport (gRPC planar, gRPC
// spatial, the HTTP/JSON gateway) checks the same rows against the same
// messages.
#ifndef IK_TESTS_BAD_INPUT_CASES_H_
#define IK_TESTS_BAD_INPUT_CASES_H_

#include <string>
#include <vector>

#include "ik/v1/ik.pb.h"

namespace ik::testing {

// One bad request and what ikd must answer: INVALID_ARGUMENT (HTTP 400)
// with exactly `message`. `name` says which field is bad and how, for test
// output (e.g. "upper_length_negative").
template <typename Request>
struct BadInputCase {
  std::string name;
  Request request;
  std::string message;
};

// Each table starts from one valid request and breaks one rule per row. The
// batch tables use 10 targets (the spatial one with per-target poles), so
// their messages name indices below 10 and lengths around 10.
std::vector<BadInputCase<v1::SolveRequest>> BadSolveCases();
std::vector<BadInputCase<v1::SolveBatchRequest>> BadSolveBatchCases();
std::vector<BadInputCase<v1::Solve3Request>> BadSolve3Cases();
std::vector<BadInputCase<v1::Solve3BatchRequest>> BadSolve3BatchCases();
// Every field of a chain named (the three frames scalar by scalar); the
// batch table's chains are SpreadSolveJointsBatch(10, every option).
std::vector<BadInputCase<v1::SolveJointsRequest>> BadSolveJointsCases();
std::vector<BadInputCase<v1::SolveJointsBatchRequest>>
BadSolveJointsBatchCases();

}  // namespace ik::testing

#endif  // IK_TESTS_BAD_INPUT_CASES_H_
