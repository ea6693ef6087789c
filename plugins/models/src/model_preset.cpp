#include "tipcast/models/model_preset.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <stdexcept>

#include "tipcast/models/param_preset.hpp"

namespace tipcast::models {

namespace {

template <DescribedParams S>
void add_names(std::vector<std::string>& names) {
  for (const auto& f : fields_of<S>().fields()) {
    if (f.spec.type == ParamType::number) names.push_back(f.spec.name);
  }
}

const PresetSection* section_of(const std::string& constant) {
  for (const auto& s : preset_sections()) {
    if (std::find(s.constants.begin(), s.constants.end(), constant) != s.constants.end()) return &s;
  }
  return nullptr;
}

}  // namespace

const std::vector<PresetSection>& preset_sections() {
  static const std::vector<PresetSection> sections = [] {
    std::vector<PresetSection> s(4);
    s[0].name = "motor";
    add_names<MotorConstants>(s[0].constants);
    add_names<LoadTorqueParams>(s[0].constants);
    s[1].name = "vehicle";
    add_names<VehicleParams>(s[1].constants);
    s[2].name = "beam";
    add_names<BeamParams>(s[2].constants);
    s[3].name = "payload";
    add_names<TipPayload>(s[3].constants);
    return s;
  }();
  return sections;
}

bool ModelPreset::gives(std::string_view name) const { return std::find(given.begin(), given.end(), name) != given.end(); }

ModelPreset load_preset_file(const std::string& path) {
  const YAML::Node root = load_preset_root(path);  // every section a known one
  // A constant in another of the model's sections: say where it belongs.
  for (const auto& entry : root) {
    const auto& sections = preset_sections();
    const auto section = std::find_if(sections.begin(), sections.end(), [&](const PresetSection& s) { return s.name == entry.first.Scalar(); });
    if (section == sections.end() || !entry.second.IsMap()) continue;
    for (const auto& kv : entry.second) {
      const PresetSection* home = kv.first.IsScalar() ? section_of(kv.first.Scalar()) : nullptr;
      if (home && home != &*section) {
        throw std::runtime_error(yaml_location(path, kv.first.Mark()) + "unknown constant '" + kv.first.Scalar() + "' in section '" +
                                 section->name + "' (it belongs in section '" + home->name + "')");
      }
    }
  }
  ModelPreset preset;
  for (const auto& section : preset_sections()) {
    const YamlSource source{path, "constant", "in section '" + section.name + "'"};
    const auto in_section = [&](const ParamSpec& spec) {
      return std::find(section.constants.begin(), section.constants.end(), spec.name) != section.constants.end();
    };
    for (auto& key : read_preset_section(root, section.name, preset.values, source, in_section)) preset.given.push_back(std::move(key));
  }
  return preset;
}

std::string preset_yaml(const MflmParams& p) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& section : preset_sections()) {
    out << YAML::Key << section.name << YAML::Value << YAML::BeginMap;
    for (const auto& name : section.constants) {
      // The shortest text that reads back to the same double.
      char text[32];
      const double v = std::get<double>(fields_of<MflmParams>().find(name)->get(p));
      const auto end = std::to_chars(text, text + sizeof text, v).ptr;
      out << YAML::Key << name << YAML::Value << std::string(text, end);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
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
