// A case with the name reports and case files give it.
#ifndef IK_VERIFY_SUITE_NAMED_CASE_H_
#define IK_VERIFY_SUITE_NAMED_CASE_H_

#include <string>

#include "verify/types.h"

namespace ik::verify {

struct NamedCase {
  std::string name;
  Case c;
};

struct NamedCase3 {
  std::string name;
  Case3 c;
};

struct NamedJointsCase {
  std::string name;
  JointsCase c;
};

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_NAMED_CASE_H_
