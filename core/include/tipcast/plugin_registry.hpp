// Finds, loads and checks plugin libraries, and creates nodes of the kinds they define.
//
// Search order: the directory `../lib/tipcast` next to the running binary, then each
// directory of TIPCAST_PLUGIN_PATH (colon-separated), then a pipeline's `plugin_path:`
// entries. A library is refused, with a one-line reason, when it is missing, is no
// tipcast plugin, has an incompatible ABI, or defines a kind another file already
// defines. Libraries are never unloaded, so node code stays mapped while nodes live.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tipcast/sdk/plugin.hpp"

namespace tipcast {

struct KindInfo {
  const KindDescriptor* descriptor = nullptr;
  std::string plugin;   ///< plugin name
  std::string version;  ///< plugin version
  std::string file;     ///< library path
};

class PluginRegistry {
 public:
  /// Loads one library; returns the reason when it is refused.
  std::optional<std::string> load(const std::filesystem::path& file);
  /// Loads every `*.so` in a directory (sorted by name); returns the refusals.
  std::vector<std::string> load_directory(const std::filesystem::path& dir);
  /// Loads the default search path (binary-relative, then TIPCAST_PLUGIN_PATH).
  std::vector<std::string> load_default();

  const KindInfo* find(std::string_view kind) const;
  /// All kinds, sorted by name.
  std::vector<const KindInfo*> kinds() const;
  /// The closest known kind names to a misspelt one (edit distance), best first.
  std::vector<std::string> suggest(std::string_view kind) const;

  /// Creates a node and runs its setup(); the spec receives its declared interface.
  std::unique_ptr<Node> create(const KindInfo& kind, NodeSpec& spec) const;

  /// Directories searched by load_default(), in order.
  static std::vector<std::filesystem::path> default_search_path();

 private:
  std::map<std::string, KindInfo, std::less<>> kinds_;
  std::vector<std::string> loaded_files_;
};

/// Levenshtein distance, used for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace tipcast
