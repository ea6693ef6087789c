// The same-process reference every benchmark prints next to its figures (issue 22): one
// predict and update step of a fixed-size Eigen 2-state Kalman filter (position and
// velocity, constant-velocity model at 11 kHz, one position measurement), in ns. Figures
// divided by it compare across machines and across loads of a shared machine, since both
// were measured in the same process within seconds of each other. Timed in the thread's CPU
// time (CLOCK_THREAD_CPUTIME_ID), so time the thread spends preempted on a loaded machine does
// not count, as for the CPU times it is compared with.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <vector>

#include <Eigen/Core>

namespace tipcast::bench {

/// Median over `batches` of the mean CPU time of one step over `steps` steps, in ns.
inline double kalman2_reference_ns(int batches = 15, int steps = 100000) {
  auto cpu_ns = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
  };
  using M2 = Eigen::Matrix2d;
  using V2 = Eigen::Vector2d;
  using R2 = Eigen::RowVector2d;
  constexpr double dt = 1.0 / 11000;
  M2 F;
  F << 1.0, dt, 0.0, 1.0;
  M2 Q;
  Q << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt;
  Q *= 1e-2;
  const R2 H(1.0, 0.0);
  constexpr double R = 1e-6;
  std::array<double, 1024> z{};  // measurements precomputed so the loop times the filter only
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = 0.01 * std::sin(0.02 * static_cast<double>(i));

  std::vector<double> per_step;
  volatile double sink = 0.0;
  for (int b = 0; b < batches; ++b) {
    V2 x = V2::Zero();
    M2 P = M2::Identity();
    const double t0 = cpu_ns();
    for (int i = 0; i < steps; ++i) {
      x = F * x;
      P = F * P * F.transpose() + Q;
      const double S = (H * P * H.transpose())(0, 0) + R;
      const V2 K = P * H.transpose() / S;
      x += K * (z[static_cast<std::size_t>(i) & (z.size() - 1)] - (H * x)(0, 0));
      P = (M2::Identity() - K * H) * P;
    }
    const double t1 = cpu_ns();
    sink = sink + x(0) + P(0, 0);  // the result is used: the loop cannot be dropped
    per_step.push_back((t1 - t0) / steps);
  }
  std::sort(per_step.begin(), per_step.end());
  return per_step[per_step.size() / 2];
}

}  // namespace tipcast::bench
