#include "tipcast/vision/ceiling_marker.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tipcast/opencv_threads.hpp"

namespace tipcast::vision {

void CeilingMarkerParams::describe(FieldList<CeilingMarkerParams>& f) {
  using P = CeilingMarkerParams;
  f.field(&P::marker_side_px, "marker_side_px", "marker side on the image (48 mm at 2.4 m), for the shape square").unit("px").range(3, 1000);
  f.field(&P::marker_area_px, "marker_area_px", "the still marker's black area on the image axis, for area matching").unit("px").range(1, 1e6);
  f.field(&P::threshold_fraction, "threshold_fraction", "black: darker than this fraction of the local ceiling level").range(0.01, 0.99);
  f.field(&P::background_kernel, "background_kernel", "side of the closing square estimating the ceiling level").unit("px").range(5, 1001);
  f.field(&P::shape_fraction, "shape_fraction", "opening square side as a fraction of the marker side").range(0.01, 1);
  f.field(&P::min_area_ratio, "min_area_ratio", "smallest accepted area / marker_area_px (0.8 with max_aspect 1.25: about the thesis's strictness)").range(0.01, 100);
  f.field(&P::max_area_ratio, "max_area_ratio", "largest accepted area / marker_area_px").range(0.01, 100);
  f.field(&P::max_aspect, "max_aspect", "largest bounding-box aspect ratio").range(1, 100);
  f.field(&P::min_fill, "min_fill", "smallest area / bounding-box area").range(0.01, 1);
  f.field(&P::weight_floor, "weight_floor", "darkness below this fraction of the ceiling level is not weighted in the centroid").range(0, 0.99);
}

std::optional<FieldProblem> CeilingMarkerParams::validate() const {
  if (background_kernel < marker_side_px + 2) return FieldProblem{"background_kernel", "must exceed marker_side_px by 2 px"};
  if (!(max_area_ratio > min_area_ratio)) return FieldProblem{"max_area_ratio", "must be more than min_area_ratio"};
  return std::nullopt;
}

CeilingMarkerFinder::CeilingMarkerFinder(const CeilingMarkerParams& p) : p_(p) {
  require_valid_fields(p_);
  keep_opencv_on_calling_thread();
  level_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {p_.background_kernel, p_.background_kernel});
  const int k = std::max(3, (p_.background_kernel + 3) / 4);
  small_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {k, k});
  const int s = std::max(1, static_cast<int>(std::lround(p_.shape_fraction * p_.marker_side_px)));
  shape_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {s, s});
}

MarkerFix CeilingMarkerFinder::find(const cv::Mat& frame) {
  MarkerFix fix;
  if (frame.empty() || frame.type() != CV_8UC1 || frame.dims != 2) {
    fix.status = MarkerStatus::bad_image;
    return fix;
  }
  // 1. colour: darker than a fraction of the local ceiling level. The level varies slowly, so
  // it is estimated on the frame reduced 4 times (area averaging) and interpolated back.
  constexpr int kReduce = 4;
  if (frame.cols >= kReduce * level_kernel_.cols && frame.rows >= kReduce * level_kernel_.rows) {
    cv::resize(frame, small_, {frame.cols / kReduce, frame.rows / kReduce}, 0, 0, cv::INTER_AREA);
    cv::morphologyEx(small_, small_level_, cv::MORPH_CLOSE, small_kernel_);
    cv::resize(small_level_, level_, frame.size(), 0, 0, cv::INTER_LINEAR);
  } else {
    cv::morphologyEx(frame, level_, cv::MORPH_CLOSE, level_kernel_);
  }
  level_.convertTo(levelf_, CV_8U, p_.threshold_fraction);
  cv::compare(frame, levelf_, mask_, cv::CMP_LT);
  // 2. shape: keep what a good part of the marker's square fits in.
  cv::morphologyEx(mask_, opened_, cv::MORPH_OPEN, shape_kernel_);
  // 3. area (and squareness); labelled only inside the box holding every surviving pixel.
  const cv::Rect box = cv::boundingRect(opened_);
  if (box.area() == 0) return fix;
  const int n = cv::connectedComponentsWithStats(opened_(box), labels_, stats_, centroids_, 8, CV_32S);
  const double expected = p_.marker_area_px;
  int best = -1;
  double best_score = 0;
  for (int i = 1; i < n; ++i) {
    const double area = stats_.at<int>(i, cv::CC_STAT_AREA);
    const double w = stats_.at<int>(i, cv::CC_STAT_WIDTH), h = stats_.at<int>(i, cv::CC_STAT_HEIGHT);
    if (area < p_.min_area_ratio * expected || area > p_.max_area_ratio * expected) continue;
    if (std::max(w, h) > p_.max_aspect * std::min(w, h)) continue;
    if (area < p_.min_fill * w * h) continue;
    // Touching the frame's edge: partly out of view, its centre would be wrong.
    const int left = box.x + stats_.at<int>(i, cv::CC_STAT_LEFT), top = box.y + stats_.at<int>(i, cv::CC_STAT_TOP);
    if (left == 0 || top == 0 || left + w == frame.cols || top + h == frame.rows) continue;
    ++fix.candidates;
    const double score = std::abs(std::log(area / expected));
    if (best < 0 || score < best_score) {
      best = i;
      best_score = score;
    }
  }
  if (best < 0) return fix;
  // 4. centre: darkness-weighted centroid around the component.
  const int margin = 2;
  const int left = box.x + stats_.at<int>(best, cv::CC_STAT_LEFT), top = box.y + stats_.at<int>(best, cv::CC_STAT_TOP);
  const int c0 = std::max(0, left - margin), r0 = std::max(0, top - margin);
  const int c1 = std::min(frame.cols - 1, left + stats_.at<int>(best, cv::CC_STAT_WIDTH) - 1 + margin);
  const int r1 = std::min(frame.rows - 1, top + stats_.at<int>(best, cv::CC_STAT_HEIGHT) - 1 + margin);
  double sw = 0, sx = 0, sy = 0;
  for (int r = r0; r <= r1; ++r) {
    const std::uint8_t* img = frame.ptr<std::uint8_t>(r);
    const std::uint8_t* lvl = level_.ptr<std::uint8_t>(r);
    for (int c = c0; c <= c1; ++c) {
      const double w = (1.0 - p_.weight_floor) * lvl[c] - img[c];
      if (w > 0) {
        sw += w;
        sx += w * c;
        sy += w * r;
      }
    }
  }
  if (!(sw > 0)) return fix;
  fix.status = MarkerStatus::found;
  fix.column = sx / sw;
  fix.row = sy / sw;
  fix.area = stats_.at<int>(best, cv::CC_STAT_AREA);
  return fix;
}

void MarkerPositionModel::describe(FieldList<MarkerPositionModel>& f) {
  using P = MarkerPositionModel;
  f.field(&P::pixel_gain, "pixel_gain", "m per px at the image centre (eq. 3.10-3.11: ceiling height / focal length)").unit("m/px").range(-10, 10);
  f.field(&P::centre_column, "centre_column", "column of the optical axis").unit("px").range(-1e5, 1e5);
  f.field(&P::marker_x, "marker_x", "platform position with the marker on the optical axis").unit("m").range(-1e4, 1e4);
  f.field(&P::table_columns, "table_columns", "taught marker columns at table_start + k * table_step (empty: pixel gain only)").unit("px");
  f.field(&P::table_start, "table_start", "platform position of the first taught column").unit("m").range(-1e4, 1e4);
  f.field(&P::table_step, "table_step", "platform travel between taught columns (section 3.2.5: 50 mm)").unit("m").range(1e-6, 1e3);
}

std::optional<FieldProblem> MarkerPositionModel::validate() const {
  if (pixel_gain == 0) return FieldProblem{"pixel_gain", "must not be 0"};
  if (table_columns.size() >= 2) {
    const bool down = table_columns[1] < table_columns[0];
    for (std::size_t k = 1; k < table_columns.size(); ++k) {
      if (down ? !(table_columns[k] < table_columns[k - 1]) : !(table_columns[k] > table_columns[k - 1]))
        return FieldProblem{"table_columns", "must be strictly monotonic (one column per position)"};
    }
  }
  return std::nullopt;
}

double MarkerPositionModel::position(double column) const {
  const auto& c = table_columns;
  if (c.empty()) return position_from_gain(column);
  const auto at = [&](std::size_t k) { return table_start + static_cast<double>(k) * table_step; };
  if (c.size() == 1) return at(0) - pixel_gain * (column - c[0]);
  const bool down = c[1] < c[0];
  // Segment k spans [c[k], c[k+1]]; beyond the ends the end segments extrapolate.
  std::size_t k = 0;
  if (down) {
    while (k + 2 < c.size() && column < c[k + 1]) ++k;
  } else {
    while (k + 2 < c.size() && column > c[k + 1]) ++k;
  }
  return at(k) + (column - c[k]) / (c[k + 1] - c[k]) * table_step;
}

double pixel_gain_from_columns(const std::vector<double>& columns, double step) {
  if (columns.size() < 2) throw std::invalid_argument("pixel gain: need at least two columns");
  // Eq. 3.10: displacement over the mean pixel count between adjacent images.
  const double mean_step = (columns.back() - columns.front()) / static_cast<double>(columns.size() - 1);
  if (mean_step == 0) throw std::invalid_argument("pixel gain: the marker did not move");
  return std::abs(step / mean_step);
}

}  // namespace tipcast::vision
