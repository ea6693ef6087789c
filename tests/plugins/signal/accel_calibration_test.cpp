// Accelerometer calibration (eq. 3.1, 3.7-3.8; Tables 4.2 and 4.3): the identification
// recovers the rig accelerometer's offsets and gains from simulated six-orientation captures,
// and reading a capture file reports bad rows by line.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <fstream>

#include "test_support.hpp"
#include "tipcast/rig/accelerometer.hpp"
#include "tipcast/signal/accel_calibration.hpp"

namespace {

using namespace tipcast::signal;

/// One second of the rig's MMA7260Q at rest in each of the six orientations.
std::vector<CaptureSample> simulated_captures(const tipcast::rig::AccelerometerParams& p, std::uint64_t seed) {
  std::vector<CaptureSample> out;
  tipcast::rig::Accelerometer sensor(p, seed);
  for (int axis : {2, 1, 0}) {
    for (bool towards : {true, false}) {
      std::array<double, 3> force{};
      force[axis] = towards ? p.gravity : -p.gravity;
      for (int k = 0; k < 11000; ++k) out.push_back({{axis, towards}, sensor.sample(force)});
    }
  }
  return out;
}

TEST(AccelCalibration, Eq31WithTable42Defaults) {
  const AccelCalibration c;
  EXPECT_NEAR(c.to_accel(2, 1.702), (1.702 - 1.2715) / 0.4305 * 9.81, 1e-12);
  EXPECT_NEAR(c.to_accel(0, 0.96885), 0.0, 1e-12);
  EXPECT_NEAR(c.to_accel(0, 1.401), 9.81 * (1.401 - 0.96885) / 0.43215, 1e-12);
}

TEST(AccelCalibration, IdentifiesTheRigSensor) {
  tipcast::rig::AccelerometerParams p;
  p.offset = {1.0, 1.05, 1.25};
  p.gain = {0.40, 0.45, 0.42};
  const auto r = identify_accel(simulated_captures(p, 11));
  ASSERT_TRUE(r.complete());
  for (int i = 0; i < 3; ++i) {
    // Cross-axis coupling does not enter (the other axes are 0 g in an axis's own captures);
    // the walking bias and noise average to a few mV over a second.
    EXPECT_NEAR(r.axes[i].offset, p.offset[i], 3e-3) << i;
    EXPECT_NEAR(r.axes[i].gain, p.gain[i], 3e-3) << i;
    EXPECT_EQ(r.axes[i].samples_towards, 11000u);
  }
  // Table 4.3: each axis reads +-g facing towards / against gravity; the others read the
  // cross-axis coupling (under 5 % of g).
  ASSERT_EQ(r.checks.size(), 6u);
  EXPECT_EQ(face_name(r.checks[0].face), "z_towards");
  for (const auto& c : r.checks) {
    EXPECT_NEAR(c.accel[c.face.axis], c.face.towards ? 9.81 : -9.81, 0.1) << face_name(c.face);
    for (int j = 0; j < 3; ++j) {
      if (j != c.face.axis) {
        EXPECT_LT(std::fabs(c.accel[j]), 0.05 * 9.81 + 0.1) << face_name(c.face) << " " << j;
      }
    }
  }
}

TEST(AccelCalibration, MissingOrientationLeavesTheDefault) {
  auto samples = simulated_captures({}, 2);
  std::erase_if(samples, [](const CaptureSample& s) { return s.face.axis == 1 && !s.face.towards; });
  const auto r = identify_accel(samples);
  EXPECT_FALSE(r.complete());
  EXPECT_FALSE(r.axes[1].ok);
  EXPECT_NE(r.axes[1].error.find("y_against"), std::string::npos) << r.axes[1].error;
  EXPECT_EQ(r.calibration.offset[1], AccelCalibration{}.offset[1]);
  EXPECT_TRUE(r.axes[0].ok);
}

TEST(AccelCalibration, ReadsCaptureFilesAndNamesBadLines) {
  const tipcast_test::TempDir dir;
  const auto good = dir / "good.csv";
  tipcast_test::write_file(good, "# captures\nface,x,y,z\nz_towards,0.97,1.02,1.702\n\nz_against, 0.97 ,1.02,0.841\n");
  const auto s = read_calibration_csv(good.string());
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].face.axis, 2);
  EXPECT_FALSE(s[1].face.towards);
  EXPECT_DOUBLE_EQ(s[1].volts[2], 0.841);
  const auto r = identify_accel(s);
  EXPECT_TRUE(r.axes[2].ok);
  EXPECT_NEAR(r.axes[2].offset, 1.2715, 1e-12);  // Table 4.2's z
  EXPECT_NEAR(r.axes[2].gain, 0.4305, 1e-12);

  const auto bad = dir / "bad.csv";
  tipcast_test::write_file(bad, "face,x,y,z\nz_towards,0.97,1.02,1.7\nup,1,1,1\n");
  try {
    read_calibration_csv(bad.string());
    FAIL() << "no error";
  } catch (const CalibrationDataError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3:"), std::string::npos) << e.what();
  }
  tipcast_test::write_file(bad, "face,x,y\n");
  EXPECT_THROW(read_calibration_csv(bad.string()), CalibrationDataError);
  tipcast_test::write_file(bad, "face,x,y,z\nx_towards,nan,1,1\n");
  EXPECT_THROW(read_calibration_csv(bad.string()), CalibrationDataError);
}

}  // namespace
