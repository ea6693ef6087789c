// The CMOS camera at the beam's root looking at the tip LED (thesis sections 3.2.4,
// 4.2.5, 5.7.1, 6.3.3): the frames and their timing.
//
//   frames      about 57-60 fps: each frame period drawn uniformly in [1/fps_max, 1/fps_min]
//   exposure    16 ms; the LED is rendered at `blur_samples` instants across it and averaged
//               (motion blur); the frame's `t` is mid-exposure
//   image       8-bit, width x height, dark background with fixed-pattern and temporal
//               noise; the LED a Gaussian spot at column x_rest - w * px_per_m (26.02 px/cm)
//   lag         t_avail - t ~ N(lag_mean, lag_spread), clipped to +-3 spreads (mean 0.097 s)
//   drops       each frame lost with probability drop_probability (never published)
//
// Only the columns the spot can reach during the exposure are rendered; the rest of the
// frame is one of a few pre-drawn noise frames, so rendering stays cheap.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "tipcast/rig/sensor_random.hpp"
#include "tipcast/sdk/params.hpp"
#include "tipcast/time.hpp"

namespace tipcast::rig {

/// The camera's options; described under the rig nodes' `camera_*` names (the spot's
/// shape, the background, the fixed-pattern noise and the blur instants are not
/// parameters; y_spot is the middle row, set by the node from the height).
struct LedCameraParams {
  double fps_min = 57.0, fps_max = 60.0;  ///< frame rate range (section 5.7.1)
  int width = 430, height = 64;           ///< pixels (the thesis's full-rate frame)
  double px_per_m = 2602.0;               ///< 26.02 px/cm (section 3.2.4)
  double x_rest = 215.0;                  ///< column of the LED at w = 0, px
  double y_spot = 32.0;                   ///< row of the LED, px
  double spot_sigma = 2.0;                ///< Gaussian spot radius, px
  double spot_peak = 220.0;               ///< spot brightness above the background, grey levels
  double background = 12.0;               ///< dark scene level
  double noise = 2.0;                     ///< temporal noise, grey levels (sd)
  double pattern_noise = 1.0;             ///< fixed-pattern noise, grey levels (sd)
  double exposure = 0.016;                ///< s (section 4.2.5)
  int blur_samples = 8;                   ///< instants the exposure is rendered at
  double lag_mean = 0.097;                ///< s, mid-exposure to arrival (sections 4.2.5, 6.3.3)
  double lag_spread = 0.003;              ///< s (sd)
  double drop_probability = 0.01;         ///< per frame

  static void describe(FieldList<LedCameraParams>& f);
  /// The first field that cannot work (frame rates ordered, exposure shorter than a
  /// frame, ...); LedCamera's constructor throws std::invalid_argument with it.
  std::optional<FieldProblem> validate() const;
};

/// One frame's timing.
struct CameraFrameTiming {
  Time start = 0, mid = 0, end = 0;  ///< exposure
  Time available = 0;                ///< t_avail
  bool dropped = false;
  std::vector<Time> blur_times;      ///< where to sample the tip deflection
};

class LedCamera {
 public:
  LedCamera(const LedCameraParams& p, std::uint64_t seed, Time first_start = 0);
  /// The frame being exposed next; advance() moves to the one after.
  const CameraFrameTiming& next() const { return next_; }
  void advance();
  /// Renders the frame from the tip deflection at next().blur_times (m, lag positive).
  cv::Mat render(std::span<const double> tip_w);
  /// Column of the spot for deflection w.
  double column(double w) const { return p_.x_rest - w * p_.px_per_m; }
  const LedCameraParams& params() const { return p_; }

 private:
  void plan(Time start);
  LedCameraParams p_;
  std::mt19937_64 timing_;
  Gaussian lag_noise_, pixel_noise_;
  std::mt19937_64 choose_;
  cv::Mat pattern_;  ///< background plus fixed-pattern noise, CV_32F
  std::vector<cv::Mat> noise_frames_;
  std::vector<double> row_profile_;
  CameraFrameTiming next_;
  Time last_available_ = -1;
  std::uint64_t frame_index_ = 0;
};

}  // namespace tipcast::rig
