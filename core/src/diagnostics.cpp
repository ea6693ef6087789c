#include "tipcast/diagnostics.hpp"

#include <algorithm>

#include "tipcast/plugin_registry.hpp"

namespace tipcast {

std::string Diagnostic::str() const {
  return pos.file + ":" + std::to_string(pos.line) + ":" + std::to_string(pos.column) + ": error: " + message;
}

std::string Diagnostics::str() const {
  std::string out;
  for (const auto& d : items_) out += d.str() + "\n";
  return out;
}

std::string closest_name(std::string_view wanted, const std::vector<std::string>& candidates) {
  // A tie goes to an anagram: `--fsat` is two edits from both --set and --fast, one swap from --fast.
  const auto letters = [](std::string_view w) {
    std::string s(w);
    std::sort(s.begin(), s.end());
    return s;
  };
  const std::string wanted_letters = letters(wanted);
  std::string best;
  bool best_is_anagram = false;
  std::size_t best_d = std::max<std::size_t>(2, wanted.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(wanted, c);
    if (d > best_d || (d == best_d && best.empty())) continue;
    const bool anagram = letters(c) == wanted_letters;
    if (d < best_d || (anagram && !best_is_anagram)) {
      best_d = d;
      best = c;
      best_is_anagram = anagram;
    }
  }
  return best;
}

std::string did_you_mean(std::string_view wanted, const std::vector<std::string>& candidates) {
  const std::string best = closest_name(wanted, candidates);
  return best.empty() ? std::string() : "; did you mean '" + best + "'?";
}

}  // namespace tipcast
