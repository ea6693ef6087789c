// Configuration errors with their place in the pipeline file.
//
// Validation collects every problem before anything runs; each is printed as
// `FILE:LINE:COL: error: MESSAGE` (1-based line and column).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tipcast {

struct SourcePos {
  std::string file;
  int line = 0;    ///< 1-based; 0 when unknown
  int column = 0;  ///< 1-based; 0 when unknown
};

struct Diagnostic {
  SourcePos pos;
  std::string message;
  /// `FILE:LINE:COL: error: MESSAGE`
  std::string str() const;
};

class Diagnostics {
 public:
  void error(const SourcePos& pos, std::string message) { items_.push_back({pos, std::move(message)}); }
  bool empty() const { return items_.empty(); }
  const std::vector<Diagnostic>& items() const { return items_; }
  /// All diagnostics, one per line.
  std::string str() const;

 private:
  std::vector<Diagnostic> items_;
};

/// The candidate closest to a misspelt name (edit distance within a third of its length,
/// and at least 2), or "" when none is that close.
std::string closest_name(std::string_view wanted, const std::vector<std::string>& candidates);

/// "; did you mean 'CANDIDATE'?" for closest_name(), or "" when there is none.
std::string did_you_mean(std::string_view wanted, const std::vector<std::string>& candidates);

/// Thrown when a pipeline cannot be built; carries every diagnostic found.
class ConfigurationFailed : public std::runtime_error {
 public:
  explicit ConfigurationFailed(Diagnostics diagnostics)
      : std::runtime_error(diagnostics.str()), diagnostics_(std::move(diagnostics)) {}
  const Diagnostics& diagnostics() const { return diagnostics_; }

 private:
  Diagnostics diagnostics_;
};

}  // namespace tipcast
