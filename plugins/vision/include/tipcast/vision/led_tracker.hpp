// Tip-LED tracking in the frames of the camera at the beam's root (thesis sections 3.2.4,
// 3.2.6, 4.2.4-4.2.5, 5.7.1 and Appendix D.4).
//
// Per frame, inside a search region (the predicted region of interest, or the whole frame):
//
//   1. background  morphological opening with a square of `background_kernel` px: every bright
//                  object narrower than the square (the LED, or its blurred streak, whose height
//                  stays the spot's) disappears, leaving the background (D.4 `imopen`)
//   2. subtract    diff = frame - background (saturating), a uniform dark background
//   3. threshold   Otsu's threshold of diff (D.4 `graythresh`), but never below `min_contrast`
//                  grey levels, so a frame without a spot gives no foreground at all
//   4. components  gaps along the rows of up to join_gap px are closed first (a binary closing
//                  with a horizontal line: a fast LED exposed as separate dots, as a camera
//                  sampling the exposure at instants draws it, stays one streak); then the
//                  8-connected components of the binary image; keep those whose area is within
//                  [min_area, max_area] (D.4 keeps objects over 50 px; the rig's 2 px spot above
//                  Otsu's level covers about 15 px, so the default is lower) and not touching the
//                  frame's edge (partly outside the image, its centroid would be wrong), and take
//                  the largest
//   5. centroid    intensity-weighted centroid of max(0, diff - floor) over the component's
//                  bounding box widened by `centroid_margin` px, floor = the largest of
//                  weight_floor, half the threshold and 30 % of the spot's peak: sub-pixel,
//                  unbiased for a symmetric spot because subtracting a constant keeps it
//                  symmetric, and free of the noise around the spot
//   6. streak      a spot swept uniformly over L px has weighted variances var_x = L^2/12 +
//                  var_y along and across the rows, so L = sqrt(12 (var_x - var_y)) is the
//                  streak length the LED drew during the exposure (the floored weights trim the
//                  streak's ends more than its sides: a 16 px streak reads about 15 % short). The heading
//                  (the sign of the column velocity from the previous fix to this one) tells which end is the
//                  leading one; the reported column is the centroid moved along the heading by
//                  (streak_anchor - 0.5) x streak length. The frame's time is mid-exposure, so the
//                  default anchor 0.5 is the middle of the streak, as section 3.2.6 reads it ("by
//                  knowing the direction of motion we know that the current pixel position is for
//                  the middle LED position"); the streak length divided by the exposure, signed
//                  by the heading, is the column rate.
//
// Region of interest (sections 3.2.6, 5.7.1): after a fix, the next frame is searched only in a
// roi_width x roi_height window centred on the position predicted from the last fix and the
// velocity of the last two (x + v dt). When the window holds no spot, or the spot touches the
// window's edge (so part of it may lie outside), the whole frame is searched instead.
//
// Whole-frame search: steps 1-4 first run on the frame reduced `coarse_factor` times (pixel
// area averaging, the opening's square reduced alike, any area accepted up to max_area /
// factor^2), which finds where the spot is at a sixteenth of the cost; steps 1-6 then run at
// full resolution in a window (roi_width x roi_height, at least 100 x 20) around it. Only when
// that fails (nothing found, or a spot cut by the window's edge: a long streak) is the
// full-resolution frame searched. The measurement always comes from full-resolution pixels.
//
// Deflection (D.4, docs/conventions.md#signs): w = (x_rest - column) / px_per_m.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <deque>
#include <optional>

#include "tipcast/sdk/params.hpp"

namespace tipcast::vision {

struct LedTrackerParams {
  int roi_width = 100, roi_height = 20;  ///< px (sections 3.2.6, 5.7.1); 0: always search the frame
  int background_kernel = 15;            ///< side of the opening's square, px (> the spot's height)
  double min_contrast = 20.0;            ///< lowest threshold above the background, grey levels
  int min_area = 4, max_area = 4000;     ///< accepted component areas, px
  double weight_floor = 8.0;             ///< least subtracted from diff before weighting (else threshold / 2)
  int centroid_margin = 3;               ///< px around the component included in the centroid
  double streak_anchor = 0.5;            ///< where the frame's time lies along the streak (0 trailing, 1 leading)
  double exposure = 0.016;               ///< s, for the rate from the streak length
  double max_prediction_gap = 0.1;       ///< s; an older fix is not used to predict the window
  int coarse_factor = 4;                 ///< whole-frame search on a frame reduced this much first (1: off)
  int join_gap = 9;                      ///< px: foreground gaps along the rows up to this are closed

  /// Ranges per field; what needs two fields is in validate().
  static void describe(FieldList<LedTrackerParams>& f);
  /// The window's sides both 0 or both positive, the window at least the opening's height,
  /// min_area <= max_area.
  std::optional<FieldProblem> validate() const;
};

enum class LedStatus : std::uint8_t {
  found,      ///< a spot was measured
  no_spot,    ///< a valid frame without a spot (a miss)
  bad_image,  ///< empty, or not 8-bit single-channel
};

struct LedFix {
  LedStatus status = LedStatus::no_spot;
  double column = 0, row = 0;    ///< px, sub-pixel (pixel (c, r) has its centre at (c, r))
  double area = 0;               ///< px above the threshold
  double threshold = 0;          ///< the threshold used, grey levels above the background
  double streak_length = 0;      ///< px the spot travelled along the rows during the exposure
  int heading = 0;               ///< +1 towards larger columns, -1 smaller, 0 unknown
  std::optional<double> column_rate;  ///< px/s from the streak and the heading (when both known)
  bool full_search = false;      ///< the whole frame was searched (no window, or it failed)
};

struct LedTrackerStats {
  std::uint64_t frames = 0, found = 0, misses = 0, bad_images = 0;
  std::uint64_t roi_hits = 0, full_searches = 0;
};

class LedTracker {
 public:
  explicit LedTracker(const LedTrackerParams& p = {});
  /// Measures the LED in `frame` (8-bit grey), exposed at `t` seconds (mid-exposure).
  LedFix track(const cv::Mat& frame, double t);
  /// Forgets the last fixes (the next frame is searched whole).
  void reset();
  /// The window the next frame at time t would be searched in (empty: the whole frame).
  cv::Rect predicted_window(cv::Size frame, double t) const;
  const LedTrackerStats& stats() const { return stats_; }
  const LedTrackerParams& params() const { return p_; }

 private:
  struct Found;
  /// Searches `region` of frame; nullopt when no spot (or it touches an inner edge).
  struct Scale {
    const cv::Mat* kernel;
    const cv::Mat* join;
    int min_area, max_area;
  };
  std::optional<Found> search(const cv::Mat& frame, cv::Rect region, const Scale& scale);
  /// The whole-frame search: coarse (a reduced frame, then a window at full resolution
  /// around what it found), else the full-resolution frame.
  std::optional<Found> search_frame(const cv::Mat& frame);

  LedTrackerParams p_;
  cv::Mat kernel_, coarse_kernel_, join_, coarse_join_, coarse_;
  cv::Mat background_, diff_, mask_, labels_, comp_stats_, centroids_;  // reused buffers
  struct Past {
    double t, column, row;
  };
  std::deque<Past> past_;  ///< the last two fixes, newest last
  LedTrackerStats stats_;
};

/// Learns the LED's rest column while the beam is still: the first run of `frames`
/// consecutive fixes that all lie within +-tolerance px of their mean gives x_rest = mean.
/// A miss (no fix) restarts the run.
class RestColumnLearner {
 public:
  RestColumnLearner(int frames = 30, double tolerance = 0.5) : frames_(frames), tolerance_(tolerance) {}
  /// Feeds one fix; returns the rest column once learned (and for ever after).
  std::optional<double> add(double column);
  void miss() { run_.clear(); }
  std::optional<double> rest() const { return rest_; }

 private:
  int frames_;
  double tolerance_;
  std::deque<double> run_;
  std::optional<double> rest_;
};

}  // namespace tipcast::vision
