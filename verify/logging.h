// Keeps Ceres' logging (glog) quiet and out of the file system.
#ifndef IK_VERIFY_LOGGING_H_
#define IK_VERIFY_LOGGING_H_

namespace ik::verify {

// Initialises glog once per process (later calls only change the level):
// logs go to stderr, never to files in /tmp, and everything below FATAL is
// dropped unless `verbose` (then INFO and up, with VLOG(1)). Safe to call
// when the program already initialised glog. `program_name` is argv[0] or any
// label; it must outlive the process.
void InitLogging(const char* program_name, bool verbose = false);

}  // namespace ik::verify

#endif  // IK_VERIFY_LOGGING_H_
