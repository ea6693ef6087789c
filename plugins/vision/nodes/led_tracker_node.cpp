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
#include "tipcast/node.hpp"
#include "tipcast/vision/led_tracker.hpp"

namespace tipcast::vision {

namespace {

/// A parameter's value as a user wrote it ("5", "0.5").
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class LedTrackerNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    image_in_ = spec.input("image", MessageType::image).describe("tip-LED camera frame, 8-bit grey, t mid-exposure");
    deflection_out_ = spec.output("deflection", MessageType::scalar, "tip deflection w = (x_rest - column) / px_per_m, m");
    column_out_ = spec.output("column", MessageType::scalar, "LED column, sub-pixel, px");
    row_out_ = spec.output("row", MessageType::scalar, "LED row, sub-pixel, px");
    rate_out_ = spec.output("rate", MessageType::scalar, "tip deflection rate from the streak length and heading, m/s");
    found_out_ = spec.output("found", MessageType::scalar, "1 for a frame with a fix, 0 for a miss");
    spec.param(px_per_m_, "px_per_m", 2602.0, "image scale at the tip (26.02 px/cm, section 3.2.4)").unit("px/m").range(1, 1e7).runtime();
    spec.param(x_rest_, "x_rest", 215.0, "LED column at zero deflection (D.4 uses 407 on its 640-wide frame)").unit("px").range(-1e5, 1e5).runtime();
    spec.param(learn_rest_, "learn_rest", false, "learn x_rest from the first still run of fixes instead");
    spec.param(rest_frames_, "rest_frames", std::int64_t{30}, "learn_rest: consecutive fixes forming a still run").range(2, 100000);
    spec.param(rest_tolerance_, "rest_tolerance", 0.5, "learn_rest: largest distance of a still run's fixes from their mean").unit("px").range(1e-6, 1e4);
    spec.param(rest_timeout_, "rest_timeout", 5.0, "learn_rest: a warning when x_rest is not learned this long after the first frame").unit("s").range(1e-3, 1e6);
    spec.param(lost_after_, "lost_after", 1.0, "a warning when no frame has had a fix for this long").unit("s").range(1e-3, 1e6);
    const LedTrackerParams d;
    spec.param(roi_width_, "roi_width", std::int64_t{d.roi_width}, "search window width (0 with roi_height 0: always the whole frame)").unit("px").range(0, 100000);
    spec.param(roi_height_, "roi_height", std::int64_t{d.roi_height}, "search window height").unit("px").range(0, 100000);
    spec.param(background_kernel_, "background_kernel", std::int64_t{d.background_kernel}, "side of the opening square estimating the background").unit("px").range(3, 1001);
    spec.param(min_contrast_, "min_contrast", d.min_contrast, "lowest threshold above the background (Otsu's is used when higher)").range(1, 255);
    spec.param(min_area_, "min_area", std::int64_t{d.min_area}, "smallest accepted spot area").unit("px").range(1, 1e7);
    spec.param(max_area_, "max_area", std::int64_t{d.max_area}, "largest accepted spot area").unit("px").range(1, 1e7);
    spec.param(weight_floor_, "weight_floor", d.weight_floor, "least grey levels above the background left out of the centroid weights (else half the threshold)").range(0, 255);
    spec.param(centroid_margin_, "centroid_margin", std::int64_t{d.centroid_margin}, "pixels around the spot included in the centroid").unit("px").range(0, 100);
    spec.param(streak_anchor_, "streak_anchor", d.streak_anchor, "where the frame's time lies along a blurred streak: 0 trailing end, 0.5 middle, 1 leading end").range(0, 1);
    spec.param(exposure_, "exposure", d.exposure, "camera exposure time, for the rate from the streak length").unit("s").range(1e-6, 1);
    spec.param(join_gap_, "join_gap", std::int64_t{d.join_gap}, "foreground gaps along the rows closed before the components (dotted streaks)").unit("px").range(0, 1000);
    spec.param(coarse_factor_, "coarse_factor", std::int64_t{d.coarse_factor}, "whole-frame search on a frame reduced this much first (1: off)").range(1, 16);
    spec.param(max_gap_, "max_prediction_gap", d.max_prediction_gap, "a fix older than this predicts no window and no heading").unit("s").range(1e-6, 1e3);
  }

  void configure(ConfigureContext&) override {
    LedTrackerParams p;
    p.roi_width = static_cast<int>(roi_width_.get());
    p.roi_height = static_cast<int>(roi_height_.get());
    p.background_kernel = static_cast<int>(background_kernel_.get());
    p.min_contrast = min_contrast_;
    p.min_area = static_cast<int>(min_area_.get());
    p.max_area = static_cast<int>(max_area_.get());
    p.weight_floor = weight_floor_;
    p.centroid_margin = static_cast<int>(centroid_margin_.get());
    p.streak_anchor = streak_anchor_;
    p.exposure = exposure_;
    p.max_prediction_gap = max_gap_;
    p.join_gap = static_cast<int>(join_gap_.get());
    p.coarse_factor = static_cast<int>(coarse_factor_.get());
    try {
      tracker_.emplace(p);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
    learner_.emplace(static_cast<int>(rest_frames_.get()), rest_tolerance_);
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    if (!first_frame_) first_frame_ = m.t;
    const LedFix fix = tracker_->track(m.as<Image>().mat, time_to_seconds(m.t));
    if (fix.status == LedStatus::bad_image) {
      ctx.count_drop();
      if (!reported_bad_) {
        const cv::Mat& mat = m.as<Image>().mat;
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
      if (!lost_warned_ && time_to_seconds(m.t - since) >= lost_after_) {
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
    if (fix.column_rate) ctx.publish(rate_out_, m.t, Scalar{-*fix.column_rate / px_per_m_}, m.t_avail);
    std::optional<double> rest = x_rest_.get();
    if (learn_rest_) {
      const bool known = learner_->rest().has_value();
      rest = learner_->add(fix.column);
      if (rest && !known) ctx.event(std::string("led_tracker: learned x_rest = ").append(std::to_string(*rest)).append(" px"));
    }
    if (rest) ctx.publish(deflection_out_, m.t, Scalar{(*rest - fix.column) / px_per_m_}, m.t_avail);
    else check_rest(ctx, m.t);
  }

  void finish(Context& ctx) override {
    const LedTrackerStats& s = tracker_->stats();
    if (s.frames > s.bad_images && s.found == 0) {
      if (!lost_warned_) ctx.warn(lost_text(true));
    } else if (learn_rest_ && s.found > 0 && !learner_->rest() && !rest_warned_) {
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
    if (!learn_rest_ || rest_warned_ || learner_->rest() || time_to_seconds(t - *first_frame_) < rest_timeout_) return;
    rest_warned_ = true;
    ctx.warn(rest_text());
  }
  std::string rest_text(bool whole_run = false) const {
    return (whole_run ? std::string("rest column not learned in the whole run") : "rest column not learned after " + num(rest_timeout_) + " s") +
           ": the LED never stood still (" +
           std::to_string(rest_frames_.get()) + " fixes in a row within " + num(rest_tolerance_) +
           " px); no deflection is published until it does; set x_rest (the LED's column at zero deflection) or raise rest_tolerance";
  }
  std::string lost_text(bool whole_run = false) const {
    return (whole_run ? std::string("LED not found in any frame of the run") : "LED not found for " + num(lost_after_) + " s") +
           ": no spot in the frames (misses counted in dropped; no deflection, column or row meanwhile); check that the LED is lit and in view, "
           "or lower min_contrast / min_area";
  }

  Param<double> px_per_m_, x_rest_, rest_tolerance_, rest_timeout_, lost_after_, min_contrast_, weight_floor_, streak_anchor_, exposure_, max_gap_;
  Param<bool> learn_rest_;
  Param<std::int64_t> join_gap_, coarse_factor_, rest_frames_, roi_width_, roi_height_, background_kernel_, min_area_, max_area_, centroid_margin_;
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
