// Test-only plugin (kind sigthreads.pass): a library that, like OpenBLAS, starts threads when
// it is loaded, each with every signal unblocked and the default disposition in force. A
// process-directed SIGINT or SIGTERM may then be handed to one of them by the kernel: the
// run must stop cleanly all the same (tests/cli/signals_test.cpp). Built into
// build/tests/cli_fixtures/, never into build/lib/tipcast/.
#include <pthread.h>
#include <unistd.h>

#include <csignal>
#include <thread>

#include "tipcast/sdk/plugin.hpp"

namespace {

using namespace tipcast;

// Several, so that a thread of theirs is the kernel's likely pick for a signal.
constexpr int kLibraryThreads = 8;

[[maybe_unused]] const bool kThreadsStarted = [] {
  for (int i = 0; i < kLibraryThreads; ++i) {
    std::thread([] {
      sigset_t none;
      sigemptyset(&none);
      pthread_sigmask(SIG_SETMASK, &none, nullptr);
      for (;;) pause();
    }).detach();
  }
  return true;
}();

/// in (scalar) --> out (scalar), unchanged.
class Pass final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::scalar);
    out_ = spec.output("out", MessageType::scalar);
  }
  void process(Context& ctx) override {
    if (ctx.is(in_)) ctx.publish(out_, ctx.input().t, ctx.input().payload);
  }

 private:
  InputPort in_;
  OutputPort out_;
};

const KindDescriptor kKinds[] = {
    kind<Pass>("sigthreads.pass", "forwards a scalar; its library starts threads with every signal unblocked"),
};

}  // namespace

TIPCAST_PLUGIN("sigthreads", "1.0.0", kKinds)
