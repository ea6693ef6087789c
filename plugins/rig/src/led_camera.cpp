#include "tipcast/rig/led_camera.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace tipcast::rig {

namespace {
constexpr int kNoiseFrames = 8;
double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
}  // namespace

void LedCameraParams::describe(FieldList<LedCameraParams>& f) {
  using P = LedCameraParams;
  f.field(&P::fps_min, "camera_fps_min", "camera frame rate, lowest (section 5.7.1)").unit("Hz").range(0.1, 1000);
  f.field(&P::fps_max, "camera_fps_max", "camera frame rate, highest").unit("Hz").range(0.1, 1000);
  f.field(&P::width, "camera_width", "camera frame width").unit("px").range(8, 8192);
  f.field(&P::height, "camera_height", "camera frame height").unit("px").range(8, 8192);
  f.field(&P::x_rest, "camera_x_rest", "LED column at zero deflection").unit("px").range(-1e5, 1e5);
  f.field(&P::px_per_m, "camera_px_per_m", "image scale at the tip (26.02 px/cm, section 3.2.4)").unit("px/m").range(1, 1e7);
  f.field(&P::exposure, "camera_exposure", "exposure time (section 4.2.5)").unit("s").range(1e-6, 1);
  f.field(&P::lag_mean, "camera_lag_mean", "mean mid-exposure to arrival lag (sections 4.2.5, 6.3.3)").unit("s").range(0, 10);
  f.field(&P::lag_spread, "camera_lag_spread", "lag standard deviation").unit("s").range(0, 1);
  f.field(&P::drop_probability, "camera_drop_probability", "probability a frame is lost").range(0, 0.99);
  f.field(&P::noise, "camera_noise", "camera temporal noise (grey levels, sd)").range(0, 100);
}

std::optional<FieldProblem> LedCameraParams::validate() const {
  const std::pair<bool, FieldProblem> checks[] = {
      {fps_min > 0 && fps_max >= fps_min, {"camera_fps_min", "must be > 0 and <= camera_fps_max"}},
      {width >= 8 && width <= 8192, {"camera_width", "must be 8..8192 px"}},
      {height >= 8 && height <= 8192, {"camera_height", "must be 8..8192 px"}},
      {spot_sigma > 0.1, {"camera_spot_sigma", "must be above 0.1 px"}},
      {exposure > 0 && exposure < 1.0 / fps_max, {"camera_exposure", "must be positive and shorter than a frame"}},
      {blur_samples >= 1 && blur_samples <= 64, {"camera_blur_samples", "must be 1..64"}},
      {lag_mean >= 0, {"camera_lag_mean", "must not be negative"}},
      {lag_spread >= 0, {"camera_lag_spread", "must not be negative"}},
      {drop_probability >= 0 && drop_probability < 1, {"camera_drop_probability", "must be in [0, 1)"}},
      {noise >= 0, {"camera_noise", "must not be negative"}},
      {pattern_noise >= 0, {"camera_pattern_noise", "must not be negative"}},
  };
  for (const auto& [ok, problem] : checks) {
    if (!ok) return problem;
  }
  return std::nullopt;
}

LedCamera::LedCamera(const LedCameraParams& p, std::uint64_t seed, Time first_start)
    : p_(p),
      timing_(sensor_seed(seed, 0xCA3E7A)),
      lag_noise_(sensor_seed(seed, 0xCA3E7B)),
      pixel_noise_(sensor_seed(seed, 0xCA3E7C)),
      choose_(sensor_seed(seed, 0xCA3E7E)) {
  if (auto problem = p_.validate()) throw std::invalid_argument(problem->field + " " + problem->message);
  // Fixed-pattern noise is the same in every frame; temporal noise is drawn per frame
  // in the rendered region and taken from a few pre-drawn frames elsewhere.
  Gaussian pattern(sensor_seed(seed, 0xCA3E7D));
  pattern_ = cv::Mat(p_.height, p_.width, CV_32F);
  cv::Mat& base = pattern_;
  for (int r = 0; r < p_.height; ++r) {
    float* row = base.ptr<float>(r);
    for (int c = 0; c < p_.width; ++c) row[c] = static_cast<float>(p_.background + p_.pattern_noise * pattern());
  }
  for (int k = 0; k < kNoiseFrames; ++k) {
    cv::Mat frame(p_.height, p_.width, CV_8U);
    for (int r = 0; r < p_.height; ++r) {
      const float* b = base.ptr<float>(r);
      std::uint8_t* row = frame.ptr<std::uint8_t>(r);
      for (int c = 0; c < p_.width; ++c) {
        row[c] = cv::saturate_cast<std::uint8_t>(std::lround(b[c] + p_.noise * pixel_noise_()));
      }
    }
    noise_frames_.push_back(frame);
  }
  row_profile_.resize(static_cast<std::size_t>(p_.height));
  for (int r = 0; r < p_.height; ++r) {
    const double d = (r - p_.y_spot) / p_.spot_sigma;
    row_profile_[static_cast<std::size_t>(r)] = std::exp(-0.5 * d * d);
  }
  plan(first_start);
}

void LedCamera::plan(Time start) {
  CameraFrameTiming f;
  f.start = start;
  const Time exposure = seconds_to_time(p_.exposure);
  f.end = start + exposure;
  f.mid = start + exposure / 2;
  const int n = p_.blur_samples;
  for (int k = 0; k < n; ++k) f.blur_times.push_back(start + (exposure * (2 * k + 1)) / (2 * n));
  double lag = p_.lag_mean + p_.lag_spread * std::clamp(lag_noise_(), -3.0, 3.0);
  lag = std::max(lag, p_.exposure / 2);  // a frame cannot arrive before its exposure ends
  f.available = std::max(f.mid + seconds_to_time(lag), last_available_ + 1);
  f.dropped = uniform01(timing_) < p_.drop_probability;
  next_ = std::move(f);
}

void LedCamera::advance() {
  last_available_ = next_.available;
  const double period = 1.0 / p_.fps_max + uniform01(timing_) * (1.0 / p_.fps_min - 1.0 / p_.fps_max);
  ++frame_index_;
  plan(next_.start + seconds_to_time(period));
}

cv::Mat LedCamera::render(std::span<const double> tip_w) {
  if (tip_w.size() != next_.blur_times.size()) throw std::invalid_argument("LedCamera::render: one deflection per blur time");
  cv::Mat frame = noise_frames_[static_cast<std::size_t>(choose_() % kNoiseFrames)].clone();
  std::vector<double> columns;
  for (double w : tip_w) columns.push_back(column(w));
  const auto [lo_it, hi_it] = std::minmax_element(columns.begin(), columns.end());
  const double reach = 5.0 * p_.spot_sigma;
  const int c0 = std::max(0, static_cast<int>(std::floor(*lo_it - reach)));
  const int c1 = std::min(p_.width - 1, static_cast<int>(std::ceil(*hi_it + reach)));
  const int r0 = std::max(0, static_cast<int>(std::floor(p_.y_spot - reach)));
  const int r1 = std::min(p_.height - 1, static_cast<int>(std::ceil(p_.y_spot + reach)));
  if (c0 > c1 || r0 > r1) return frame;  // the spot is out of view
  // The blurred spot is separable: a row profile times the exposure-averaged column profile.
  std::vector<double> col_profile(static_cast<std::size_t>(c1 - c0 + 1), 0.0);
  for (double x : columns) {
    for (int c = c0; c <= c1; ++c) {
      const double d = (c - x) / p_.spot_sigma;
      col_profile[static_cast<std::size_t>(c - c0)] += std::exp(-0.5 * d * d);
    }
  }
  const double scale = p_.spot_peak / static_cast<double>(columns.size());
  for (int r = r0; r <= r1; ++r) {
    std::uint8_t* row = frame.ptr<std::uint8_t>(r);
    const float* b = pattern_.ptr<float>(r);
    for (int c = c0; c <= c1; ++c) {
      const double v = b[c] + scale * row_profile_[static_cast<std::size_t>(r)] * col_profile[static_cast<std::size_t>(c - c0)] +
                       p_.noise * pixel_noise_();
      row[c] = cv::saturate_cast<std::uint8_t>(std::lround(v));
    }
  }
  return frame;
}

}  // namespace tipcast::rig
