// The upward webcam on the platform looking at the black ceiling marker (thesis sections
// 3.2.3, 3.2.5, 4.2.1-4.2.3): the frames and their timing.
//
//   frames      30 fps exactly (frame k starts at k / fps), 640 x 480, 8-bit grey
//   geometry    pinhole looking straight up at a ceiling `ceiling_height` (2.4 m) above the
//               lens; image columns along the platform's x, rows along y; the 48 mm square
//               marker at (marker_x, marker_y) on the ceiling, so it moves towards smaller
//               columns as the platform moves forward. The focal length 554.3 px gives a
//               60 deg horizontal (46.8 deg vertical) field of view: the ceiling seen is
//               2.77 m x 2.08 m, 4.33 mm per pixel at the centre, the marker 11 px wide.
//   distortion  radial, x_d = x_n (1 + k1 r^2) on normalised coordinates; k1 = -0.0933
//               (barrel) makes the uncorrected error of the pinhole conversion 28 mm
//               (section 4.2.1) at 1.2 m off-axis (x_n = 0.5, the edge of the range taken
//               as useful: beyond it the marker nears the frame's edge at 1.39 m), growing
//               as the cube of the offset (3.5 mm at 0.6 m, 0 on the axis)
//   lighting    a white ceiling under uneven illumination: a linear gradient (top left
//               brighter, bottom right darker, Fig. 3.9) times a quadratic vignetting;
//               the marker reflects `marker_reflectance` of the light falling on it
//   exposure    33 ms; the platform position is sampled at `blur_samples` instants and
//               interpolated so the marker is drawn every <= 0.25 px of travel (motion
//               blur), then a Gaussian defocus of the fixed-focus lens. A "black" colour
//               threshold at 25 % of the local ceiling level then keeps too little of the
//               marker above about 40-50 cm/s (section 4.2.3: unrecognisable at 60-80 cm/s)
//   noise       fixed-pattern plus temporal Gaussian noise, from seeded generators
//   timing      t mid-exposure; t_avail = t + lag (0.05 s) with a small spread
//
// Only the rectangle the marker can reach during the exposure is rendered; the rest of
// the frame is one of a few pre-drawn noisy frames of the lit ceiling.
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

/// The webcam's options; described under rig.mflm's `webcam_*` names (the blur instants,
/// the marker's reflectance and the fixed-pattern noise are not parameters).
struct WebcamParams {
  double fps = 30.0;                   ///< frame rate (section 5.7.1: its maximum, 30 fps)
  int width = 640, height = 480;       ///< pixels (section 3.2.3)
  double focal_px = 554.3;             ///< focal length in pixels: 60 deg horizontal field of view
  double ceiling_height = 2.4;         ///< lens to ceiling, m (section 3.2.3)
  double marker_size = 0.048;          ///< side of the black square marker, m
  double marker_x = 0.0;               ///< marker position on the ceiling, m: above the start
  double marker_y = 0.0;               ///< ... and across the path, m
  double k1 = -0.0933;                 ///< radial distortion: 28 mm error at 1.2 m off-axis
  double exposure = 0.033;             ///< s
  int blur_samples = 8;                ///< platform positions sampled across the exposure
  double defocus = 0.8;                ///< Gaussian blur of the fixed-focus lens, px (sd)
  double ceiling_level = 180.0;        ///< white ceiling at the image centre, grey levels
  double gradient = 0.3;               ///< illumination +-30 % from top-left to bottom-right
  double vignetting = 0.3;             ///< illumination falls by 30 % at the corners
  double marker_reflectance = 0.08;    ///< black anti-reflective marker
  double noise = 3.0;                  ///< temporal noise, grey levels (sd)
  double pattern_noise = 1.5;          ///< fixed-pattern noise, grey levels (sd)
  double lag = 0.05;                   ///< s, mid-exposure to arrival
  double lag_spread = 0.002;           ///< s (sd, clipped to +-3 sd)
  double drop_probability = 0.01;      ///< chance a frame is lost on the USB link

  static void describe(FieldList<WebcamParams>& f);
  /// The first field that cannot work (exposure at most a frame period, ...); Webcam's
  /// constructor throws std::invalid_argument with it.
  std::optional<FieldProblem> validate() const;
};

/// One webcam frame's timing.
struct WebcamFrameTiming {
  Time start = 0, mid = 0, end = 0;  ///< exposure
  Time available = 0;                ///< t_avail
  std::vector<Time> blur_times;      ///< where to sample the platform position
  bool dropped = false;              ///< lost: exposed but never delivered
};

class Webcam {
 public:
  Webcam(const WebcamParams& p, std::uint64_t seed, Time first_start = 0);
  /// The frame being exposed next; advance() moves to the one after.
  const WebcamFrameTiming& next() const { return next_; }
  void advance();
  /// Renders the frame from the platform position (m) at next().blur_times.
  cv::Mat render(std::span<const double> platform_x);
  /// Image position (px, distorted) of a ceiling point at (x, y) m relative to the lens.
  cv::Point2d project(double x, double y) const;
  /// Image position of the marker's centre with the platform at `platform_x`.
  cv::Point2d marker_pixel(double platform_x) const { return project(p_.marker_x - platform_x, p_.marker_y); }
  /// The platform position an undistorted pinhole model reads from the marker's column
  /// (the thesis's pixel-gain conversion, eq. 3.11, with the gain at the image centre).
  double platform_from_column(double u) const { return p_.marker_x - (u - cx_) * p_.ceiling_height / p_.focal_px; }
  /// Illumination of the bare ceiling at pixel (c, r), grey levels.
  double ceiling(int c, int r) const { return illumination_.at<float>(r, c); }
  const WebcamParams& params() const { return p_; }

 private:
  void plan(std::uint64_t index);
  cv::Mat frame_buffer(std::size_t k);
  WebcamParams p_;
  double cx_, cy_;
  Time first_start_;
  Gaussian lag_noise_, pixel_noise_;
  std::mt19937_64 choose_, drop_;
  cv::Mat illumination_, pattern_;  ///< CV_32F
  std::vector<cv::Mat> noise_frames_;
  std::vector<cv::Mat> pool_;     ///< one reusable frame buffer per noise frame
  std::vector<cv::Rect> dirty_;   ///< where each buffer differs from its noise frame
  std::size_t last_buffer_ = 0;
  WebcamFrameTiming next_;
  Time last_available_ = -1;
  std::uint64_t frame_index_ = 0;
};

}  // namespace tipcast::rig
