#include "tipcast/plugin_registry.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>

namespace tipcast {

namespace fs = std::filesystem;

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::optional<std::string> PluginRegistry::load(const fs::path& file) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(file, ec);
  const std::string name = (ec ? file : canonical).string();
  if (std::find(loaded_files_.begin(), loaded_files_.end(), name) != loaded_files_.end()) return std::nullopt;
  if (!fs::is_regular_file(file, ec)) return name + ": plugin file not found";

  // RTLD_LOCAL keeps each plugin's symbols to itself; the handle is never closed.
  void* handle = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    return name + ": not a loadable library (" + (why ? why : "unknown reason") + ")";
  }
  using DescriptorFn = const PluginDescriptor* (*)();
  auto* fn = reinterpret_cast<DescriptorFn>(dlsym(handle, TIPCAST_PLUGIN_SYMBOL));
  if (!fn) return name + ": not a tipcast plugin (no '" TIPCAST_PLUGIN_SYMBOL "' symbol)";
  const PluginDescriptor* d = fn();
  if (!d) return name + ": not a tipcast plugin (descriptor is null)";
  if (d->abi_major != TIPCAST_ABI_MAJOR || d->abi_minor > TIPCAST_ABI_MINOR) {
    return name + ": plugin '" + (d->name ? d->name : "?") + "' was built for tipcast ABI " +
           std::to_string(d->abi_major) + "." + std::to_string(d->abi_minor) + ", this runtime has ABI " +
           std::to_string(TIPCAST_ABI_MAJOR) + "." + std::to_string(TIPCAST_ABI_MINOR) +
           " (needs the same major and a minor no newer)";
  }
  if (!d->name || !d->version || (d->kind_count > 0 && !d->kinds)) return name + ": malformed plugin descriptor";
  // Check every kind before registering any, so a refused plugin leaves no trace.
  for (std::size_t i = 0; i < d->kind_count; ++i) {
    const KindDescriptor& k = d->kinds[i];
    if (!k.kind || !k.create) return name + ": malformed kind descriptor #" + std::to_string(i);
    if (auto it = kinds_.find(k.kind); it != kinds_.end()) {
      return name + ": kind '" + k.kind + "' is already defined by " + it->second.file;
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (std::string_view(d->kinds[j].kind) == k.kind) return name + ": kind '" + k.kind + "' is defined twice";
    }
  }
  for (std::size_t i = 0; i < d->kind_count; ++i) {
    kinds_.emplace(d->kinds[i].kind, KindInfo{&d->kinds[i], d->name, d->version, name});
  }
  loaded_files_.push_back(name);
  return std::nullopt;
}

std::vector<std::string> PluginRegistry::load_directory(const fs::path& dir) {
  std::vector<std::string> errors;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return {dir.string() + ": plugin directory not found"};
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".so") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    if (auto e = load(f)) errors.push_back(*e);
  }
  return errors;
}

std::vector<fs::path> PluginRegistry::default_search_path() {
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    // The build tree puts plugins in lib/tipcast; an install in LIBDIR/tipcast (which may be
    // lib/x86_64-linux-gnu on Debian), both beside the binary's bin/.
    const fs::path prefix = exe.parent_path().parent_path();
    for (const fs::path& sub : {fs::path("lib") / "tipcast", fs::path(TIPCAST_INSTALL_PLUGIN_SUBDIR)}) {
      const fs::path dir = prefix / sub;
      if (fs::is_directory(dir, ec) &&
          std::find(dirs.begin(), dirs.end(), dir) == dirs.end()) dirs.push_back(dir);
    }
  }
  if (const char* env = std::getenv("TIPCAST_PLUGIN_PATH")) {
    std::string_view rest(env);
    while (!rest.empty()) {
      const auto colon = rest.find(':');
      const std::string_view part = rest.substr(0, colon);
      if (!part.empty()) dirs.emplace_back(std::string(part));
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  return dirs;
}

std::vector<std::string> PluginRegistry::load_default() {
  std::vector<std::string> errors;
  for (const auto& dir : default_search_path()) {
    auto e = load_directory(dir);
    errors.insert(errors.end(), e.begin(), e.end());
  }
  return errors;
}

const KindInfo* PluginRegistry::find(std::string_view kind) const {
  auto it = kinds_.find(kind);
  return it == kinds_.end() ? nullptr : &it->second;
}

std::vector<const KindInfo*> PluginRegistry::kinds() const {
  std::vector<const KindInfo*> out;
  for (const auto& [name, info] : kinds_) out.push_back(&info);
  return out;
}

std::vector<std::string> PluginRegistry::suggest(std::string_view kind) const {
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const auto& [name, info] : kinds_) {
    const std::size_t d = edit_distance(kind, name);
    // Also match the part after the family ("gain" for "basic.gain").
    const auto dot = name.find('.');
    const std::size_t d_short = dot == std::string::npos ? d : edit_distance(kind, name.substr(dot + 1));
    const std::size_t best = std::min(d, d_short);
    if (best <= std::max<std::size_t>(2, kind.size() / 3)) scored.emplace_back(best, name);
  }
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (auto& [d, name] : scored) out.push_back(name);
  return out;
}

std::unique_ptr<Node> PluginRegistry::create(const KindInfo& kind, NodeSpec& spec) const {
  std::unique_ptr<Node> node(kind.descriptor->create());
  if (!node) throw std::runtime_error("kind '" + std::string(kind.descriptor->kind) + "': factory returned null");
  node->setup(spec);
  return node;
}

}  // namespace tipcast
