// Test support: child processes with bounded waits (ikd as the binary or in
// its container image), and a tiny HTTP GET.
#include "tests/process_util.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace ik::testing {
namespace {

using Clock = std::chrono::steady_clock;

pid_t Spawn(const std::vector<std::string>& argv, int stdin_fd, int stdout_fd,
            int stderr_fd) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  dup2(stdin_fd, STDIN_FILENO);
  dup2(stdout_fd, STDOUT_FILENO);
  dup2(stderr_fd, STDERR_FILENO);
  for (int fd = 3; fd < 1024; ++fd) close(fd);
  std::vector<char*> args;
  for (const std::string& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // execvp: `docker` is found on the PATH; a path with a slash runs as is.
  execvp(args[0], args.data());
  _exit(127);
}

// Waits for `pid` until `deadline`; returns the exit code, -1 for a signal,
// or -2 if still running at the deadline.
int WaitUntil(pid_t pid, Clock::time_point deadline) {
  while (true) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (r < 0) return -1;
    if (Clock::now() >= deadline) return -2;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

constexpr std::chrono::seconds kBinaryStartupTimeout{20};
constexpr std::chrono::seconds kContainerStartupTimeout{60};
constexpr std::chrono::seconds kDockerCommandTimeout{60};

// "--ulimit nofile=SOFT:HARD" of this process, so ikd in a container starts
// with the descriptor limits it would have as a child of the test (dockerd's
// own would otherwise apply).
std::vector<std::string> SameOpenFileLimit() {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0 ||
      limit.rlim_cur == RLIM_INFINITY || limit.rlim_max == RLIM_INFINITY) {
    return {};
  }
  return {"--ulimit", "nofile=" + std::to_string(limit.rlim_cur) + ":" +
                          std::to_string(limit.rlim_max)};
}

// ikd with `args` (see IkdCommand), in a container named `container_name`
// when one is given.
std::vector<std::string> IkdArgv(const std::vector<std::string>& args,
                                 const std::string& container_name) {
  const std::string image = IkdImage();
  if (image.empty()) {
    std::vector<std::string> argv = {BinaryPath("server/ikd")};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }
  for (const std::string& arg : args) {
    if (arg.find("0.0.0.0") != std::string::npos ||
        arg.find("[::]") != std::string::npos) {
      throw std::invalid_argument(
          "ikd in a container shares the host network here: refusing the "
          "wildcard address in '" +
          arg + "' (use 127.0.0.1)");
    }
  }
  // --no-healthcheck: on the host network the image's HEALTHCHECK would ask
  // whatever listens on the host's 127.0.0.1:50051.
  std::vector<std::string> argv = {
      "docker",           "run",     "--rm",
      "--network",        "host",    "--read-only",
      "--no-healthcheck", "--label", kIkdContainerLabel};
  if (!container_name.empty()) {
    argv.insert(argv.end(), {"--name", container_name});
  }
  const std::vector<std::string> limit = SameOpenFileLimit();
  argv.insert(argv.end(), limit.begin(), limit.end());
  argv.insert(argv.end(), {"--entrypoint", "ikd", image});
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

// A name no other IkdProcess of this or another test process uses.
std::string NewContainerName() {
  static std::atomic<int> next{0};
  return "ikd-test-" + std::to_string(getpid()) + "-" + std::to_string(next++);
}

// The host's process id of `container`'s main process, -1 when unknown.
pid_t ContainerPid(const std::string& container) {
  const ProcessResult inspect =
      RunProcess({"docker", "inspect", "--format", "{{.State.Pid}}", container},
                 "", kDockerCommandTimeout);
  const long pid = std::atol(inspect.stdout_text.c_str());
  return inspect.exit_code == 0 && pid > 0 ? static_cast<pid_t>(pid) : -1;
}

// Kills and removes `container` (nothing when it is gone already).
void RemoveContainer(const std::string& container) {
  RunProcess({"docker", "rm", "--force", container}, "", kDockerCommandTimeout);
}

}  // namespace

std::string IkdImage() {
  const char* image = std::getenv("IK_IKD_IMAGE");
  return image ? image : "";
}

std::vector<std::string> IkdCommand(const std::vector<std::string>& args) {
  return IkdArgv(args, "");
}

std::string BinaryPath(const std::string& relative) {
  const char* dir = std::getenv("IK_BINARY_DIR");
  return std::string(dir ? dir : ".") + "/" + relative;
}

ProcessResult RunProcess(const std::vector<std::string>& argv,
                         const std::string& stdin_text,
                         std::chrono::seconds timeout) {
  int in[2], out[2], err[2];
  if (pipe(in) || pipe(out) || pipe(err)) throw std::runtime_error("pipe");
  const pid_t pid = Spawn(argv, in[0], out[1], err[1]);
  close(in[0]);
  close(out[1]);
  close(err[1]);
  // Feed stdin from a thread so a large input cannot deadlock with output.
  std::thread feeder([fd = in[1], &stdin_text] {
    signal(SIGPIPE, SIG_IGN);
    std::size_t written = 0;
    while (written < stdin_text.size()) {
      const ssize_t n =
          write(fd, stdin_text.data() + written, stdin_text.size() - written);
      if (n <= 0) break;
      written += static_cast<std::size_t>(n);
    }
    close(fd);
  });
  ProcessResult result;
  const auto deadline = Clock::now() + timeout;
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.stdout_text, &result.stderr_text};
  int open_fds = 2;
  char buffer[65536];
  while (open_fds > 0 && Clock::now() < deadline) {
    if (poll(fds, 2, 50) <= 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP))) continue;
      const ssize_t n = read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<std::size_t>(n));
      } else {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  int code = WaitUntil(pid, deadline);
  if (code == -2) {
    kill(pid, SIGKILL);
    WaitUntil(pid, Clock::now() + std::chrono::seconds(5));
    result.timed_out = true;
    code = -1;
  }
  for (pollfd& p : fds) {
    if (p.fd >= 0) close(p.fd);
  }
  feeder.join();
  result.exit_code = code;
  return result;
}

IkdProcess::IkdProcess(const std::vector<std::string>& extra_args) {
  std::vector<std::string> args;
  const auto given = [&extra_args](const char* flag) {
    return std::find(extra_args.begin(), extra_args.end(), flag) !=
           extra_args.end();
  };
  for (const char* flag : {"--listen", "--metrics-listen", "--http-listen"}) {
    if (!given(flag)) args.insert(args.end(), {flag, "127.0.0.1:0"});
  }
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  if (!IkdImage().empty()) container_ = NewContainerName();
  const std::vector<std::string> argv = IkdArgv(args, container_);
  int err[2];
  if (pipe(err)) throw std::runtime_error("pipe");
  const int devnull = open("/dev/null", O_RDWR);
  child_pid_ = Spawn(argv, devnull, devnull, err[1]);
  if (container_.empty()) pid_ = child_pid_;
  close(devnull);
  close(err[1]);
  stderr_fd_ = err[0];
  fcntl(stderr_fd_, F_SETFL, O_NONBLOCK);
  // The startup line: "ikd listening grpc=HOST:PORT metrics=HOST:PORT|off
  // tls=... http=HOST:PORT|off".
  const std::regex line(R"(ikd listening grpc=(\S+) metrics=(\S+))");
  const auto deadline =
      Clock::now() +
      (container_.empty() ? kBinaryStartupTimeout : kContainerStartupTimeout);
  while (Clock::now() < deadline) {
    DrainStderr(false);
    std::smatch match;
    if (std::regex_search(stderr_text_, match, line)) {
      if (!container_.empty()) pid_ = ContainerPid(container_);
      if (pid_ < 0) {
        stderr_text_ +=
            "\n(no process id from docker inspect " + container_ + ")\n";
        return;
      }
      grpc_address_ = match[1];
      metrics_address_ = match[2] == "off" ? "" : std::string(match[2]);
      std::smatch http;
      if (std::regex_search(stderr_text_, http, std::regex(R"( http=(\S+))")) &&
          http[1] != "off") {
        http_address_ = http[1];
      }
      return;
    }
    int status;
    if (waitpid(child_pid_, &status, WNOHANG) == child_pid_) {
      child_pid_ = -1;
      pid_ = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

IkdProcess::~IkdProcess() {
  Stop(SIGTERM);
  if (stderr_fd_ >= 0) close(stderr_fd_);
}

void IkdProcess::DrainStderr(bool until_eof) {
  char buffer[4096];
  while (true) {
    const ssize_t n = read(stderr_fd_, buffer, sizeof buffer);
    if (n > 0) {
      stderr_text_.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EAGAIN && until_eof) {
      pollfd p{stderr_fd_, POLLIN, 0};
      if (poll(&p, 1, 1000) > 0) continue;
    }
    return;
  }
}

int IkdProcess::Stop(int signal, std::chrono::seconds timeout) {
  if (child_pid_ <= 0) {
    // Even a `docker run` that ended (or was never waited for) may leave a
    // container that is still being created or removed.
    if (!container_.empty()) RemoveContainer(container_);
    container_.clear();
    return -1;
  }
  // `docker run` passes every catchable signal on to ikd; SIGKILL would end
  // only the client and leave ikd running.
  if (!container_.empty() && signal == SIGKILL) {
    RemoveContainer(container_);
  } else {
    kill(child_pid_, signal);
  }
  int code = WaitUntil(child_pid_, Clock::now() + timeout);
  if (code == -2) {
    if (!container_.empty()) RemoveContainer(container_);
    kill(child_pid_, SIGKILL);
    WaitUntil(child_pid_, Clock::now() + std::chrono::seconds(5));
    code = -1;
  }
  if (!container_.empty()) RemoveContainer(container_);
  container_.clear();
  child_pid_ = -1;
  pid_ = -1;
  DrainStderr(true);
  return code;
}

HttpResponse HttpRequest(const std::string& address, const std::string& method,
                         const std::string& path, const std::string& body,
                         const std::string& content_type) {
  HttpResponse result;
  const std::size_t colon = address.rfind(':');
  if (colon == std::string::npos) return result;
  const std::string host = address.substr(0, colon);
  const int port = std::atoi(address.c_str() + colon + 1);
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return result;
  timeval tv{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, host.c_str(), &addr.sin_addr);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return result;
  }
  std::string request = method + " " + path + " HTTP/1.0\r\nHost: " + address +
                        "\r\nConnection: close\r\n";
  if (!body.empty() || method == "POST") {
    request += "Content-Type: " + content_type +
               "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  }
  request += "\r\n" + body;
  std::size_t written = 0;
  while (written < request.size()) {
    const ssize_t n = send(fd, request.data() + written,
                           request.size() - written, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may answer (413) before reading it all
    written += static_cast<std::size_t>(n);
  }
  std::string response;
  char buffer[65536];
  ssize_t n;
  while ((n = read(fd, buffer, sizeof buffer)) > 0) {
    response.append(buffer, static_cast<std::size_t>(n));
  }
  close(fd);
  const std::size_t end_of_headers = response.find("\r\n\r\n");
  if (end_of_headers == std::string::npos ||
      response.compare(0, 5, "HTTP/") != 0) {
    return result;
  }
  result.status = std::atoi(response.c_str() + response.find(' ') + 1);
  result.headers = response.substr(0, end_of_headers + 2);
  result.body = response.substr(end_of_headers + 4);
  return result;
}

std::string HeaderValue(const HttpResponse& response, const std::string& name) {
  const auto lower = [](std::string text) {
    for (char& c : text) c = static_cast<char>(std::tolower(c));
    return text;
  };
  const std::string headers = lower(response.headers);
  const std::string key = "\r\n" + lower(name) + ":";
  const std::size_t at = headers.find(key);
  if (at == std::string::npos) return "";
  std::size_t begin = at + key.size();
  const std::size_t end = response.headers.find("\r\n", begin);
  while (begin < end && response.headers[begin] == ' ') ++begin;
  return response.headers.substr(begin, end - begin);
}

std::string HttpGet(const std::string& address, const std::string& path,
                    int* status) {
  HttpResponse response = HttpRequest(address, "GET", path);
  if (status) *status = response.status;
  return response.status == 0 ? "" : std::move(response.body);
}

std::string HttpPost(const std::string& address, const std::string& path,
                     const std::string& body, int* status) {
  HttpResponse response = HttpRequest(address, "POST", path, body);
  if (status) *status = response.status;
  return response.status == 0 ? "" : std::move(response.body);
}

Samples ScrapeMetrics(const std::string& metrics_address, int* status) {
  int http_status = 0;
  const std::string body = HttpGet(metrics_address, "/metrics", &http_status);
  if (status) *status = http_status;
  Samples samples;
  if (http_status != 200) return samples;
  std::istringstream lines(body);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t space = line.rfind(' ');
    if (space == std::string::npos) continue;
    samples[line.substr(0, space)] =
        std::strtod(line.c_str() + space + 1, nullptr);
  }
  return samples;
}

double SampleValue(const Samples& samples, const std::string& key) {
  const auto it = samples.find(key);
  return it == samples.end() ? 0.0 : it->second;
}

}  // namespace ik::testing
