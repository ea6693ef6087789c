// basic.decimator: keeps every `factor`-th message (the first, then every factor-th after).
//
//   in (type) --> [basic.decimator] --> out (type)
#include "kinds.hpp"

namespace tipcast::basic {

namespace {

struct DecimatorParams {
  std::string type = "scalar";
  std::int64_t factor = 10;

  static void describe(FieldList<DecimatorParams>& f) {
    f.field(&DecimatorParams::type, "type", "message type carried").choices(carried_type_names());
    f.field(&DecimatorParams::factor, "factor", "keep one message in `factor`").range(1, 1e9);
  }
};

class Decimator final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.params(params_, "decimator");
    in_ = spec.input("in", MessageType::scalar);
  }
  void configure(ConfigureContext& ctx) override {
    const MessageType type = *message_type_from_name(params_.type);
    ctx.set_input_type(in_, type);
    out_ = ctx.add_output("out", type);
  }
  void process(Context& ctx) override {
    const Message& m = ctx.input();
    if (count_++ % static_cast<std::uint64_t>(params_.factor) == 0) ctx.publish(out_, m.t, m.payload, m.t_avail);
  }

 private:
  InputPort in_;
  OutputPort out_;
  DecimatorParams params_;
  std::uint64_t count_ = 0;
};

}  // namespace

KindDescriptor decimator_kind() { return kind<Decimator>("basic.decimator", "keeps one message in N"); }

}  // namespace tipcast::basic
