#include "tipcast/models/model_constants.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace tipcast::models {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

#define TIPCAST_FIELD(expr) [](MflmParams& p) -> double& { return expr; }

const std::vector<ModelConstant> kConstants = {
    {"ke", "motor", kMotorGroup, "V s/rad", 1e-6, 100, "back-EMF constant k_e (eq. 3.13, Table 4.4)", TIPCAST_FIELD(p.ke)},
    {"resistance", "motor", kMotorGroup, "ohm", 1e-6, 1e4, "armature resistance R (eq. 3.15)", TIPCAST_FIELD(p.resistance)},
    {"ki", "motor", kMotorGroup, "N m/A", 1e-6, 100, "torque constant k_i (eq. 3.14)", TIPCAST_FIELD(p.ki)},
    {"inductance", "motor", kMotorGroup, "H", 1e-9, 10, "armature inductance L (eq. 3.15)", TIPCAST_FIELD(p.inductance)},
    {"motor_inertia", "motor", kMotorGroup, "kg m^2", 1e-9, 100,
     "motor inertia J_m (Table 4.4; J = J_m + m R_w^2, eq. 3.49)", TIPCAST_FIELD(p.motor_inertia)},
    {"viscous", "motor", kMotorGroup, "N m s/rad", 0, 10, "viscous friction coefficient v (eq. 3.18)", TIPCAST_FIELD(p.viscous)},
    {"extra_load_torque", "motor", kMotorGroup, "N m", 0, 10, "constant torque added to tau_t (Appendix D.11: 0.00252)",
     TIPCAST_FIELD(p.extra_load_torque)},
    {"load_accel", "motor", kMotorGroup, "m/s^2", -100, 100, "acceleration the wheel torque tau_t is evaluated at (D.11: 0.05)",
     TIPCAST_FIELD(p.load_accel)},
    {"mass", "vehicle", kVehicleGroup, "kg", 1e-6, 1e4, "platform plus manipulator mass, without payload (D.11)",
     TIPCAST_FIELD(p.vehicle.mass)},
    {"gravity", "vehicle", kVehicleGroup, "m/s^2", 0, 100, "gravitational acceleration g", TIPCAST_FIELD(p.vehicle.gravity)},
    {"mu_drive", "vehicle", kVehicleGroup, "", 0, 10, "adhesion coefficient of the driving wheel mu_d (eq. 3.32, Table 5.3)",
     TIPCAST_FIELD(p.vehicle.mu_drive)},
    {"mu_caster", "vehicle", kVehicleGroup, "", 0, 10, "caster axle friction coefficient mu_a (eq. 3.35, Table 5.3)",
     TIPCAST_FIELD(p.vehicle.mu_caster)},
    {"x_rear", "vehicle", kVehicleGroup, "m", 0, 100, "x1: centre of gravity to rear wheels", TIPCAST_FIELD(p.vehicle.x_rear)},
    {"x_front", "vehicle", kVehicleGroup, "m", 0, 100, "x2: centre of gravity to front wheel", TIPCAST_FIELD(p.vehicle.x_front)},
    {"wheelbase", "vehicle", kVehicleGroup, "m", 1e-6, 100, "l: front to rear wheels", TIPCAST_FIELD(p.vehicle.wheelbase)},
    {"cg_height", "vehicle", kVehicleGroup, "m", 0, 100, "h: ground to centre of gravity", TIPCAST_FIELD(p.vehicle.cg_height)},
    {"wheel_radius", "vehicle", kVehicleGroup, "m", 1e-6, 10, "R_w: driving wheel radius (65 mm diameter)",
     TIPCAST_FIELD(p.vehicle.wheel_radius)},
    {"caster_radius", "vehicle", kVehicleGroup, "m", 0, 10, "caster wheel radius as D.11 uses it (0.02; Table 5.3 lists 20 mm diameter)",
     TIPCAST_FIELD(p.vehicle.caster_radius)},
    {"axle_radius", "vehicle", kVehicleGroup, "m", 0, 10, "caster axle radius as D.11 uses it (0.004; Table 5.3 lists 4 mm diameter)",
     TIPCAST_FIELD(p.vehicle.axle_radius)},
    {"youngs_modulus", "beam", kBeamGroup, "Pa", 1, 1e13, "Young's modulus E (Table 5.1)", TIPCAST_FIELD(p.beam.youngs_modulus)},
    {"beam_width", "beam", kBeamGroup, "m", 1e-6, 10, "beam width b (28.8 mm)", TIPCAST_FIELD(p.beam.width)},
    {"beam_thickness", "beam", kBeamGroup, "m", 1e-6, 10, "beam thickness h (0.96 mm); I = b h^3 / 12",
     TIPCAST_FIELD(p.beam.thickness)},
    {"beam_length", "beam", kBeamGroup, "m", 1e-6, 100, "beam length L (53 cm)", TIPCAST_FIELD(p.beam.length)},
    {"density", "beam", kBeamGroup, "kg/m^3", 1, 1e5, "beam density rho (Table 5.1)", TIPCAST_FIELD(p.beam.density)},
    {"beam_damping", "beam", kBeamGroup, "N s/m", 0, 1e3, "damping coefficient D (Table 5.1; zeta by eq. 3.80)",
     TIPCAST_FIELD(p.beam.damping)},
    {"payload", "payload", kPayloadGroup, "kg", 0, 10, "tip payload m_p (eq. 3.101)", TIPCAST_FIELD(p.beam.payload)},
};
#undef TIPCAST_FIELD

std::string where(const std::string& path, const YAML::Mark& m) {
  return path + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
}

}  // namespace

const std::vector<ModelConstant>& model_constants() { return kConstants; }

const ModelConstant* find_model_constant(const std::string& name) {
  for (const auto& c : kConstants) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

std::map<std::string, double> load_preset_file(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot read the preset file");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(where(path, e.mark) + e.msg);
  }
  if (!root.IsMap()) throw std::runtime_error(where(path, root.Mark()) + "a preset is a map of sections (motor, vehicle, beam, payload)");
  std::map<std::string, double> values;
  for (const auto& section : root) {
    const std::string name = section.first.as<std::string>();
    if (name != "motor" && name != "vehicle" && name != "beam" && name != "payload") {
      throw std::runtime_error(where(path, section.first.Mark()) + "unknown section '" + name +
                               "' (expected motor, vehicle, beam or payload)");
    }
    if (!section.second.IsMap()) throw std::runtime_error(where(path, section.second.Mark()) + "section '" + name + "' must be a map");
    for (const auto& entry : section.second) {
      const std::string key = entry.first.as<std::string>();
      const ModelConstant* c = find_model_constant(key);
      if (!c || name != c->section) {
        throw std::runtime_error(where(path, entry.first.Mark()) + "unknown constant '" + key + "' in section '" + name + "'");
      }
      double v = 0.0;
      try {
        v = entry.second.as<double>();
      } catch (const YAML::Exception&) {
        throw std::runtime_error(where(path, entry.second.Mark()) + "constant '" + key + "' must be a number");
      }
      if (!std::isfinite(v) || v < c->min || v > c->max) {
        throw std::runtime_error(where(path, entry.second.Mark()) + "constant '" + key + "' = " + entry.second.as<std::string>() +
                                 " is outside [" + std::to_string(c->min) + ", " + std::to_string(c->max) + "]");
      }
      values[key] = v;
    }
  }
  return values;
}

std::string resolve_preset(const std::string& name_or_path, const std::string& base_dir) {
  namespace fs = std::filesystem;
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 && name_or_path.ends_with(".yaml"));
  if (is_path) {
    fs::path p(name_or_path);
    if (p.is_relative() && !base_dir.empty()) p = fs::path(base_dir) / p;
    if (!fs::is_regular_file(p)) throw std::runtime_error("preset file '" + p.string() + "' does not exist");
    return p.string();
  }
  std::vector<fs::path> dirs{fs::path(TIPCAST_MODEL_PRESET_DIR)};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / TIPCAST_MODEL_PRESET_INSTALL_SUBDIR);
  for (const auto& d : dirs) {
    const fs::path candidate = d / (name_or_path + ".yaml");
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
  }
  std::string searched;
  for (const auto& d : dirs) searched.append(searched.empty() ? "" : ", ").append(d.string());
  throw std::runtime_error("no preset named '" + name_or_path + "' (searched " + searched + ")");
}

}  // namespace tipcast::models
