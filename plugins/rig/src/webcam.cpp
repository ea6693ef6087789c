#include "tipcast/rig/webcam.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <limits>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "tipcast/opencv_threads.hpp"

namespace tipcast::rig {

namespace {
constexpr int kNoiseFrames = 8;
constexpr int kSuper = 4;                 // supersampling of the marker's coverage
constexpr double kMaxStepPx = 0.25;       // marker drawn at least every quarter pixel of travel
constexpr int kMaxSubInstants = 512;
constexpr int kEdgePoints = 3;            // points per marker edge (distortion bends them)
}  // namespace

void WebcamParams::describe(FieldList<WebcamParams>& f) {
  using P = WebcamParams;
  f.field(&P::fps, "webcam_fps", "webcam frame rate (section 5.7.1)").unit("Hz").range(0.1, 1000);
  f.field(&P::width, "webcam_width", "webcam frame width").unit("px").range(8, 8192);
  f.field(&P::height, "webcam_height", "webcam frame height").unit("px").range(8, 8192);
  f.field(&P::focal_px, "webcam_focal", "webcam focal length (554.3 px: 60 deg horizontal field of view at 640 px)")
      .unit("px")
      .range(1, 1e6);
  f.field(&P::ceiling_height, "webcam_ceiling_height", "webcam lens to ceiling (section 3.2.3)").unit("m").range(0.01, 100);
  f.field(&P::marker_size, "webcam_marker_size", "side of the black square ceiling marker").unit("m").range(1e-4, 10);
  f.field(&P::marker_x, "webcam_marker_x", "ceiling marker along the path (0: above the start)").unit("m").range(-1e4, 1e4);
  f.field(&P::marker_y, "webcam_marker_y", "ceiling marker across the path").unit("m").range(-1e4, 1e4);
  f.field(&P::k1, "webcam_k1", "radial distortion k1 (-0.0933: 28 mm uncorrected error at 1.2 m off-axis, section 4.2.1)")
      .range(-10, 10);
  f.field(&P::exposure, "webcam_exposure", "webcam exposure (motion blur, section 4.2.3)").unit("s").range(1e-6, 10);
  f.field(&P::defocus, "webcam_defocus", "fixed-focus lens blur (Gaussian sd)").unit("px").range(0, 20);
  f.field(&P::lag, "webcam_lag", "mean mid-exposure to arrival lag").unit("s").range(0, 10);
  f.field(&P::lag_spread, "webcam_lag_spread", "webcam lag standard deviation").unit("s").range(0, 1);
  f.field(&P::ceiling_level, "webcam_ceiling_level", "white ceiling at the image centre (grey levels)").range(0, 255);
  f.field(&P::gradient, "webcam_gradient", "illumination gradient, +- fraction top-left to bottom-right (Fig. 3.9)")
      .range(0, 0.99);
  f.field(&P::vignetting, "webcam_vignetting", "illumination fall-off at the corners (fraction)").range(0, 0.99);
  f.field(&P::noise, "webcam_noise", "webcam temporal noise (grey levels, sd)").range(0, 100);
  f.field(&P::drop_probability, "webcam_drop_probability", "probability a webcam frame is lost").range(0, 0.99);
}

std::optional<FieldProblem> WebcamParams::validate() const {
  const std::pair<bool, FieldProblem> checks[] = {
      {fps > 0 && fps <= 1000, {"webcam_fps", "must be in (0, 1000]"}},
      {width >= 8 && width <= 8192, {"webcam_width", "must be 8..8192 px"}},
      {height >= 8 && height <= 8192, {"webcam_height", "must be 8..8192 px"}},
      {focal_px > 1, {"webcam_focal", "must be above 1 px"}},
      {ceiling_height > 0, {"webcam_ceiling_height", "must be positive"}},
      {marker_size > 0, {"webcam_marker_size", "must be positive"}},
      {exposure > 0 && exposure <= 1.0 / fps, {"webcam_exposure", "must be positive and at most a frame period"}},
      {blur_samples >= 1 && blur_samples <= 64, {"webcam_blur_samples", "must be 1..64"}},
      {defocus >= 0 && defocus <= 20, {"webcam_defocus", "must be 0..20 px"}},
      {marker_reflectance >= 0 && marker_reflectance <= 1, {"webcam_marker_reflectance", "must be in [0, 1]"}},
      {gradient >= 0 && gradient < 1, {"webcam_gradient", "must be in [0, 1)"}},
      {vignetting >= 0 && vignetting < 1, {"webcam_vignetting", "must be in [0, 1)"}},
      {lag >= 0, {"webcam_lag", "must not be negative"}},
      {lag_spread >= 0, {"webcam_lag_spread", "must not be negative"}},
      {noise >= 0, {"webcam_noise", "must not be negative"}},
      {pattern_noise >= 0, {"webcam_pattern_noise", "must not be negative"}},
      {drop_probability >= 0 && drop_probability < 1, {"webcam_drop_probability", "must be in [0, 1)"}},
  };
  for (const auto& [ok, problem] : checks) {
    if (!ok) return problem;
  }
  return std::nullopt;
}

Webcam::Webcam(const WebcamParams& p, std::uint64_t seed, Time first_start)
    : p_(p),
      cx_((p.width - 1) / 2.0),
      cy_((p.height - 1) / 2.0),
      first_start_(first_start),
      lag_noise_(sensor_seed(seed, 0x3EBCA1)),
      pixel_noise_(sensor_seed(seed, 0x3EBCA2)),
      choose_(sensor_seed(seed, 0x3EBCA3)),
      drop_(sensor_seed(seed, 0x3EBCA5)) {
  if (auto problem = p_.validate()) throw std::invalid_argument(problem->field + " " + problem->message);
  keep_opencv_on_calling_thread();
  Gaussian pattern(sensor_seed(seed, 0x3EBCA4));
  illumination_ = cv::Mat(p_.height, p_.width, CV_32F);
  pattern_ = cv::Mat(p_.height, p_.width, CV_32F);
  // Fixed-pattern noise of a CMOS sensor's column and row amplifiers: an offset per column
  // plus one per row (together pattern_noise sd).
  std::vector<double> column_offset(static_cast<std::size_t>(p_.width)), row_offset(static_cast<std::size_t>(p_.height));
  for (double& o : column_offset) o = p_.pattern_noise * std::sqrt(0.5) * pattern();
  for (double& o : row_offset) o = p_.pattern_noise * std::sqrt(0.5) * pattern();
  const double rho2_max = cx_ * cx_ + cy_ * cy_;
  for (int r = 0; r < p_.height; ++r) {
    float* light = illumination_.ptr<float>(r);
    float* fixed = pattern_.ptr<float>(r);
    const double b = (r - cy_) / cy_;
    for (int c = 0; c < p_.width; ++c) {
      const double a = (c - cx_) / cx_;
      const double rho2 = ((c - cx_) * (c - cx_) + (r - cy_) * (r - cy_)) / rho2_max;
      light[c] = static_cast<float>(p_.ceiling_level * (1.0 - p_.gradient * 0.5 * (a + b)) * (1.0 - p_.vignetting * rho2));
      fixed[c] = static_cast<float>(column_offset[static_cast<std::size_t>(c)] + row_offset[static_cast<std::size_t>(r)]);
    }
  }
  // The temporal noise outside the marker comes from kNoiseFrames pre-drawn frames, all cut
  // from one noise field at column offsets 0..kNoiseFrames-1: each pixel still sees
  // independent values from frame to frame, for a tenth of the normal draws.
  cv::Mat field(p_.height, p_.width + kNoiseFrames - 1, CV_32F);
  for (int r = 0; r < field.rows; ++r) {
    float* row = field.ptr<float>(r);
    for (int c = 0; c < field.cols; ++c) row[c] = static_cast<float>(p_.noise * pixel_noise_());
  }
  cv::Mat lit = illumination_ + pattern_;
  for (int k = 0; k < kNoiseFrames; ++k) {
    cv::Mat frame;
    cv::Mat(lit + field.colRange(k, k + p_.width)).convertTo(frame, CV_8U);  // rounds and saturates
    noise_frames_.push_back(frame);
  }
  plan(0);
}

void Webcam::plan(std::uint64_t index) {
  WebcamFrameTiming f;
  f.start = first_start_ + static_cast<Time>(std::llround(static_cast<double>(index) * 1e9 / p_.fps));
  const Time exposure = seconds_to_time(p_.exposure);
  f.end = f.start + exposure;
  f.mid = f.start + exposure / 2;
  const int n = p_.blur_samples;
  for (int k = 0; k < n; ++k) f.blur_times.push_back(f.start + (exposure * (2 * k + 1)) / (2 * n));
  double lag = p_.lag + p_.lag_spread * std::clamp(lag_noise_(), -3.0, 3.0);
  lag = std::max(lag, p_.exposure / 2);  // a frame cannot arrive before its exposure ends
  f.available = std::max(f.mid + seconds_to_time(lag), last_available_ + 1);
  f.dropped = static_cast<double>(drop_() >> 11) * 0x1.0p-53 < p_.drop_probability;  // 53-bit uniform
  next_ = std::move(f);
}

void Webcam::advance() {
  last_available_ = next_.available;
  ++frame_index_;
  plan(frame_index_);
}

cv::Point2d Webcam::project(double x, double y) const {
  const double xn = x / p_.ceiling_height, yn = y / p_.ceiling_height;
  const double s = 1.0 + p_.k1 * (xn * xn + yn * yn);
  return {cx_ + p_.focal_px * xn * s, cy_ + p_.focal_px * yn * s};
}

cv::Mat Webcam::frame_buffer(std::size_t k) {
  // A published frame is shared, never written again; once every reader has let go of it
  // (the pool holds the only reference) its buffer is reused: only the marker's last
  // rectangle needs the noise frame copied back, instead of the whole 300 kB.
  if (pool_.size() != noise_frames_.size()) {
    pool_.assign(noise_frames_.size(), cv::Mat());
    dirty_.assign(noise_frames_.size(), cv::Rect());
  }
  cv::Mat& buffer = pool_[k];
  if (buffer.empty() || buffer.u == nullptr || buffer.u->refcount > 1) {
    buffer = noise_frames_[k].clone();
  } else if (dirty_[k].area() > 0) {
    noise_frames_[k](dirty_[k]).copyTo(buffer(dirty_[k]));
  }
  dirty_[k] = cv::Rect();
  last_buffer_ = k;
  return buffer;
}

cv::Mat Webcam::render(std::span<const double> platform_x) {
  const std::size_t n = next_.blur_times.size();
  if (platform_x.size() != n) throw std::invalid_argument("Webcam::render: one platform position per blur time");
  cv::Mat frame = frame_buffer(static_cast<std::size_t>(choose_() % kNoiseFrames));

  // Platform position across the exposure: piecewise linear through the samples (taken at
  // the middles of n equal parts), extended with the end slopes; sampled at m instants
  // close enough that the marker moves at most kMaxStepPx between them.
  auto position = [&](double s) {  // s in [0, 1] over the exposure
    if (n == 1) return platform_x[0];
    const double k = s * static_cast<double>(n) - 0.5;
    const auto i = static_cast<std::size_t>(std::clamp(std::floor(k), 0.0, static_cast<double>(n - 2)));
    const double f = k - static_cast<double>(i);
    return platform_x[i] + f * (platform_x[i + 1] - platform_x[i]);
  };
  const double travel_px = std::abs(position(1.0) - position(0.0)) * p_.focal_px / p_.ceiling_height * 1.5;
  const int m = std::clamp(static_cast<int>(std::ceil(travel_px / kMaxStepPx)), static_cast<int>(n), kMaxSubInstants);

  // Marker outline (kEdgePoints per edge, distorted) at each instant; skipped where the
  // lens model folds back (far outside the field of view).
  const double fold_r2 = p_.k1 < 0 ? 1.0 / (3.0 * -p_.k1) : 1e300;
  const double h = p_.marker_size / 2;
  std::vector<std::vector<cv::Point2d>> outlines;
  std::vector<int> weights;  // instants at the same position share one outline (a still platform: one)
  outlines.reserve(static_cast<std::size_t>(m));
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  double last_x = std::numeric_limits<double>::quiet_NaN();
  for (int j = 0; j < m; ++j) {
    const double x = p_.marker_x - position((2.0 * j + 1.0) / (2.0 * m));
    if (x == last_x) {
      ++weights.back();
      continue;
    }
    const double y = p_.marker_y;
    const double reach = (std::abs(x) + h) / p_.ceiling_height, across = (std::abs(y) + h) / p_.ceiling_height;
    if (reach * reach + across * across >= fold_r2) continue;
    std::vector<cv::Point2d> outline;
    const double corner[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
    for (int e = 0; e < 4; ++e) {
      const double* a = corner[e];
      const double* b = corner[(e + 1) % 4];
      for (int q = 0; q < kEdgePoints; ++q) {
        const double t = static_cast<double>(q) / kEdgePoints;
        const cv::Point2d px = project(x + a[0] + t * (b[0] - a[0]), y + a[1] + t * (b[1] - a[1]));
        u0 = std::min(u0, px.x), u1 = std::max(u1, px.x), v0 = std::min(v0, px.y), v1 = std::max(v1, px.y);
        outline.push_back(px);
      }
    }
    outlines.push_back(std::move(outline));
    weights.push_back(1);
    last_x = x;
  }
  if (outlines.empty()) return frame;
  const int margin = static_cast<int>(std::ceil(3.0 * p_.defocus)) + 2;
  const int c0 = std::max(0, static_cast<int>(std::floor(u0)) - margin);
  const int c1 = std::min(p_.width - 1, static_cast<int>(std::ceil(u1)) + margin);
  const int r0 = std::max(0, static_cast<int>(std::floor(v0)) - margin);
  const int r1 = std::min(p_.height - 1, static_cast<int>(std::ceil(v1)) + margin);
  if (c0 > c1 || r0 > r1) return frame;  // the marker is out of view
  const int w = c1 - c0 + 1, hgt = r1 - r0 + 1;
  dirty_[last_buffer_] = cv::Rect(c0, r0, w, hgt);

  // Exposure-averaged coverage: each outline filled on a supersampled grid (sub-pixel
  // vertices, 8 fractional bits), counted, then averaged down to pixels.
  constexpr int kShift = 8;
  cv::Mat count(hgt * kSuper, w * kSuper, CV_16U, cv::Scalar(0)), once(count.size(), CV_16U);
  std::vector<cv::Point> pts;
  for (std::size_t o = 0; o < outlines.size(); ++o) {
    const auto& outline = outlines[o];
    pts.clear();
    for (const cv::Point2d& px : outline) {
      // Pixel c covers [c - 0.5, c + 0.5]; its kSuper sub-pixels have centres at integers.
      const double su = (px.x - c0 + 0.5) * kSuper - 0.5, sv = (px.y - r0 + 0.5) * kSuper - 0.5;
      pts.emplace_back(static_cast<int>(std::lround(su * (1 << kShift))), static_cast<int>(std::lround(sv * (1 << kShift))));
    }
    once.setTo(0);
    const cv::Point* poly = pts.data();
    const int npts = static_cast<int>(pts.size());
    cv::fillPoly(once, &poly, &npts, 1, cv::Scalar(weights[o]), cv::LINE_8, kShift);
    count += once;
  }
  cv::Mat coverage;
  count.convertTo(coverage, CV_32F, 1.0 / static_cast<double>(m));
  cv::resize(coverage, coverage, cv::Size(w, hgt), 0, 0, cv::INTER_AREA);
  if (p_.defocus > 0) cv::GaussianBlur(coverage, coverage, cv::Size(0, 0), p_.defocus, p_.defocus, cv::BORDER_REPLICATE);

  const float absorb = static_cast<float>(1.0 - p_.marker_reflectance);
  for (int r = 0; r < hgt; ++r) {
    const float* light = illumination_.ptr<float>(r0 + r) + c0;
    const float* fixed = pattern_.ptr<float>(r0 + r) + c0;
    const float* cov = coverage.ptr<float>(r);
    std::uint8_t* row = frame.ptr<std::uint8_t>(r0 + r) + c0;
    for (int c = 0; c < w; ++c) {
      const double v = light[c] * (1.0f - absorb * cov[c]) + fixed[c] + p_.noise * pixel_noise_();
      row[c] = cv::saturate_cast<std::uint8_t>(std::lround(v));
    }
  }
  return frame;
}

}  // namespace tipcast::rig
