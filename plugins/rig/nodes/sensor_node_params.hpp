// Parameter declarations of the rig's sensors, shared by rig.mflm and the bench-rig nodes
// (rig.beam_bench, rig.linear_track): one definition of each sensor's names, defaults, units
// and ranges, so a sensor is configured the same way on every rig. Each group declares
// its parameters in setup() and builds the sensor's parameter struct in configure()
// (throwing ConfigError for combinations that cannot work). CameraDriver runs a
// LedCamera inside a source node: it samples the tip at the exposure's blur instants and
// publishes each frame at its last one, delivered at t_avail.
#pragma once

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tipcast/node.hpp"
#include "tipcast/rig/accelerometer.hpp"
#include "tipcast/rig/ir_range.hpp"
#include "tipcast/rig/led_camera.hpp"
#include "tipcast/rig/webcam.hpp"

namespace tipcast::rig {

struct AccelParamDecl {
  Param<double> rate, noise_window, bias_std, bias_tau, supply, adc_range;
  Param<std::int64_t> adc_bits;
  Param<std::vector<double>> offset, gain, cross_axis, bandwidth, noise_pp;

  void declare(NodeSpec& spec) {
    const AccelerometerParams a;
    auto vec = [](const auto& arr) { return std::vector<double>(arr.begin(), arr.end()); };
    spec.param(rate, "accel_rate", a.rate, "accelerometer sample rate (section 3.1.3)").unit("Hz").range(1, 1e6);
    spec.param(offset, "accel_offset", vec(a.offset), "accelerometer x, y, z output at 0 g (Table 4.2)").unit("V").range(-10, 10);
    spec.param(gain, "accel_gain", vec(a.gain), "accelerometer x, y, z gain (Table 4.2)").unit("V/g").range(-10, 10);
    spec.param(cross_axis, "accel_cross_axis", vec(a.cross_axis),
               "cross-axis sensitivities c_xy, c_xz, c_yx, c_yz, c_zx, c_zy (Table 4.3; datasheet: up to 5 %)")
        .range(-1, 1);
    spec.param(bandwidth, "accel_bandwidth", vec(a.bandwidth), "x, y, z bandwidth of the single-pole output filter (section 3.1.3)")
        .unit("Hz")
        .range(1e-3, 1e6);
    spec.param(noise_pp, "accel_noise_pp", vec(a.noise_pp),
               "x, y, z white noise: expected peak to peak at rest over accel_noise_window (section 4.1.1)")
        .unit("m/s^2")
        .range(0, 1e3);
    spec.param(noise_window, "accel_noise_window", a.noise_window, "window over which accel_noise_pp is the expected range")
        .unit("s")
        .range(1e-3, 1e4);
    spec.param(bias_std, "accel_bias_std", a.bias_std, "walking bias: stationary standard deviation (section 4.1.4)")
        .unit("m/s^2")
        .range(0, 100);
    spec.param(bias_tau, "accel_bias_tau", a.bias_tau, "walking bias: correlation time (0: white)").unit("s").range(0, 1e6);
    spec.param(supply, "accel_supply", a.supply, "supply voltage: the outputs clip to [0, supply]").unit("V").range(0.1, 10);
    spec.param(adc_range, "accel_adc_range", a.adc_range, "acquisition input range +-accel_adc_range").unit("V").range(0.1, 100);
    spec.param(adc_bits, "accel_adc_bits", std::int64_t{a.adc_bits}, "acquisition resolution").range(1, 32);
  }

  AccelerometerParams build(double gravity) const {
    auto three = [](const Param<std::vector<double>>& v, const char* name, std::array<double, 3>& out) {
      if (v->size() != 3) throw ConfigError(std::string(name).append(" needs 3 values (x, y, z)"), name);
      std::copy(v->begin(), v->end(), out.begin());
    };
    AccelerometerParams p;
    p.rate = rate;
    three(offset, "accel_offset", p.offset);
    three(gain, "accel_gain", p.gain);
    three(bandwidth, "accel_bandwidth", p.bandwidth);
    three(noise_pp, "accel_noise_pp", p.noise_pp);
    if (cross_axis->size() != 6)
      throw ConfigError("accel_cross_axis needs 6 values (c_xy, c_xz, c_yx, c_yz, c_zx, c_zy)", "accel_cross_axis");
    std::copy(cross_axis->begin(), cross_axis->end(), p.cross_axis.begin());
    p.noise_window = noise_window;
    p.bias_std = bias_std;
    p.bias_tau = bias_tau;
    p.supply = supply;
    p.adc_range = adc_range;
    p.adc_bits = static_cast<int>(adc_bits.get());
    p.gravity = gravity;
    return p;
  }
};

struct IrParamDecl {
  Param<double> rate, curve_a, curve_b, standoff, d_min, d_max, noise;

  void declare(NodeSpec& spec) {
    const IrRangeParams ir;
    spec.param(rate, "ir_rate", ir.rate, "IR sensor sample rate (the thesis: 25 kHz)").unit("Hz").range(1, 25000);
    spec.param(curve_a, "ir_curve_a", ir.curve_a, "IR curve V = a / (d + b): a").unit("V m").range(1e-6, 100);
    spec.param(curve_b, "ir_curve_b", ir.curve_b, "IR curve V = a / (d + b): b").unit("m").range(-0.09, 10);
    spec.param(standoff, "ir_standoff", ir.standoff, "IR sensor to tip distance at rest (sensor on the base, ahead of the tip)")
        .unit("m")
        .range(0, 10);
    spec.param(d_min, "ir_d_min", ir.d_min, "IR sensor range: shortest distance (clamped below)").unit("m").range(0, 10);
    spec.param(d_max, "ir_d_max", ir.d_max, "IR sensor range: longest distance (clamped above)").unit("m").range(0, 10);
    spec.param(noise, "ir_noise", ir.noise, "IR output noise standard deviation").unit("V").range(0, 10);
  }

  IrRangeParams build() const {
    const IrRangeParams p{rate, curve_a, curve_b, standoff, d_min, d_max, noise};
    if (!(p.d_max > p.d_min)) throw ConfigError("ir_d_max must exceed ir_d_min", "ir_d_max");
    if (!(p.d_min + p.curve_b > 0)) throw ConfigError("ir_d_min + ir_curve_b must be positive", "ir_curve_b");
    return p;
  }
};

struct CameraParamDecl {
  Param<double> fps_min, fps_max, x_rest, px_per_m, exposure, lag_mean, lag_spread, drop_probability, noise;
  Param<std::int64_t> width, height;

  void declare(NodeSpec& spec) {
    const LedCameraParams cam;
    spec.param(fps_min, "camera_fps_min", cam.fps_min, "camera frame rate, lowest (section 5.7.1)").unit("Hz").range(0.1, 1000);
    spec.param(fps_max, "camera_fps_max", cam.fps_max, "camera frame rate, highest").unit("Hz").range(0.1, 1000);
    spec.param(width, "camera_width", std::int64_t{cam.width}, "camera frame width").unit("px").range(8, 8192);
    spec.param(height, "camera_height", std::int64_t{cam.height}, "camera frame height").unit("px").range(8, 8192);
    spec.param(x_rest, "camera_x_rest", cam.x_rest, "LED column at zero deflection").unit("px").range(-1e5, 1e5);
    spec.param(px_per_m, "camera_px_per_m", cam.px_per_m, "image scale at the tip (26.02 px/cm, section 3.2.4)")
        .unit("px/m")
        .range(1, 1e7);
    spec.param(exposure, "camera_exposure", cam.exposure, "exposure time (section 4.2.5)").unit("s").range(1e-6, 1);
    spec.param(lag_mean, "camera_lag_mean", cam.lag_mean, "mean mid-exposure to arrival lag (sections 4.2.5, 6.3.3)")
        .unit("s")
        .range(0, 10);
    spec.param(lag_spread, "camera_lag_spread", cam.lag_spread, "lag standard deviation").unit("s").range(0, 1);
    spec.param(drop_probability, "camera_drop_probability", cam.drop_probability, "probability a frame is lost").range(0, 0.99);
    spec.param(noise, "camera_noise", cam.noise, "camera temporal noise (grey levels, sd)").range(0, 100);
  }

  LedCameraParams build() const {
    LedCameraParams p;
    p.fps_min = fps_min;
    p.fps_max = fps_max;
    p.width = static_cast<int>(width.get());
    p.height = static_cast<int>(height.get());
    p.y_spot = p.height / 2.0;
    p.x_rest = x_rest;
    p.px_per_m = px_per_m;
    p.exposure = exposure;
    p.lag_mean = lag_mean;
    p.lag_spread = lag_spread;
    p.drop_probability = drop_probability;
    p.noise = noise;
    try {
      validate(p);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what(), "camera_exposure");
    }
    return p;
  }
};

struct WebcamParamDecl {
  Param<double> fps, focal, ceiling_height, marker_size, marker_x, marker_y, k1, exposure, defocus, lag, lag_spread,
      ceiling_level, gradient, vignetting, noise, drop_probability;
  Param<std::int64_t> width, height;

  void declare(NodeSpec& spec) {
    const WebcamParams web;
    spec.param(fps, "webcam_fps", web.fps, "webcam frame rate (section 5.7.1)").unit("Hz").range(0.1, 1000);
    spec.param(width, "webcam_width", std::int64_t{web.width}, "webcam frame width").unit("px").range(8, 8192);
    spec.param(height, "webcam_height", std::int64_t{web.height}, "webcam frame height").unit("px").range(8, 8192);
    spec.param(focal, "webcam_focal", web.focal_px, "webcam focal length (554.3 px: 60 deg horizontal field of view at 640 px)")
        .unit("px")
        .range(1, 1e6);
    spec.param(ceiling_height, "webcam_ceiling_height", web.ceiling_height, "webcam lens to ceiling (section 3.2.3)")
        .unit("m")
        .range(0.01, 100);
    spec.param(marker_size, "webcam_marker_size", web.marker_size, "side of the black square ceiling marker")
        .unit("m")
        .range(1e-4, 10);
    spec.param(marker_x, "webcam_marker_x", web.marker_x, "ceiling marker along the path (0: above the start)")
        .unit("m")
        .range(-1e4, 1e4);
    spec.param(marker_y, "webcam_marker_y", web.marker_y, "ceiling marker across the path").unit("m").range(-1e4, 1e4);
    spec.param(k1, "webcam_k1", web.k1, "radial distortion k1 (-0.0933: 28 mm uncorrected error at 1.2 m off-axis, section 4.2.1)")
        .range(-10, 10);
    spec.param(exposure, "webcam_exposure", web.exposure, "webcam exposure (motion blur, section 4.2.3)").unit("s").range(1e-6, 10);
    spec.param(defocus, "webcam_defocus", web.defocus, "fixed-focus lens blur (Gaussian sd)").unit("px").range(0, 20);
    spec.param(lag, "webcam_lag", web.lag, "mean mid-exposure to arrival lag").unit("s").range(0, 10);
    spec.param(lag_spread, "webcam_lag_spread", web.lag_spread, "webcam lag standard deviation").unit("s").range(0, 1);
    spec.param(ceiling_level, "webcam_ceiling_level", web.ceiling_level, "white ceiling at the image centre (grey levels)")
        .range(0, 255);
    spec.param(gradient, "webcam_gradient", web.gradient, "illumination gradient, +- fraction top-left to bottom-right (Fig. 3.9)")
        .range(0, 0.99);
    spec.param(vignetting, "webcam_vignetting", web.vignetting, "illumination fall-off at the corners (fraction)").range(0, 0.99);
    spec.param(noise, "webcam_noise", web.noise, "webcam temporal noise (grey levels, sd)").range(0, 100);
    spec.param(drop_probability, "webcam_drop_probability", web.drop_probability, "probability a webcam frame is lost")
        .range(0, 0.99);
  }

  WebcamParams build() const {
    WebcamParams p;
    p.fps = fps;
    p.width = static_cast<int>(width.get());
    p.height = static_cast<int>(height.get());
    p.focal_px = focal;
    p.ceiling_height = ceiling_height;
    p.marker_size = marker_size;
    p.marker_x = marker_x;
    p.marker_y = marker_y;
    p.k1 = k1;
    p.drop_probability = drop_probability;
    p.exposure = exposure;
    p.defocus = defocus;
    p.lag = lag;
    p.lag_spread = lag_spread;
    p.ceiling_level = ceiling_level;
    p.gradient = gradient;
    p.vignetting = vignetting;
    p.noise = noise;
    try {
      validate(p);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what(), "webcam_exposure");
    }
    return p;
  }
};

/// Runs a LedCamera in a source node that wakes at every instant step() returns.
class CameraDriver {
 public:
  void start(const LedCameraParams& p, std::uint64_t seed) {
    camera_.emplace(p, seed);
    blur_w_.clear();
  }
  bool started() const { return camera_.has_value(); }
  /// Next instant the camera needs the tip deflection at.
  Time next() const { return camera_->next().blur_times[blur_w_.size()]; }
  /// At `now` with tip deflection `w`: samples it if it is a blur instant, and at the
  /// frame's last one renders and publishes it (t mid-exposure, delivered at t_avail).
  void step(Context& ctx, OutputPort out, Time now, double w) {
    const CameraFrameTiming& f = camera_->next();
    if (f.blur_times[blur_w_.size()] != now) return;
    blur_w_.push_back(w);
    if (blur_w_.size() < f.blur_times.size()) return;
    if (!f.dropped) ctx.publish(out, f.mid, Image{camera_->render(blur_w_)}, f.available);
    blur_w_.clear();
    camera_->advance();
  }

 private:
  std::optional<LedCamera> camera_;
  std::vector<double> blur_w_;
};

}  // namespace tipcast::rig
