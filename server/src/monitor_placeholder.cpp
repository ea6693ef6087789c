#include "tipcast/server/monitor.hpp"

namespace tipcast::server {

bool monitor_available() { return false; }

std::unique_ptr<MonitorServer> start_monitor(Runtime& /*runtime*/, const ServerOptions& /*options*/) {
  return nullptr;
}

}  // namespace tipcast::server
