#include "tipcast/models/friction.hpp"

#include <cmath>

namespace tipcast::models {

double Friction::kinetic(double w) const {
  if (w == 0.0) return 0.0;
  double level = p_.coulomb_torque;
  if (p_.stribeck_velocity > 0.0) {
    level += (p_.static_torque - p_.coulomb_torque) *
             std::exp(-std::pow(std::abs(w / p_.stribeck_velocity), p_.stribeck_exponent));
  }
  return std::copysign(level, w) + p_.viscous * w;
}

bool Friction::sticks(double applied) const { return std::abs(applied) <= p_.static_torque; }

}  // namespace tipcast::models
