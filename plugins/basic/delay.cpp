// basic.delay: passes messages on `delay` seconds later. The only node through which a
// cycle in the graph is allowed: its output at time t depends on inputs before t.
//
//   in (type) --> [basic.delay] --> out (type)
#include "kinds.hpp"

namespace tipcast::basic {

namespace {

class Delay final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.param(type_, "type", "scalar", "message type carried").choices(carried_type_names());
    spec.param(delay_, "delay", 0.001, "added to each message's delivery time").unit("s").range(1e-9, 1e6);
    spec.param(retime_, "retime", false, "also add the delay to `t` (a z^-1 element) instead of only to t_avail");
    in_ = spec.input("in", MessageType::scalar);
  }
  void configure(ConfigureContext& ctx) override {
    // The port types follow the `type` parameter.
    type_enum_ = *message_type_from_name(type_.get());
    ctx.set_input_type(in_, type_enum_);
    out_ = ctx.add_output("out", type_enum_);
  }
  void process(Context& ctx) override {
    if (!ctx.has_input()) return;
    const Message& m = ctx.input();
    const Time d = seconds_to_time(delay_);
    ctx.publish(out_, retime_ ? m.t + d : m.t, m.payload, ctx.now() + d);
  }

 private:
  InputPort in_;
  OutputPort out_;
  Param<std::string> type_;
  Param<double> delay_;
  Param<bool> retime_;
  MessageType type_enum_ = MessageType::scalar;
};

}  // namespace

KindDescriptor delay_kind() {
  return kind<Delay>("basic.delay", "delays messages by a fixed time; breaks cycles in a graph", kKindBreaksCycles);
}

}  // namespace tipcast::basic
