// glog set-up for the verifier's programs and tests.
#include "verify/logging.h"

#include <mutex>

#include "glog/logging.h"

namespace ik::verify {

void InitLogging(const char* program_name, bool verbose) {
  static std::once_flag once;
  FLAGS_logtostderr = true;
  // Ceres reports an abandoned start ("consecutive invalid steps") as an
  // ERROR; for a multi-start verifier that is routine, not news.
  FLAGS_minloglevel = verbose ? google::GLOG_INFO : google::GLOG_FATAL;
  FLAGS_v = verbose ? 1 : 0;
  std::call_once(once, [program_name] {
    if (!google::IsGoogleLoggingInitialized()) {
      google::InitGoogleLogging(program_name);
    }
  });
}

}  // namespace ik::verify
