// SIGINT and SIGTERM as a clean stop request, whichever thread the kernel hands them to.
//
// The signals are blocked before any shared library's constructor runs (the executable's
// .preinit_array), so the threads a library starts there (OpenBLAS does, pulled in by
// OpenCV) block them too, and so does every thread tipcast starts: only the watcher takes
// them, in the order they were sent. The process-wide handler, which is async-signal-safe,
// only counts the request and writes a byte to a pipe; the watcher thread reads the pipe
// and asks the runtime to stop. The second request ends the process
// at once with the conventional status (killed by that signal: 130 for SIGINT, 143 for
// SIGTERM), for a user whose flush takes too long.
#pragma once

#include <atomic>
#include <functional>
#include <thread>

namespace tipcast::cli {

/// Installs the handlers for SIGINT and SIGTERM. SIGINT is handled even when it was
/// inherited as ignored (a non-interactive shell starts `cmd &` so): a user stopping a
/// background run with `kill -INT` means it. Call before any plugin is loaded.
void install_stop_signal_handlers();

/// For the commands other than `run`, which keep the default actions: unblocks the stop
/// signals in the calling thread as they were when the process started (the library
/// threads started before main keep them blocked, so the kernel hands them to this one).
void restore_start_signal_mask();

/// The signal of the first stop request, 0 while there is none.
int stop_signal_received();

/// Calls `on_stop(signal)` on a thread of its own, once, when a stop request arrives while
/// it lives (or has arrived before it was made). Once constructed it takes the requests; once
/// destroyed, the thread that destroyed it does (the handler still counts them).
class StopSignalWatcher {
 public:
  explicit StopSignalWatcher(std::function<void(int)> on_stop);
  ~StopSignalWatcher();
  StopSignalWatcher(const StopSignalWatcher&) = delete;
  StopSignalWatcher& operator=(const StopSignalWatcher&) = delete;

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace tipcast::cli
