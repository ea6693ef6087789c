// `tipcast identify accel FILE.csv [--json]` (issue 5): Tables 4.2 and 4.3 from six static
// captures of the rig's MMA7260Q, exit status 1 when an axis lacks a capture, 2 for a
// malformed file.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sstream>

#include "test_support.hpp"
#include "tipcast/rig/accelerometer.hpp"

namespace {

std::string captures(bool with_y_against) {
  tipcast::rig::AccelerometerParams p;
  tipcast::rig::Accelerometer sensor(p, 5);
  std::ostringstream out;
  out.precision(9);
  out << "# rig MMA7260Q at rest, 0.2 s per orientation\nt,face,x,y,z\n";
  for (int axis : {2, 1, 0}) {
    for (bool towards : {true, false}) {
      if (axis == 1 && !towards && !with_y_against) continue;
      std::array<double, 3> f{};
      f[axis] = towards ? p.gravity : -p.gravity;
      for (int k = 0; k < 2200; ++k) {
        const auto v = sensor.sample(f);
        out << k / 11000.0 << "," << "xyz"[axis] << (towards ? "_towards" : "_against") << "," << v[0] << "," << v[1]
            << "," << v[2] << "\n";
      }
    }
  }
  return out.str();
}

TEST(IdentifyAccel, PrintsTables42And43) {
  tipcast_test::TempDir dir;
  tipcast_test::write_file(dir / "cal.csv", captures(true));
  const auto r = tipcast_test::run_tipcast({"identify", "accel", (dir / "cal.csv").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Constant offset (Offset)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Z-axis face towards gravity"), std::string::npos) << r.out;

  const auto j = tipcast_test::run_tipcast({"identify", "accel", (dir / "cal.csv").string(), "--json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_TRUE(doc["complete"].get<bool>());
  const tipcast::rig::AccelerometerParams p;
  const char* axes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(doc["axes"][axes[i]]["offset_v"].get<double>(), p.offset[i], 5e-3) << axes[i];
    EXPECT_NEAR(doc["axes"][axes[i]]["gain_v_per_g"].get<double>(), p.gain[i], 5e-3) << axes[i];
  }
  ASSERT_EQ(doc["checks"].size(), 6u);
  EXPECT_EQ(doc["checks"][0]["face"], "z_towards");
  EXPECT_NEAR(doc["checks"][0]["z"].get<double>(), 9.81, 0.1);
}

TEST(IdentifyAccel, MissingCaptureAndBadFiles) {
  tipcast_test::TempDir dir;
  tipcast_test::write_file(dir / "part.csv", captures(false));
  const auto part = tipcast_test::run_tipcast({"identify", "accel", (dir / "part.csv").string()});
  EXPECT_EQ(part.exit_code, 1);
  EXPECT_NE(part.out.find("y: no y_against capture"), std::string::npos) << part.out;
  tipcast_test::write_file(dir / "bad.csv", "face,x,y,z\nz_towards,1,1,1\nz_towards,1,oops,1\n");
  const auto bad = tipcast_test::run_tipcast({"identify", "accel", (dir / "bad.csv").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.csv:3:"), std::string::npos) << bad.err;
  const auto missing = tipcast_test::run_tipcast({"identify", "accel", (dir / "none.csv").string()});
  EXPECT_EQ(missing.exit_code, 2);
}

}  // namespace
