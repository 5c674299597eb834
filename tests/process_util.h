// Test support: run real programs (the ikd server, the ik client) as child
// processes, with bounded waits, so integration tests exercise the binaries a
// user runs.
#ifndef IK_TESTS_PROCESS_UTIL_H_
#define IK_TESTS_PROCESS_UTIL_H_

#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace ik::testing {

// Absolute path of a built binary, e.g. BinaryPath("server/ikd"). Uses the
// IK_BINARY_DIR environment variable that CTest sets (see ik_test()).
std::string BinaryPath(const std::string& relative);

struct ProcessResult {
  int exit_code = -1;  // -1 when killed by a signal or timed out
  bool timed_out = false;
  std::string stdout_text;
  std::string stderr_text;
};

// Runs argv[0] with arguments argv[1..], feeding `stdin_text`, and waits at
// most `timeout` (then kills it with SIGKILL and sets timed_out).
ProcessResult RunProcess(
    const std::vector<std::string>& argv, const std::string& stdin_text = "",
    std::chrono::seconds timeout = std::chrono::seconds(60));

// The ikd under test is the built binary (BinaryPath("server/ikd")) unless
// the environment variable IK_IKD_IMAGE names a container image
// (tests/ecosystem/run_against_image.py sets it). Then each ikd runs in that
// image, `docker run --rm --network host --read-only --no-healthcheck
// --entrypoint ikd IMAGE ARGS`, with the test's own open-file limits. The
// host network keeps every client's real loopback source address (published
// ports would go through docker-proxy, which makes all clients one address),
// so per-address caps are tested as with the binary. On the host network a
// wildcard address would be reachable from outside the machine: an argument
// naming 0.0.0.0 or [::] throws std::invalid_argument. Each container
// carries the label kIkdContainerLabel.

// The image IK_IKD_IMAGE names, or empty when ikd runs as the built binary.
std::string IkdImage();

// "ikd.test=process_util": the label of every container IkdProcess and
// IkdCommand start, so a runner can find any left behind.
inline constexpr char kIkdContainerLabel[] = "ikd.test=process_util";

// The argv that runs ikd with `args`: the binary, or `docker run` of the
// image as above. For RunProcess (`ikd --help`, startup errors); a live
// server is an IkdProcess.
std::vector<std::string> IkdCommand(const std::vector<std::string>& args);

// A live `ikd` on ephemeral loopback ports, started in the constructor and
// stopped (SIGTERM, then SIGKILL after 10 s) in the destructor; a container
// under IK_IKD_IMAGE (see above), removed with `docker rm -f` once stopped.
class IkdProcess {
 public:
  // Runs ikd with `extra_args`, plus --listen 127.0.0.1:0,
  // --metrics-listen 127.0.0.1:0 and --http-listen 127.0.0.1:0 unless
  // `extra_args` sets them. Waits up to 20 s for the startup line (60 s for
  // a container: the vfs storage driver copies the image's files first).
  explicit IkdProcess(const std::vector<std::string>& extra_args = {});
  ~IkdProcess();
  IkdProcess(const IkdProcess&) = delete;
  IkdProcess& operator=(const IkdProcess&) = delete;

  bool ok() const { return !grpc_address_.empty(); }
  // "127.0.0.1:PORT"
  const std::string& grpc_address() const { return grpc_address_; }
  // "127.0.0.1:PORT", empty when metrics are disabled.
  const std::string& metrics_address() const { return metrics_address_; }
  // "127.0.0.1:PORT" of the HTTP/JSON gateway, empty when disabled.
  const std::string& http_address() const { return http_address_; }
  // ikd's process id as this machine sees it (in a container, the
  // container's main process, from `docker inspect`): for /proc/PID reads
  // and kill().
  pid_t pid() const { return pid_; }

  // Sends `signal` and waits up to `timeout` for the exit; returns the exit
  // code (-1 for a signal death or time-out; in a container a signal death
  // is 128 + the signal, as `docker run` reports it, and SIGKILL is
  // `docker rm -f`). Collects the remaining stderr.
  int Stop(int signal, std::chrono::seconds timeout = std::chrono::seconds(10));
  // Everything ikd wrote to stderr so far (complete after Stop()).
  const std::string& stderr_text() const { return stderr_text_; }

 private:
  void DrainStderr(bool until_eof);

  pid_t pid_ = -1;
  // The process this object started and waits for: ikd itself, or the
  // `docker run` client of container_.
  pid_t child_pid_ = -1;
  // The container's name, empty when ikd runs as the built binary.
  std::string container_;
  int stderr_fd_ = -1;
  std::string grpc_address_;
  std::string metrics_address_;
  std::string http_address_;
  std::string stderr_text_;
};

struct HttpResponse {
  int status = 0;       // 0 when the request failed (no connection, no answer)
  std::string headers;  // the status line and header lines, as received
  std::string body;
};

// One HTTP/1.0 request to http://address/path over a plain TCP socket (10 s
// receive timeout). A non-empty `body` is sent with `content_type`.
HttpResponse HttpRequest(const std::string& address, const std::string& method,
                         const std::string& path, const std::string& body = "",
                         const std::string& content_type = "application/json");

// The value of header `name` (case-insensitive) in `response`, or empty.
std::string HeaderValue(const HttpResponse& response, const std::string& name);

// GET http://address/path over a plain TCP socket; returns the body, or an
// empty string on any failure (with `status` set to 0).
std::string HttpGet(const std::string& address, const std::string& path,
                    int* status = nullptr);

// POST `body` (application/json) to http://address/path; returns the
// response body, `status` as for HttpGet.
std::string HttpPost(const std::string& address, const std::string& path,
                     const std::string& body, int* status = nullptr);

// One scrape of http://address/metrics: sample (name with labels as exposed,
// labels sorted by prometheus-cpp) -> value. Empty when the scrape failed;
// `status` (when given) gets the HTTP status, 0 on failure.
using Samples = std::map<std::string, double>;
Samples ScrapeMetrics(const std::string& metrics_address,
                      int* status = nullptr);

// The value of `key` in `samples`, 0 when absent.
double SampleValue(const Samples& samples, const std::string& key);

}  // namespace ik::testing

#endif  // IK_TESTS_PROCESS_UTIL_H_
