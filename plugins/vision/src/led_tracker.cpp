#include "tipcast/vision/led_tracker.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tipcast/opencv_threads.hpp"

namespace tipcast::vision {

void LedTrackerParams::describe(FieldList<LedTrackerParams>& f) {
  using P = LedTrackerParams;
  f.field(&P::roi_width, "roi_width", "search window width (0 with roi_height 0: always the whole frame)").unit("px").range(0, 100000);
  f.field(&P::roi_height, "roi_height", "search window height").unit("px").range(0, 100000);
  f.field(&P::background_kernel, "background_kernel", "side of the opening square estimating the background").unit("px").range(3, 1001);
  f.field(&P::min_contrast, "min_contrast", "lowest threshold above the background (Otsu's is used when higher)").range(1, 255);
  f.field(&P::min_area, "min_area", "smallest accepted spot area").unit("px").range(1, 1e7);
  f.field(&P::max_area, "max_area", "largest accepted spot area").unit("px").range(1, 1e7);
  f.field(&P::weight_floor, "weight_floor", "least grey levels above the background left out of the centroid weights (else half the threshold)").range(0, 255);
  f.field(&P::centroid_margin, "centroid_margin", "pixels around the spot included in the centroid").unit("px").range(0, 100);
  f.field(&P::streak_anchor, "streak_anchor", "where the frame's time lies along a blurred streak: 0 trailing end, 0.5 middle, 1 leading end").range(0, 1);
  f.field(&P::exposure, "exposure", "camera exposure time, for the rate from the streak length").unit("s").range(1e-6, 1);
  f.field(&P::join_gap, "join_gap", "foreground gaps along the rows closed before the components (dotted streaks)").unit("px").range(0, 1000);
  f.field(&P::coarse_factor, "coarse_factor", "whole-frame search on a frame reduced this much first (1: off)").range(1, 16);
  f.field(&P::max_prediction_gap, "max_prediction_gap", "a fix older than this predicts no window and no heading").unit("s").range(1e-6, 1e3);
}

std::optional<FieldProblem> LedTrackerParams::validate() const {
  if ((roi_width == 0) != (roi_height == 0)) return FieldProblem{"roi_height", "must be 0 with roi_width 0 and positive with it positive"};
  if (roi_height > 0 && roi_height < background_kernel) return FieldProblem{"roi_height", "must be at least background_kernel (the opening's square must fit the window)"};
  if (max_area < min_area) return FieldProblem{"max_area", "must be at least min_area"};
  return std::nullopt;
}

struct LedTracker::Found {
  double column, row, area, threshold;
  double var_x, var_y;  // weighted variances along the rows and the columns, px^2
};

LedTracker::LedTracker(const LedTrackerParams& p) : p_(p) {
  require_valid_fields(p_);
  keep_opencv_on_calling_thread();
  kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {p_.background_kernel, p_.background_kernel});
  const int ck = std::max(3, (p_.background_kernel + p_.coarse_factor - 1) / p_.coarse_factor);
  coarse_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {ck, ck});
  join_ = cv::getStructuringElement(cv::MORPH_RECT, {std::max(1, p_.join_gap), 1});
  coarse_join_ = cv::getStructuringElement(cv::MORPH_RECT, {std::max(1, (p_.join_gap + p_.coarse_factor - 1) / p_.coarse_factor), 1});
}

void LedTracker::reset() { past_.clear(); }

cv::Rect LedTracker::predicted_window(cv::Size frame, double t) const {
  if (p_.roi_width == 0 || past_.empty()) return {};
  if (p_.roi_width >= frame.width && p_.roi_height >= frame.height) return {};
  const Past& last = past_.back();
  if (!(t - last.t <= p_.max_prediction_gap)) return {};
  double x = last.column;
  if (past_.size() == 2) {
    const Past& prev = past_.front();
    if (last.t > prev.t && last.t - prev.t <= p_.max_prediction_gap) x += (last.column - prev.column) / (last.t - prev.t) * (t - last.t);
  }
  const int w = std::min(p_.roi_width, frame.width), h = std::min(p_.roi_height, frame.height);
  int x0 = static_cast<int>(std::lround(x - w / 2.0)), y0 = static_cast<int>(std::lround(last.row - h / 2.0));
  x0 = std::clamp(x0, 0, frame.width - w);
  y0 = std::clamp(y0, 0, frame.height - h);
  return {x0, y0, w, h};
}

std::optional<LedTracker::Found> LedTracker::search_frame(const cv::Mat& frame) {
  const Scale full{&kernel_, &join_, p_.min_area, p_.max_area};
  const int f = p_.coarse_factor;
  const int w = std::max(p_.roi_width, 100), h = std::max({p_.roi_height, 20, p_.background_kernel});
  if (f > 1 && frame.cols >= 4 * w && frame.rows >= 2 * h && frame.cols / f >= 3 * coarse_kernel_.cols &&
      frame.rows / f >= coarse_kernel_.rows) {
    cv::resize(frame, coarse_, {frame.cols / f, frame.rows / f}, 0, 0, cv::INTER_AREA);
    const Scale coarse{&coarse_kernel_, &coarse_join_, 1, std::max(1, p_.max_area / (f * f))};
    if (const auto c = search(coarse_, {0, 0, coarse_.cols, coarse_.rows}, coarse)) {
      const double x = (c->column + 0.5) * f - 0.5, y = (c->row + 0.5) * f - 0.5;
      int x0 = static_cast<int>(std::lround(x - w / 2.0)), y0 = static_cast<int>(std::lround(y - h / 2.0));
      x0 = std::clamp(x0, 0, frame.cols - w);
      y0 = std::clamp(y0, 0, frame.rows - h);
      if (auto fine = search(frame, {x0, y0, w, h}, full)) return fine;
    }
  }
  return search(frame, {0, 0, frame.cols, frame.rows}, full);
}

std::optional<LedTracker::Found> LedTracker::search(const cv::Mat& frame, cv::Rect region, const Scale& scale) {
  const cv::Mat sub = frame(region);
  cv::morphologyEx(sub, background_, cv::MORPH_OPEN, *scale.kernel);
  cv::subtract(sub, background_, diff_);
  const double otsu = cv::threshold(diff_, mask_, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const double thr = std::max(otsu, p_.min_contrast);
  if (thr != otsu) cv::threshold(diff_, mask_, thr, 255, cv::THRESH_BINARY);
  // Join the dots of a streak sampled at separate instants (gaps along the rows).
  if (scale.join->cols > 1) cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, *scale.join);
  // Labelled only inside the box holding every foreground pixel (labelling is the costly step).
  const cv::Rect box = cv::boundingRect(mask_);
  if (box.area() == 0) return std::nullopt;
  const int n = cv::connectedComponentsWithStats(mask_(box), labels_, comp_stats_, centroids_, 8, CV_32S);
  int best = -1, best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int area = comp_stats_.at<int>(i, cv::CC_STAT_AREA);
    // A spot touching the frame's edge is partly outside the image: its centroid would be wrong.
    const int fx = region.x + box.x + comp_stats_.at<int>(i, cv::CC_STAT_LEFT);
    const int fy = region.y + box.y + comp_stats_.at<int>(i, cv::CC_STAT_TOP);
    if (fx == 0 || fy == 0 || fx + comp_stats_.at<int>(i, cv::CC_STAT_WIDTH) == frame.cols ||
        fy + comp_stats_.at<int>(i, cv::CC_STAT_HEIGHT) == frame.rows)
      continue;
    if (area >= scale.min_area && area <= scale.max_area && area > best_area) {
      best = i;
      best_area = area;
    }
  }
  if (best < 0) return std::nullopt;
  const int bx = box.x + comp_stats_.at<int>(best, cv::CC_STAT_LEFT), by = box.y + comp_stats_.at<int>(best, cv::CC_STAT_TOP);
  const int bw = comp_stats_.at<int>(best, cv::CC_STAT_WIDTH), bh = comp_stats_.at<int>(best, cv::CC_STAT_HEIGHT);
  // A spot cut by the window's edge (not the frame's) may continue outside: search the frame.
  const bool cut = (bx == 0 && region.x > 0) || (by == 0 && region.y > 0) ||
                   (bx + bw == region.width && region.x + region.width < frame.cols) ||
                   (by + bh == region.height && region.y + region.height < frame.rows);
  if (cut) return std::nullopt;
  const int m = p_.centroid_margin;
  const int c0 = std::max(0, bx - m), c1 = std::min(region.width - 1, bx + bw - 1 + m);
  const int r0 = std::max(0, by - m), r1 = std::min(region.height - 1, by + bh - 1 + m);
  double peak = 0;
  cv::minMaxLoc(diff_(cv::Rect(bx, by, bw, bh)), nullptr, &peak);
  const double floor = std::max({p_.weight_floor, 0.5 * thr, 0.3 * peak});
  double sw = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
  for (int r = r0; r <= r1; ++r) {
    const std::uint8_t* row = diff_.ptr<std::uint8_t>(r);
    for (int c = c0; c <= c1; ++c) {
      const double w = row[c] - floor;
      if (w > 0) {
        const double dc = c - bx, dr = r - by;  // offsets keep the sums well conditioned
        sw += w;
        sx += w * dc;
        sy += w * dr;
        sxx += w * dc * dc;
        syy += w * dr * dr;
      }
    }
  }
  if (!(sw > 0)) return std::nullopt;
  Found f;
  const double mx = sx / sw, my = sy / sw;
  f.column = region.x + bx + mx;
  f.row = region.y + by + my;
  f.var_x = sxx / sw - mx * mx;
  f.var_y = syy / sw - my * my;
  f.area = best_area;
  f.threshold = thr;
  return f;
}

LedFix LedTracker::track(const cv::Mat& frame, double t) {
  ++stats_.frames;
  LedFix fix;
  if (frame.empty() || frame.type() != CV_8UC1 || frame.dims != 2 || !std::isfinite(t)) {
    ++stats_.bad_images;
    fix.status = LedStatus::bad_image;
    return fix;
  }
  std::optional<Found> f;
  const cv::Rect window = predicted_window(frame.size(), t);
  if (window.area() > 0) {
    f = search(frame, window, {&kernel_, &join_, p_.min_area, p_.max_area});
    if (f) ++stats_.roi_hits;
  }
  if (!f) {
    fix.full_search = true;
    ++stats_.full_searches;
    f = search_frame(frame);
  }
  if (!f) {
    ++stats_.misses;
    past_.clear();
    fix.status = LedStatus::no_spot;
    return fix;
  }
  // Heading from the last two fixes (the centroid of this one would only repeat the prediction).
  double velocity = 0;
  bool have_velocity = false;
  if (!past_.empty() && t > past_.back().t && t - past_.back().t <= p_.max_prediction_gap) {
    velocity = (f->column - past_.back().column) / (t - past_.back().t);
    have_velocity = true;
  }
  fix.status = LedStatus::found;
  fix.area = f->area;
  fix.threshold = f->threshold;
  fix.row = f->row;
  // A spot swept uniformly over L px: var_x = L^2 / 12 + var_spot, var_y = var_spot.
  fix.streak_length = std::sqrt(std::max(0.0, 12.0 * (f->var_x - f->var_y)));
  fix.heading = have_velocity ? (velocity > 0) - (velocity < 0) : 0;
  fix.column = f->column + (p_.streak_anchor - 0.5) * fix.streak_length * fix.heading;
  if (fix.heading != 0) fix.column_rate = fix.heading * fix.streak_length / p_.exposure;
  ++stats_.found;
  if (!past_.empty() && !(t > past_.back().t)) past_.clear();  // time went backwards: start again
  past_.push_back({t, fix.column, fix.row});
  while (past_.size() > 2) past_.pop_front();
  return fix;
}

std::optional<double> RestColumnLearner::add(double column) {
  if (rest_) return rest_;
  run_.push_back(column);
  while (static_cast<int>(run_.size()) > frames_) run_.pop_front();
  if (static_cast<int>(run_.size()) < frames_) return std::nullopt;
  double sum = 0;
  for (double c : run_) sum += c;
  const double mean = sum / run_.size();
  for (double c : run_) {
    if (std::abs(c - mean) > tolerance_) return std::nullopt;
  }
  rest_ = mean;
  return rest_;
}

}  // namespace tipcast::vision
