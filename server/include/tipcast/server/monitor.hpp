// The monitoring server's entry point, as the CLI sees it.
//
// Placeholder: the Foxglove WebSocket server is built by the remote-monitoring issue.
// Until then start_monitor() reports that no server is available and the run goes on
// without one.
#pragma once

#include <memory>
#include <string>

#include "tipcast/runtime.hpp"

namespace tipcast::server {

struct ServerOptions {
  std::string listen = "127.0.0.1:8765";  ///< HOST:PORT
  std::string token;                      ///< empty: writes are off
};

class MonitorServer {
 public:
  virtual ~MonitorServer() = default;
  virtual std::string address() const = 0;
};

/// True when this build has a monitoring server.
bool monitor_available();

/// Starts serving the runtime; returns nullptr when unavailable. Throws
/// std::runtime_error when the address cannot be bound.
std::unique_ptr<MonitorServer> start_monitor(Runtime& runtime, const ServerOptions& options);

}  // namespace tipcast::server
