#include "stop_signals.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <future>
#include <stdexcept>
#include <string>

namespace tipcast::cli {

namespace {

// Written by the handler, so lock-free atomics only (checked below) and plain file descriptors.
std::atomic<int> g_requests{0};
std::atomic<int> g_first_signal{0};
int g_wake_pipe[2] = {-1, -1};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free counter");

extern "C" void on_stop_signal(int sig) {
  const int saved_errno = errno;
  if (g_requests.fetch_add(1) >= 1) {
    // Second request: end now, as the default action would have the first time.
    std::signal(sig, SIG_DFL);
    std::raise(sig);  // pending until this handler returns (sig is blocked in it)
    errno = saved_errno;
    return;
  }
  g_first_signal.store(sig);
  const char byte = static_cast<char>(sig);
  [[maybe_unused]] const ssize_t n = write(g_wake_pipe[1], &byte, 1);
  errno = saved_errno;
}

sigset_t stop_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

// The mask the process was started with, before the block below.
sigset_t g_mask_at_start;

// An executable's .preinit_array runs before every shared library's constructor. OpenBLAS
// (OpenCV -> LAPACK -> BLAS) starts its worker threads in its constructor, and a thread
// inherits its creator's mask: blocked here, the stop signals stay blocked in those
// workers, so the kernel hands them only to the watcher, one after the other in the order
// they were sent. Unblocked, a worker could take the first request and run its handler
// only after the watcher had taken the second as the first (CI saw it once under load).
void block_stop_signals_before_libraries(int, char**, char**) {
  const sigset_t set = stop_set();
  pthread_sigmask(SIG_BLOCK, &set, &g_mask_at_start);
}

}  // namespace

extern "C" {
[[gnu::section(".preinit_array"), gnu::used]] void (*const tipcast_block_stop_signals)(int, char**, char**) =
    &block_stop_signals_before_libraries;
}

void restore_start_signal_mask() { pthread_sigmask(SIG_SETMASK, &g_mask_at_start, nullptr); }

void install_stop_signal_handlers() {
  if (g_wake_pipe[0] < 0 && pipe2(g_wake_pipe, O_CLOEXEC | O_NONBLOCK) != 0) {
    throw std::runtime_error(std::string("cannot create the signal pipe: ") + std::strerror(errno));
  }
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  action.sa_mask = stop_set();  // one handler at a time, whichever signal
  action.sa_flags = SA_RESTART;
  for (const int sig : {SIGINT, SIGTERM}) {
    if (sigaction(sig, &action, nullptr) != 0) {
      throw std::runtime_error(std::string("cannot handle signal ") + std::to_string(sig) + ": " + std::strerror(errno));
    }
  }
  // Blocked in this thread, and so in every thread tipcast starts after it: they never see
  // EINTR from a stop request. The watcher takes them (until it exists they wait pending),
  // and a library's thread that unblocked them runs the same handler.
  const sigset_t set = stop_set();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

int stop_signal_received() { return g_first_signal.load(); }

StopSignalWatcher::StopSignalWatcher(std::function<void(int)> on_stop) {
  std::promise<void> unblocked;
  std::future<void> ready = unblocked.get_future();
  thread_ = std::thread([this, on_stop = std::move(on_stop), &unblocked] {
    const sigset_t set = stop_set();
    pthread_sigmask(SIG_UNBLOCK, &set, nullptr);  // requests pending since start-up arrive now
    unblocked.set_value();  // from here a request is taken: the constructor returns
    pollfd fd{g_wake_pipe[0], POLLIN, 0};
    bool told = false;
    // Lives on after the request: a second one must still find an unblocked thread.
    while (!done_.load()) {
      if (!told && stop_signal_received() != 0) {
        told = true;
        on_stop(stop_signal_received());
      }
      if (fd.fd < 0) {
        usleep(100'000);
        continue;
      }
      // The handler's byte wakes this at once; the timeout only notices done_.
      if (poll(&fd, 1, 100) > 0) {
        char byte;
        while (read(fd.fd, &byte, 1) > 0) {
        }
      }
    }
  });
  ready.wait();
}

StopSignalWatcher::~StopSignalWatcher() {
  done_.store(true);
  thread_.join();
  // The teardown after it (nodes, plugins, exit) must still hear a request: this thread
  // takes them now, through the same handler (a second one still ends the process at once).
  const sigset_t set = stop_set();
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
}

}  // namespace tipcast::cli
