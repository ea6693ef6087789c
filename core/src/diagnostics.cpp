#include "tipcast/diagnostics.hpp"

namespace tipcast {

std::string Diagnostic::str() const {
  return pos.file + ":" + std::to_string(pos.line) + ":" + std::to_string(pos.column) + ": error: " + message;
}

std::string Diagnostics::str() const {
  std::string out;
  for (const auto& d : items_) out += d.str() + "\n";
  return out;
}

}  // namespace tipcast
