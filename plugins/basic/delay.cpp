// basic.delay: passes messages on `delay` seconds later. The only node through which a
// cycle in the graph is allowed: its output at time t depends on inputs before t.
//
//   in (type) --> [basic.delay] --> out (type)
#include "kinds.hpp"

namespace tipcast::basic {

namespace {

struct DelayParams {
  std::string type = "scalar";
  double delay = 0.001;  ///< s
  bool retime = false;

  static void describe(FieldList<DelayParams>& f) {
    f.field(&DelayParams::type, "type", "message type carried").choices(carried_type_names());
    f.field(&DelayParams::delay, "delay", "added to each message's delivery time").unit("s").range(1e-9, 1e6);
    f.field(&DelayParams::retime, "retime", "also add the delay to `t` (a z^-1 element) instead of only to t_avail");
  }
};

class Delay final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.params(params_, "delay");
    in_ = spec.input("in", MessageType::scalar);
  }
  void configure(ConfigureContext& ctx) override {
    // The port types follow the `type` parameter.
    type_enum_ = *message_type_from_name(params_.type);
    ctx.set_input_type(in_, type_enum_);
    out_ = ctx.add_output("out", type_enum_);
  }
  void process(Context& ctx) override {
    if (!ctx.has_input()) return;
    const Message& m = ctx.input();
    const Time d = seconds_to_time(params_.delay);
    ctx.publish(out_, params_.retime ? m.t + d : m.t, m.payload, ctx.now() + d);
  }

 private:
  InputPort in_;
  OutputPort out_;
  DelayParams params_;
  MessageType type_enum_ = MessageType::scalar;
};

}  // namespace

KindDescriptor delay_kind() {
  return kind<Delay>("basic.delay", "delays messages by a fixed time; breaks cycles in a graph", kKindBreaksCycles);
}

}  // namespace tipcast::basic
