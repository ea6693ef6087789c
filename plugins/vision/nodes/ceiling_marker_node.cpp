// vision.ceiling_marker: platform position from the upward webcam's frames of the black
// ceiling marker (thesis sections 3.2.1, 3.2.5, eq. 3.10-3.11, 4.2.1-4.2.3).
//
//   image (image) --> [vision.ceiling_marker] --> position (scalar)  platform position along the track, m
//                                              --> lateral  (scalar)  offset across the track (pixel gain only), m
//                                              --> column   (scalar)  marker column, sub-pixel px
//                                              --> row      (scalar)  marker row, sub-pixel px
//                                              --> found    (scalar)  1 per frame with a fix, 0 per miss
//
// Finding the marker (colour threshold against the local ceiling level, shape matching by a
// morphological opening, area matching, centroid) is tipcast::vision::CeilingMarkerFinder;
// the conversion (eq. 3.11's pixel gain, or the taught table at 50 mm intervals of section
// 3.2.5) is tipcast::vision::MarkerPositionModel; both in tipcast/vision/ceiling_marker.hpp.
//
// table_columns lists the marker's column taught with the platform at table_start + k *
// table_step (m); empty means the pixel gain alone (the uncorrected conversion of section
// 4.2.1). `tools/teach_marker_table` prints a table taught on the simulated webcam.
//
// Every output carries the frame's `t` (mid-exposure) and `t_avail`. A frame without a
// recognisable marker (out of view, or too blurred above about 0.5 m/s, section 4.2.3)
// publishes found = 0 only and is counted in `dropped`; so is a bad frame (empty, not 8-bit
// single-channel), with a warning (Context::warn) the first time. The run's end publishes the counts.
// Also warned about, once: no fix for `lost_after` s (since the first frame or the last fix;
// again after a fix ends such a spell), a run with frames but no fix, and a marker column
// beyond the taught table (the position is then extrapolated with the pixel gain).
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "kinds.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/image.hpp"
#include "tipcast/vision/ceiling_marker.hpp"

namespace tipcast::vision {

namespace {

/// The node's own parameters (the finder's and the position model's are theirs).
struct CeilingMarkerNodeParams {
  double centre_row = 239.5;
  double marker_y = 0.0;
  double lost_after = 2.0;

  static void describe(FieldList<CeilingMarkerNodeParams>& f) {
    using P = CeilingMarkerNodeParams;
    f.field(&P::centre_row, "centre_row", "row of the optical axis").unit("px").range(-1e5, 1e5);
    f.field(&P::marker_y, "marker_y", "lateral offset with the marker on the optical axis").unit("m").range(-1e4, 1e4);
    f.field(&P::lost_after, "lost_after", "a warning when no frame has had a fix for this long").unit("s").range(1e-3, 1e6);
  }
};

class CeilingMarkerNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    image_in_ = spec.input("image", MessageType::image).describe("upward webcam frame, 8-bit grey, t mid-exposure");
    position_out_ = spec.output("position", MessageType::scalar, "platform position along the track, m");
    lateral_out_ = spec.output("lateral", MessageType::scalar, "platform offset across the track (pixel gain), m");
    column_out_ = spec.output("column", MessageType::scalar, "marker column, sub-pixel, px");
    row_out_ = spec.output("row", MessageType::scalar, "marker row, sub-pixel, px");
    found_out_ = spec.output("found", MessageType::scalar, "1 for a frame with a fix, 0 for a miss");
    spec.params(finder_params_, "ceiling marker finder");
    spec.params(model_, "marker position model");
    spec.params(node_, "ceiling marker node");
  }

  void configure(ConfigureContext&) override {
    try {
      finder_.emplace(finder_params_);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    ++frames_;
    if (!first_frame_) first_frame_ = m.t;
    const MarkerFix fix = finder_->find(m.as<Image>().mat());
    if (fix.status == MarkerStatus::bad_image) {
      ++bad_;
      ctx.count_drop();
      if (bad_ == 1) ctx.warn("ceiling_marker: frames must be 8-bit single-channel and not empty (dropped and counted)");
      return;
    }
    ctx.publish(found_out_, m.t, Scalar{fix.status == MarkerStatus::found ? 1.0 : 0.0}, m.t_avail);
    if (fix.status != MarkerStatus::found) {
      ++misses_;
      ctx.count_drop();
      if (!lost_warned_ && time_to_seconds(m.t - (last_fix_ ? *last_fix_ : *first_frame_)) >= node_.lost_after) {
        lost_warned_ = true;
        ctx.warn(lost_text());
      }
      return;
    }
    ++fixes_;
    last_fix_ = m.t;
    lost_warned_ = false;
    if (!table_warned_ && !model_.table_columns.empty()) {
      const auto [lo, hi] = std::minmax_element(model_.table_columns.begin(), model_.table_columns.end());
      if (fix.column < *lo || fix.column > *hi) {
        table_warned_ = true;
        ctx.warn("marker column beyond the taught table (table_columns): the position is extrapolated with pixel_gain; teach a longer table "
                 "(tools/teach_marker_table)");
      }
    }
    ctx.publish(position_out_, m.t, Scalar{model_.position(fix.column)}, m.t_avail);
    ctx.publish(lateral_out_, m.t, Scalar{node_.marker_y - model_.pixel_gain * (fix.row - node_.centre_row)}, m.t_avail);
    ctx.publish(column_out_, m.t, Scalar{fix.column}, m.t_avail);
    ctx.publish(row_out_, m.t, Scalar{fix.row}, m.t_avail);
  }

  void finish(Context& ctx) override {
    if (frames_ > bad_ && fixes_ == 0 && !lost_warned_) ctx.warn(lost_text(true));
    ctx.event(std::string("ceiling_marker: ") + std::to_string(frames_) + " frames, " + std::to_string(fixes_) + " fixes, " +
              std::to_string(misses_) + " misses, " + std::to_string(bad_) + " bad frames");
  }

 private:
  InputPort image_in_;
  OutputPort position_out_, lateral_out_, column_out_, row_out_, found_out_;
  CeilingMarkerParams finder_params_;
  MarkerPositionModel model_;
  CeilingMarkerNodeParams node_;
  std::optional<CeilingMarkerFinder> finder_;
  std::uint64_t frames_ = 0, fixes_ = 0, misses_ = 0, bad_ = 0;
  std::optional<Time> first_frame_, last_fix_;
  bool lost_warned_ = false, table_warned_ = false;

  std::string lost_text(bool whole_run = false) const {
    std::ostringstream s;
    if (whole_run) s << "marker not found in any frame of the run";
    else s << "marker not found for " << node_.lost_after << " s";
    s << ": no recognisable marker in the frames (out of view, or blurred above about 0.5 m/s; misses counted in dropped, no "
         "position meanwhile); check the webcam's view of the marker, or marker_area_px and threshold_fraction";
    return s.str();
  }
};

}  // namespace

KindDescriptor ceiling_marker_kind() {
  return kind<CeilingMarkerNode>("vision.ceiling_marker",
                                 "platform position from webcam frames of the ceiling marker: threshold, shape and area matching, taught table");
}

}  // namespace tipcast::vision
