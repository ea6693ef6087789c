// odometry.quadrature: counts from raw samples of an incremental encoder's A and B channels,
// decoded X1, X2 (D.10 uses the NI counter's X2 mode) or X4 (section 3.3.1, Appendix D.10).
//
//   ab (count) --> [odometry.quadrature] --> count (count)  decoded count, one per sample
//
// Each `ab` sample carries the channels' levels: bit 0 channel A, bit 1 channel B (A leads B
// turning forward). The decoding is tipcast::odometry::QuadratureDecoder
// (tipcast/odometry/encoder.hpp). A value outside 0-3 and a sample where both channels
// changed at once (sampled too slowly to tell the direction) are dropped and counted
// (`dropped`), with a warning (Context::warn) the first time for each reason; the count keeps its value. Feed `count` to
// odometry.encoder with counts_per_rev for the chosen decoding (X4 gives four counts per
// cycle, X2 two, X1 one).
#include <optional>
#include <set>
#include <string>

#include "kinds.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/odometry/encoder.hpp"

namespace tipcast::odometry {

namespace {

struct QuadratureParams {
  std::string decoding = "X2";

  static void describe(FieldList<QuadratureParams>& f) {
    f.field(&QuadratureParams::decoding, "decoding", "X1: one count per cycle, X2: both edges of A (D.10), X4: every edge")
        .choices({"X1", "X2", "X4"});
  }
};

class QuadratureNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    ab_in_ = spec.input("ab", MessageType::count).describe("channel levels: bit 0 A, bit 1 B");
    count_out_ = spec.output("count", MessageType::count, "decoded count");
    spec.params(params_, "quadrature decoding");
  }

  void configure(ConfigureContext&) override {
    const std::string& d = params_.decoding;
    decoder_.emplace(d == "X1" ? Decoding::x1 : d == "X2" ? Decoding::x2 : Decoding::x4);
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    const std::int64_t v = m.as<Count>().count;
    if (v < 0 || v > 3) {
      drop(ctx, "quadrature: a channel sample outside 0-3 (dropped and counted)");
      return;
    }
    const std::uint64_t illegal = decoder_->illegal_transitions();
    const std::int64_t c = decoder_->add((v & 1) != 0, (v & 2) != 0);
    if (decoder_->illegal_transitions() != illegal) {
      drop(ctx, "quadrature: both channels changed between two samples (sampled too slowly; dropped and counted)");
      return;
    }
    ctx.publish(count_out_, m.t, Count{c}, m.t_avail);
  }

 private:
  void drop(Context& ctx, const char* why) {
    ctx.count_drop();
    if (reported_.insert(why).second) ctx.warn(why);
  }

  InputPort ab_in_;
  OutputPort count_out_;
  QuadratureParams params_;
  std::optional<QuadratureDecoder> decoder_;
  std::set<std::string> reported_;  ///< the reasons warned about
};

}  // namespace

KindDescriptor quadrature_kind() {
  return kind<QuadratureNode>("odometry.quadrature", "encoder counts from raw A/B channel samples, X1, X2 or X4 decoding");
}

}  // namespace tipcast::odometry
