// The windowed recalculation of the modelled vibration (section 6.4.3): the model's error
// against the camera over the last cycle, fitted by an offset and a sinusoid, carries on.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tipcast/fusion/model_recalculation.hpp"

namespace {

using tipcast::seconds_to_time;
using tipcast::fusion::ModelRecalculation;

TEST(FusionModelRecalculation, AnErrorOfOneCycleIsFittedAndCarriedOn) {
  const double omega = 12.0;
  ModelRecalculation r(omega);
  EXPECT_NEAR(r.window(), 2 * std::numbers::pi / omega, 1e-12);
  EXPECT_FALSE(r.at(seconds_to_time(0.1)).has_value());  // no model yet
  // The model says 1 mm; the camera sees 1 mm + 0.5 mm + 2 mm cos(omega t + 0.3).
  const auto camera = [&](double t) { return 0.001 + 0.0005 + 0.002 * std::cos(omega * t + 0.3); };
  for (int k = 0; k <= 2000; ++k) r.add_model(seconds_to_time(k * 1e-3), 0.001);
  int frames = 0;
  for (double t = 0.5; t < 1.5; t += 1.0 / 60) {
    r.add_camera(seconds_to_time(t), camera(t));
    if (++frames == 3) {
      EXPECT_NEAR(*r.at(seconds_to_time(t)), 0.001, 1e-15);  // three frames fit nothing yet
    }
  }
  // A cycle past the newest fit, the corrected model is the camera's vibration.
  for (double t : {1.5, 1.6, 1.9}) EXPECT_NEAR(*r.at(seconds_to_time(t)), camera(t), 1e-9) << t;
}

TEST(FusionModelRecalculation, ABadFrequencyIsRefused) {
  EXPECT_THROW(ModelRecalculation(0.0), std::invalid_argument);
  EXPECT_THROW(ModelRecalculation(std::nan("")), std::invalid_argument);
}

}  // namespace
