// Stop signals through a self-pipe: the handler only write()s, which is
// async-signal-safe, so it may run on whichever thread the kernel picks.
#include "server/stop_signal.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>

namespace ik::server {
namespace {

int stop_pipe[2] = {-1, -1};

void OnStopSignal(int signal_number) {
  const int saved_errno = errno;
  const unsigned char byte = static_cast<unsigned char>(signal_number);
  [[maybe_unused]] const ssize_t n = write(stop_pipe[1], &byte, 1);
  errno = saved_errno;
}

sigset_t StopSignals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  return signals;
}

}  // namespace

void InstallStopSignalHandlers() {
  if (pipe2(stop_pipe, O_CLOEXEC) != 0) return;
  fcntl(stop_pipe[1], F_SETFL, O_NONBLOCK);
  struct sigaction action = {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  // Threads started from here on inherit the block, so once
  // WaitForStopSignal unblocks its own thread the kernel delivers there.
  // Under TSan this is what makes SIGTERM work at all: TSan defers a signal
  // until its thread next leaves intercepted code, which a gRPC thread parked
  // in absl's raw futex wait may never do. Threads a library started earlier
  // may still take the signal, and the self-pipe handles that as before.
  const sigset_t signals = StopSignals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
}

void RequestFailureStop() { OnStopSignal(kFailureStop); }

int WaitForStopSignal() {
  // A signal that arrived while blocked is pending and is delivered here.
  const sigset_t signals = StopSignals();
  pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);
  // poll() first because SA_RESTART never restarts it: under TSan, which runs
  // the handler only when the interrupted call returns, a restarted read()
  // would never return.
  pollfd readable{stop_pipe[0], POLLIN, 0};
  while (poll(&readable, 1, -1) < 0 && errno == EINTR) {
  }
  unsigned char byte = 0;
  while (read(stop_pipe[0], &byte, 1) < 0 && errno == EINTR) {
  }
  return byte;
}

}  // namespace ik::server
