// Maps a device's clock onto the host's: offset and drift, estimated while running.
//
// Every frame gives a pair (device time d of the sample, host time h it arrived). The
// arrival is the sample time on the host clock plus a transport delay that is never
// negative (USB polling, the driver, scheduling), so the host clock of the sample lies on
// the lower envelope of the pairs: h_sample = d + c + r (d - d0), c the offset, r the
// drift (a 16 MHz ceramic resonator is off by up to 0.5 %, r = 5e-3).
//
// Estimate: the device time is cut into blocks of `block_s`; each block keeps its pair of
// least h - d (the frame that came through fastest); a least-squares line through the
// minima of the last `blocks` complete blocks gives c and r (a running linear fit of the
// lower envelope), refitted twice to the blocks on or below the median residual, so that
// blocks in which every frame was held up (a busy host, a USB stall) do not bend the line:
// such blocks always lie above it. Until two blocks are complete the drift is 0 and the offset
// is the least h - d seen. The line is never allowed above a pair seen in the current
// block (a sample cannot be mapped after it arrived).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

#include "tipcast/sdk/params.hpp"

namespace tipcast::devices {

class ClockMapper {
 public:
  struct Options {
    double block_s = 0.25;      ///< device seconds per block
    std::int64_t blocks = 240;  ///< blocks in the fit (60 s by default)

    static void describe(FieldList<Options>& f) {
      f.field(&Options::block_s, "clock_block", "device time per block of the clock fit").unit("s").range(1e-3, 60);
      f.field(&Options::blocks, "clock_blocks", "blocks the clock fit spans").range(2, 100000);
    }
  };
  ClockMapper() : ClockMapper(Options{}) {}
  explicit ClockMapper(Options options) : options_(options) {}

  /// Adds a pair: device seconds (unwrapped, increasing) and host arrival seconds.
  void add(double device_s, double host_s);
  /// Host seconds of the instant the device clock read `device_s`.
  double to_host(double device_s) const;
  /// Estimated drift r: host seconds per device second minus 1.
  double drift() const { return drift_; }
  /// Blocks in the current fit; the drift is estimated from 2 on.
  std::size_t fitted_blocks() const { return window_.size(); }
  /// True once the fit holds 2 or more blocks.
  bool has_drift() const { return window_.size() >= 2; }
  /// Forgets everything (the device restarted).
  void reset();

 private:
  struct Point {
    double d, y;  // y = h - d
  };
  void refit();

  Options options_;
  std::deque<Point> window_;
  bool have_block_ = false;
  long long block_index_ = 0;
  Point block_min_{0, 0};
  double drift_ = 0.0;
  double offset_ = 0.0;   // y at d_ref_
  double d_ref_ = 0.0;
  bool have_fit_ = false;
};

}  // namespace tipcast::devices
