// vision.led_tracker: tip deflection from the frames of the camera at the beam's root that
// looks at the tip LED (thesis sections 3.2.4, 3.2.6, 5.7.1, Appendix D.4).
//
//   image (image) --> [vision.led_tracker] --> deflection (scalar)  w = (x_rest - column) / px_per_m, m
//                                          --> column     (scalar)  LED column, sub-pixel px
//                                          --> row        (scalar)  LED row, sub-pixel px
//                                          --> rate       (scalar)  dw/dt from the streak and heading, m/s
//                                          --> found      (scalar)  1 per frame with a fix, 0 per miss
//
// The algorithm (background by opening, Otsu, components, area filter, sub-pixel centroid,
// 100 x 20 window predicted from the last position and velocity with a full-frame fallback,
// the spot placed within a blurred streak by the heading) is tipcast::vision::LedTracker,
// documented in tipcast/vision/led_tracker.hpp.
//
// Every output carries the frame's `t` (mid-exposure) and `t_avail` (its arrival). `rate` is
// published only when the heading is known (a fix in the previous max_prediction_gap s).
// A frame without a spot publishes found = 0 and nothing else, and is counted in the node's
// `dropped`; so is a bad frame (empty, not 8-bit single-channel), with an event the first time.
// The end of the run publishes an event with the counts (frames, fixes, misses, bad frames,
// window hits, full-frame searches).
//
// x_rest: given (`x_rest`, px; the rig's default 215), or with `learn_rest: true` learned as
// the mean column of the first `rest_frames` consecutive fixes that all lie within
// +-`rest_tolerance` px of that mean (a miss restarts the run). Until it is learned, no
// deflection is published (column, row and found are); an event reports the learned value.
//
// Saying why nothing is published (each once, by Context::warn: an event, a log line and the
// node's `warnings` in the summary):
//   - learn_rest and no still run within `rest_timeout` s of the first frame: "rest column not
//     learned after ... s" (no deflection until it is; set x_rest);
//   - no fix for `lost_after` s (since the first frame or the last fix): "LED not found for
//     ... s" (said again after each fix that ends such a spell, the same text);
//   - the end of the run with frames but not one fix ("LED not found in any frame of the
//     run"), or with learn_rest never learned ("rest column not learned in the whole run").
// The misses themselves are counted in `dropped`, as before.
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "kinds.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/image.hpp"
#include "tipcast/vision/led_tracker.hpp"

namespace tipcast::vision {

namespace {

/// A parameter's value as a user wrote it ("5", "0.5").
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// The node's own parameters (the tracker's are LedTrackerParams).
struct LedTrackerNodeParams {
  double px_per_m = 2602.0;
  double x_rest = 215.0;
  bool learn_rest = false;
  int rest_frames = 30;
  double rest_tolerance = 0.5;
  double rest_timeout = 5.0;
  double lost_after = 1.0;

  static void describe(FieldList<LedTrackerNodeParams>& f) {
    using P = LedTrackerNodeParams;
    f.field(&P::px_per_m, "px_per_m", "image scale at the tip (26.02 px/cm, section 3.2.4)").unit("px/m").range(1, 1e7).runtime();
    f.field(&P::x_rest, "x_rest", "LED column at zero deflection (D.4 uses 407 on its 640-wide frame)").unit("px").range(-1e5, 1e5).runtime();
    f.field(&P::learn_rest, "learn_rest", "learn x_rest from the first still run of fixes instead");
    f.field(&P::rest_frames, "rest_frames", "learn_rest: consecutive fixes forming a still run").range(2, 100000);
    f.field(&P::rest_tolerance, "rest_tolerance", "learn_rest: largest distance of a still run's fixes from their mean").unit("px").range(1e-6, 1e4);
    f.field(&P::rest_timeout, "rest_timeout", "learn_rest: a warning when x_rest is not learned this long after the first frame").unit("s").range(1e-3, 1e6);
    f.field(&P::lost_after, "lost_after", "a warning when no frame has had a fix for this long").unit("s").range(1e-3, 1e6);
  }
};

class LedTrackerNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    image_in_ = spec.input("image", MessageType::image).describe("tip-LED camera frame, 8-bit grey, t mid-exposure");
    deflection_out_ = spec.output("deflection", MessageType::scalar, "tip deflection w = (x_rest - column) / px_per_m, m");
    column_out_ = spec.output("column", MessageType::scalar, "LED column, sub-pixel, px");
    row_out_ = spec.output("row", MessageType::scalar, "LED row, sub-pixel, px");
    rate_out_ = spec.output("rate", MessageType::scalar, "tip deflection rate from the streak length and heading, m/s");
    found_out_ = spec.output("found", MessageType::scalar, "1 for a frame with a fix, 0 for a miss");
    spec.params(node_, "LED tracker node");
    spec.params(tracker_params_, "LED tracker");
  }

  void configure(ConfigureContext&) override {
    try {
      tracker_.emplace(tracker_params_);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
    learner_.emplace(node_.rest_frames, node_.rest_tolerance);
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    if (!first_frame_) first_frame_ = m.t;
    const LedFix fix = tracker_->track(m.as<Image>().mat(), time_to_seconds(m.t));
    if (fix.status == LedStatus::bad_image) {
      ctx.count_drop();
      if (!reported_bad_) {
        const cv::Mat& mat = m.as<Image>().mat();
        ctx.event(std::string("led_tracker: frames must be 8-bit single-channel, got ")
                      .append(mat.empty() ? std::string("an empty image")
                                          : std::string("OpenCV type ").append(std::to_string(mat.type())))
                      .append(" (dropped and counted)"));
        reported_bad_ = true;
      }
      return;
    }
    if (fix.status == LedStatus::no_spot) {
      ctx.count_drop();
      learner_->miss();
      ctx.publish(found_out_, m.t, Scalar{0.0}, m.t_avail);
      const Time since = last_fix_ ? *last_fix_ : *first_frame_;
      if (!lost_warned_ && time_to_seconds(m.t - since) >= node_.lost_after) {
        lost_warned_ = true;
        ctx.warn(lost_text());
      }
      check_rest(ctx, m.t);
      return;
    }
    last_fix_ = m.t;
    lost_warned_ = false;
    ctx.publish(found_out_, m.t, Scalar{1.0}, m.t_avail);
    ctx.publish(column_out_, m.t, Scalar{fix.column}, m.t_avail);
    ctx.publish(row_out_, m.t, Scalar{fix.row}, m.t_avail);
    if (fix.column_rate) ctx.publish(rate_out_, m.t, Scalar{-*fix.column_rate / node_.px_per_m}, m.t_avail);
    std::optional<double> rest = node_.x_rest;
    if (node_.learn_rest) {
      const bool known = learner_->rest().has_value();
      rest = learner_->add(fix.column);
      if (rest && !known) ctx.event(std::string("led_tracker: learned x_rest = ").append(std::to_string(*rest)).append(" px"));
    }
    if (rest) ctx.publish(deflection_out_, m.t, Scalar{(*rest - fix.column) / node_.px_per_m}, m.t_avail);
    else check_rest(ctx, m.t);
  }

  void finish(Context& ctx) override {
    const LedTrackerStats& s = tracker_->stats();
    if (s.frames > s.bad_images && s.found == 0) {
      if (!lost_warned_) ctx.warn(lost_text(true));
    } else if (node_.learn_rest && s.found > 0 && !learner_->rest() && !rest_warned_) {
      ctx.warn(rest_text(true));
    }
    ctx.event(std::string("led_tracker: ") + std::to_string(s.frames) + " frames, " + std::to_string(s.found) + " fixes, " +
              std::to_string(s.misses) + " misses, " + std::to_string(s.bad_images) + " bad frames, " +
              std::to_string(s.roi_hits) + " window hits, " + std::to_string(s.full_searches) + " full-frame searches");
  }

 private:
  InputPort image_in_;
  OutputPort deflection_out_, column_out_, row_out_, rate_out_, found_out_;
  /// learn_rest: says once that x_rest is still unknown rest_timeout s after the first frame.
  void check_rest(Context& ctx, Time t) {
    if (!node_.learn_rest || rest_warned_ || learner_->rest() || time_to_seconds(t - *first_frame_) < node_.rest_timeout) return;
    rest_warned_ = true;
    ctx.warn(rest_text());
  }
  std::string rest_text(bool whole_run = false) const {
    return (whole_run ? std::string("rest column not learned in the whole run") : "rest column not learned after " + num(node_.rest_timeout) + " s") +
           ": the LED never stood still (" +
           std::to_string(node_.rest_frames) + " fixes in a row within " + num(node_.rest_tolerance) +
           " px); no deflection is published until it does; set x_rest (the LED's column at zero deflection) or raise rest_tolerance";
  }
  std::string lost_text(bool whole_run = false) const {
    return (whole_run ? std::string("LED not found in any frame of the run") : "LED not found for " + num(node_.lost_after) + " s") +
           ": no spot in the frames (misses counted in dropped; no deflection, column or row meanwhile); check that the LED is lit and in view, "
           "or lower min_contrast / min_area";
  }

  LedTrackerNodeParams node_;
  LedTrackerParams tracker_params_;
  std::optional<LedTracker> tracker_;
  std::optional<RestColumnLearner> learner_;
  bool reported_bad_ = false, rest_warned_ = false, lost_warned_ = false;
  std::optional<Time> first_frame_, last_fix_;
};

}  // namespace

KindDescriptor led_tracker_kind() {
  return kind<LedTrackerNode>("vision.led_tracker",
                              "tip deflection from tip-LED camera frames: Otsu, components, sub-pixel centroid, predicted 100x20 window");
}

}  // namespace tipcast::vision
