// The integrators on polynomials (issue 5 tests): each rule is exact for polynomials of its
// order (rectangular: constants, trapezoidal: lines, Simpson: cubics on uniform steps,
// quadratics on uneven ones) and not for the next order; leak and reset.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "tipcast/signal/integrator.hpp"

namespace {

using namespace tipcast::signal;

/// Integrates f over the sample times, returning every output in time order.
std::vector<Integrator::Output> integrate(IntegrationRule rule, const std::vector<double>& t,
                                          const std::function<double(double)>& f, double leak = 0) {
  Integrator in(rule, leak);
  std::vector<Integrator::Output> out;
  for (double ti : t) in.push(ti, f(ti), out);
  return out;
}

std::vector<double> uniform(double t0, double h, int n) {
  std::vector<double> t;
  for (int k = 0; k < n; ++k) t.push_back(t0 + h * k);
  return t;
}

/// Largest |y(t) - (F(t) - F(t0))| over the outputs.
double max_error(const std::vector<Integrator::Output>& out, const std::function<double(double)>& F) {
  double e = 0;
  const double t0 = out.front().t;
  for (const auto& o : out) e = std::max(e, std::fabs(o.y - (F(o.t) - F(t0))));
  return e;
}

TEST(Integrator, RectangularIsExactForConstants) {
  // eq. 3.4 takes x_n over (t_(n-1), t_n]: exact for a constant.
  const auto t = uniform(0.3, 0.01, 200);
  const auto out = integrate(IntegrationRule::rectangular, t, [](double) { return 2.5; });
  ASSERT_EQ(out.size(), t.size());
  EXPECT_LT(max_error(out, [](double s) { return 2.5 * s; }), 1e-12);
  EXPECT_GT(max_error(integrate(IntegrationRule::rectangular, t, [](double s) { return s; }),
                      [](double s) { return s * s / 2; }),
            1e-3);
}

TEST(Integrator, TrapezoidalIsExactForLines) {
  const auto t = uniform(0.3, 0.01, 200);
  auto f = [](double s) { return 1.0 - 3.0 * s; };
  auto F = [](double s) { return s - 1.5 * s * s; };
  EXPECT_LT(max_error(integrate(IntegrationRule::trapezoidal, t, f), F), 1e-12);
  // Uneven steps too.
  std::vector<double> uneven = {0, 0.01, 0.013, 0.03, 0.031, 0.05, 0.08};
  EXPECT_LT(max_error(integrate(IntegrationRule::trapezoidal, uneven, f), F), 1e-14);
  EXPECT_GT(max_error(integrate(IntegrationRule::trapezoidal, t, [](double s) { return s * s; }),
                      [](double s) { return s * s * s / 3; }),
            1e-6);
}

TEST(Integrator, SimpsonIsExactForCubicsOnUniformSteps) {
  const auto t = uniform(0.2, 0.005, 301);
  auto f = [](double s) { return 0.5 - s + 4 * s * s - 2 * s * s * s; };
  auto F = [](double s) { return 0.5 * s - s * s / 2 + 4 * s * s * s / 3 - s * s * s * s / 2; };
  const auto out = integrate(IntegrationRule::simpson, t, f);
  ASSERT_EQ(out.size(), t.size());
  for (std::size_t i = 0; i < out.size(); ++i) ASSERT_DOUBLE_EQ(out[i].t, t[i]);
  EXPECT_LT(max_error(out, F), 1e-12);
  // Not exact for a quartic.
  EXPECT_GT(max_error(integrate(IntegrationRule::simpson, t, [](double s) { return s * s * s * s; }),
                      [](double s) { return std::pow(s, 5) / 5; }),
            1e-12);
}

TEST(Integrator, SimpsonIsExactForQuadraticsOnUnevenSteps) {
  std::vector<double> t = {0, 0.01, 0.013, 0.03, 0.031, 0.05, 0.08, 0.1, 0.104};
  auto f = [](double s) { return 2 - 5 * s + 30 * s * s; };
  auto F = [](double s) { return 2 * s - 2.5 * s * s + 10 * s * s * s; };
  EXPECT_LT(max_error(integrate(IntegrationRule::simpson, t, f), F), 1e-14);
}

TEST(Integrator, SimpsonPublishesItsStartUpTogether) {
  Integrator in(IntegrationRule::simpson);
  std::vector<Integrator::Output> out;
  for (int k = 0; k < 3; ++k) {
    in.push(k * 0.1, 1.0, out);
    EXPECT_TRUE(out.empty());
  }
  in.push(0.3, 1.0, out);
  ASSERT_EQ(out.size(), 4u);
  in.push(0.4, 1.0, out);
  ASSERT_EQ(out.size(), 5u);
  EXPECT_NEAR(out.back().y, 0.4, 1e-12);
}

TEST(Integrator, ResetRestartsAtTheGivenValue) {
  Integrator in(IntegrationRule::trapezoidal);
  std::vector<Integrator::Output> out;
  for (int k = 0; k <= 10; ++k) in.push(k * 0.1, 1.0, out);
  EXPECT_NEAR(out.back().y, 1.0, 1e-12);
  in.reset(5.0);
  in.push(1.5, 1.0, out);
  EXPECT_NEAR(out.back().y, 5.0, 1e-12);  // the first sample after a reset starts the integral
  in.push(1.6, 1.0, out);
  EXPECT_NEAR(out.back().y, 5.1, 1e-12);
}

TEST(Integrator, LeakBoundsTheIntegralOfABias) {
  // A constant input integrates without bound; leaked with tau it settles at x tau.
  const auto t = uniform(0, 0.001, 20001);
  const auto plain = integrate(IntegrationRule::trapezoidal, t, [](double) { return 0.1; });
  const auto leaky = integrate(IntegrationRule::trapezoidal, t, [](double) { return 0.1; }, 1.0);
  EXPECT_NEAR(plain.back().y, 2.0, 1e-9);
  EXPECT_NEAR(leaky.back().y, 0.1 * 1.0, 1e-3);
}

TEST(Integrator, RuleNames) {
  EXPECT_EQ(integration_rule_from_name("simpson"), IntegrationRule::simpson);
  EXPECT_EQ(integration_rule_from_name("trapezoidal"), IntegrationRule::trapezoidal);
  EXPECT_EQ(integration_rule_from_name("rectangular"), IntegrationRule::rectangular);
  EXPECT_FALSE(integration_rule_from_name("euler"));
}

}  // namespace
