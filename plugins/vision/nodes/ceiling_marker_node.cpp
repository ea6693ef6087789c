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
#include "tipcast/node.hpp"
#include "tipcast/vision/ceiling_marker.hpp"

namespace tipcast::vision {

namespace {

class CeilingMarkerNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    image_in_ = spec.input("image", MessageType::image).describe("upward webcam frame, 8-bit grey, t mid-exposure");
    position_out_ = spec.output("position", MessageType::scalar, "platform position along the track, m");
    lateral_out_ = spec.output("lateral", MessageType::scalar, "platform offset across the track (pixel gain), m");
    column_out_ = spec.output("column", MessageType::scalar, "marker column, sub-pixel, px");
    row_out_ = spec.output("row", MessageType::scalar, "marker row, sub-pixel, px");
    found_out_ = spec.output("found", MessageType::scalar, "1 for a frame with a fix, 0 for a miss");
    const CeilingMarkerParams d;
    const MarkerPositionModel g;
    spec.param(marker_side_, "marker_side_px", d.marker_side_px, "marker side on the image (48 mm at 2.4 m), for the shape square").unit("px").range(3, 1000);
    spec.param(marker_area_, "marker_area_px", d.marker_area_px, "the still marker's black area on the image axis, for area matching").unit("px").range(1, 1e6);
    spec.param(fraction_, "threshold_fraction", d.threshold_fraction, "black: darker than this fraction of the local ceiling level").range(0.01, 0.99);
    spec.param(background_kernel_, "background_kernel", std::int64_t{d.background_kernel}, "side of the closing square estimating the ceiling level").unit("px").range(5, 1001);
    spec.param(shape_fraction_, "shape_fraction", d.shape_fraction, "opening square side as a fraction of the marker side").range(0.01, 1);
    spec.param(min_area_ratio_, "min_area_ratio", d.min_area_ratio, "smallest accepted area / marker_area_px (0.8 with max_aspect 1.25: about the thesis's strictness)").range(0.01, 100);
    spec.param(max_area_ratio_, "max_area_ratio", d.max_area_ratio, "largest accepted area / marker_area_px").range(0.01, 100);
    spec.param(max_aspect_, "max_aspect", d.max_aspect, "largest bounding-box aspect ratio").range(1, 100);
    spec.param(min_fill_, "min_fill", d.min_fill, "smallest area / bounding-box area").range(0.01, 1);
    spec.param(weight_floor_, "weight_floor", d.weight_floor, "darkness below this fraction of the ceiling level is not weighted in the centroid").range(0, 0.99);
    spec.param(pixel_gain_, "pixel_gain", g.pixel_gain, "m per px at the image centre (eq. 3.10-3.11: ceiling height / focal length)").unit("m/px").range(-10, 10);
    spec.param(centre_column_, "centre_column", g.centre_column, "column of the optical axis").unit("px").range(-1e5, 1e5);
    spec.param(centre_row_, "centre_row", 239.5, "row of the optical axis").unit("px").range(-1e5, 1e5);
    spec.param(marker_x_, "marker_x", g.marker_x, "platform position with the marker on the optical axis").unit("m").range(-1e4, 1e4);
    spec.param(marker_y_, "marker_y", 0.0, "lateral offset with the marker on the optical axis").unit("m").range(-1e4, 1e4);
    spec.param(table_columns_, "table_columns", std::vector<double>{}, "taught marker columns at table_start + k * table_step (empty: pixel gain only)").unit("px");
    spec.param(table_start_, "table_start", g.table_start, "platform position of the first taught column").unit("m").range(-1e4, 1e4);
    spec.param(table_step_, "table_step", g.table_step, "platform travel between taught columns (section 3.2.5: 50 mm)").unit("m").range(1e-6, 1e3);
    spec.param(lost_after_, "lost_after", 2.0, "a warning when no frame has had a fix for this long").unit("s").range(1e-3, 1e6);
  }

  void configure(ConfigureContext&) override {
    CeilingMarkerParams p;
    p.marker_side_px = marker_side_;
    p.marker_area_px = marker_area_;
    p.threshold_fraction = fraction_;
    p.background_kernel = static_cast<int>(background_kernel_.get());
    p.shape_fraction = shape_fraction_;
    p.min_area_ratio = min_area_ratio_;
    p.max_area_ratio = max_area_ratio_;
    p.max_aspect = max_aspect_;
    p.min_fill = min_fill_;
    p.weight_floor = weight_floor_;
    try {
      finder_.emplace(p);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
    model_.pixel_gain = pixel_gain_;
    model_.centre_column = centre_column_;
    model_.marker_x = marker_x_;
    model_.table_columns = table_columns_;
    model_.table_start = table_start_;
    model_.table_step = table_step_;
    try {
      model_.validate();
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what(), "table_columns");
    }
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    ++frames_;
    if (!first_frame_) first_frame_ = m.t;
    const MarkerFix fix = finder_->find(m.as<Image>().mat);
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
      if (!lost_warned_ && time_to_seconds(m.t - (last_fix_ ? *last_fix_ : *first_frame_)) >= lost_after_) {
        lost_warned_ = true;
        ctx.warn(lost_text());
      }
      return;
    }
    ++fixes_;
    last_fix_ = m.t;
    lost_warned_ = false;
    if (!table_warned_ && !table_columns_->empty()) {
      const auto [lo, hi] = std::minmax_element(table_columns_->begin(), table_columns_->end());
      if (fix.column < *lo || fix.column > *hi) {
        table_warned_ = true;
        ctx.warn("marker column beyond the taught table (table_columns): the position is extrapolated with pixel_gain; teach a longer table "
                 "(tools/teach_marker_table)");
      }
    }
    ctx.publish(position_out_, m.t, Scalar{model_.position(fix.column)}, m.t_avail);
    ctx.publish(lateral_out_, m.t, Scalar{marker_y_ - pixel_gain_ * (fix.row - centre_row_)}, m.t_avail);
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
  Param<double> marker_side_, marker_area_, fraction_, shape_fraction_, min_area_ratio_, max_area_ratio_, max_aspect_, min_fill_, weight_floor_;
  Param<double> pixel_gain_, centre_column_, centre_row_, marker_x_, marker_y_, table_start_, table_step_;
  Param<std::int64_t> background_kernel_;
  Param<std::vector<double>> table_columns_;
  std::optional<CeilingMarkerFinder> finder_;
  MarkerPositionModel model_;
  std::uint64_t frames_ = 0, fixes_ = 0, misses_ = 0, bad_ = 0;
  Param<double> lost_after_;
  std::optional<Time> first_frame_, last_fix_;
  bool lost_warned_ = false, table_warned_ = false;

  std::string lost_text(bool whole_run = false) const {
    std::ostringstream s;
    if (whole_run) s << "marker not found in any frame of the run";
    else s << "marker not found for " << lost_after_.get() << " s";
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
