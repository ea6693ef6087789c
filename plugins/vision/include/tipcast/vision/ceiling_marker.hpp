// Platform localisation from the upward webcam's frames of the black ceiling marker (thesis
// sections 3.2.1, 3.2.3, 3.2.5, 4.2.1-4.2.3; Fig. 3.7).
//
// Finding the marker (Fig. 3.7: colour, shape and area matching, then the centre point):
//
//   1. colour     the ceiling's local brightness is estimated by a morphological closing with a
//                 square of `background_kernel` px (it removes dark objects smaller than the
//                 square, so only the lit ceiling is left, evening out the uneven illumination of
//                 Fig. 3.9); done on the frame reduced 4 times and interpolated back, as the
//                 level varies slowly. A pixel is "black" when darker than threshold_fraction x
//                 that level
//   2. shape      a morphological opening of the black mask with a square of shape_fraction x the
//                 marker's side: only blobs a good part of the marker's square fits in survive
//   3. area       8-connected components whose area is within [min_area_ratio, max_area_ratio] x
//                 marker_area_px (the still marker's area after steps 1-2 on the axis), nearly
//                 square (bounding box aspect <= max_aspect) and compact (area / bounding box >=
//                 min_fill) and not touching the frame's edge (partly out of view); the one closest
//                 to the expected area wins. Motion blur shrinks the
//                 black area (section 4.2.3); min_area_ratio 0.8 with max_aspect 1.25 is about
//                 the thesis's strictness (lost from 0.4-0.5 m/s), the defaults keep a blurred
//                 marker up to about 0.8 m/s
//   4. centre     darkness-weighted centroid, max(0, level - pixel - weight_floor x level), over
//                 the component's bounding box widened by 2 px: sub-pixel, and symmetric for a
//                 symmetric (blurred) square because the floor is a fixed fraction of the level
//
// Position (eq. 3.10-3.11): the pixel gain g (m/px) converts the marker's column offset from the
// image centre into platform travel, x = marker_x - g (u - centre_column): the marker moves to
// smaller columns as the platform moves forward. Lens distortion makes this wrong away from
// the axis (section 4.2.1: up to 28 mm); the taught interpolation table of section 3.2.5 (the
// marker's column stored at platform positions 50 mm apart) replaces it by piecewise-linear
// interpolation between the taught columns (section 4.2.2: errors fall to about 12 mm).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <vector>

#include "tipcast/sdk/params.hpp"

namespace tipcast::vision {

struct CeilingMarkerParams {
  double marker_side_px = 11.08;      ///< side on the image: 48 mm x 554.3 px / 2.4 m (shape square)
  double marker_area_px = 100.0;      ///< the still marker's black area on the axis, px
  double threshold_fraction = 0.25;   ///< "black": darker than this fraction of the local ceiling
  int background_kernel = 31;         ///< closing square for the ceiling level, px (> the marker)
  double shape_fraction = 0.5;        ///< opening square, as a fraction of marker_side_px
  double min_area_ratio = 0.6, max_area_ratio = 1.6;  ///< accepted area / marker_area_px
  double max_aspect = 2.0;            ///< bounding box, long side / short side
  double min_fill = 0.5;              ///< component area / bounding box area
  double weight_floor = 0.5;          ///< darkness below this fraction of the level is not weighted

  static void describe(FieldList<CeilingMarkerParams>& f);
  /// The closing square wider than the marker, min_area_ratio < max_area_ratio.
  std::optional<FieldProblem> validate() const;
};

enum class MarkerStatus : std::uint8_t { found, no_marker, bad_image };

struct MarkerFix {
  MarkerStatus status = MarkerStatus::no_marker;
  double column = 0, row = 0;  ///< px, sub-pixel
  double area = 0;             ///< px of the matched component
  int candidates = 0;          ///< components that passed the shape and area tests
};

class CeilingMarkerFinder {
 public:
  explicit CeilingMarkerFinder(const CeilingMarkerParams& p = {});
  MarkerFix find(const cv::Mat& frame);
  const CeilingMarkerParams& params() const { return p_; }

 private:
  CeilingMarkerParams p_;
  cv::Mat level_kernel_, small_kernel_, shape_kernel_;
  cv::Mat small_, small_level_, level_, levelf_, mask_, opened_, labels_, stats_, centroids_;
};

/// Column to platform position: eq. 3.11's pixel gain, or the taught table.
struct MarkerPositionModel {
  double pixel_gain = 2.4 / 554.3;      ///< m per px at the image centre (eq. 3.10-3.11)
  double centre_column = 319.5;         ///< column of the optical axis, px
  double marker_x = 0.0;                ///< platform position with the marker on the axis, m
  /// Taught table: the marker's column with the platform at table_start + k * table_step.
  std::vector<double> table_columns;
  double table_start = 0.0, table_step = 0.05;  ///< m (section 3.2.5: 50 mm teaching)

  static void describe(FieldList<MarkerPositionModel>& f);
  /// A non-zero pixel gain, and a table strictly monotonic in column.
  std::optional<FieldProblem> validate() const;
  /// Platform position for a marker column (extrapolated beyond the table with the gain).
  double position(double column) const;
  /// Eq. 3.11 alone.
  double position_from_gain(double column) const { return marker_x - pixel_gain * (column - centre_column); }
};

/// Eq. 3.10: the pixel gain from marker columns seen at positions `step` apart (m per px).
double pixel_gain_from_columns(const std::vector<double>& columns, double step);

}  // namespace tipcast::vision
