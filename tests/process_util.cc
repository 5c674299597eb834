// Test support: child processes with bounded waits, and a tiny HTTP GET.
#include "tests/process_util.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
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
  execv(args[0], args.data());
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

}  // namespace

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
  std::vector<std::string> argv = {BinaryPath("server/ikd")};
  const auto given = [&extra_args](const char* flag) {
    return std::find(extra_args.begin(), extra_args.end(), flag) !=
           extra_args.end();
  };
  for (const char* flag : {"--listen", "--metrics-listen", "--http-listen"}) {
    if (!given(flag)) argv.insert(argv.end(), {flag, "127.0.0.1:0"});
  }
  argv.insert(argv.end(), extra_args.begin(), extra_args.end());
  int err[2];
  if (pipe(err)) throw std::runtime_error("pipe");
  const int devnull = open("/dev/null", O_RDWR);
  pid_ = Spawn(argv, devnull, devnull, err[1]);
  close(devnull);
  close(err[1]);
  stderr_fd_ = err[0];
  fcntl(stderr_fd_, F_SETFL, O_NONBLOCK);
  // The startup line: "ikd listening grpc=HOST:PORT metrics=HOST:PORT|off
  // tls=... http=HOST:PORT|off".
  const std::regex line(R"(ikd listening grpc=(\S+) metrics=(\S+))");
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < deadline) {
    DrainStderr(false);
    std::smatch match;
    if (std::regex_search(stderr_text_, match, line)) {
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
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

IkdProcess::~IkdProcess() {
  if (pid_ > 0) Stop(SIGTERM);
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
  if (pid_ <= 0) return -1;
  kill(pid_, signal);
  int code = WaitUntil(pid_, Clock::now() + timeout);
  if (code == -2) {
    kill(pid_, SIGKILL);
    WaitUntil(pid_, Clock::now() + std::chrono::seconds(5));
    code = -1;
  }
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
