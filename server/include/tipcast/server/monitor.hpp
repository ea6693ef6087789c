// The monitoring server: one port serving HTTP and the Foxglove WebSocket protocol.
//
//   GET /            the live dashboard (server/web, bundled at build time)
//   GET /api/graph   nodes, kinds, ports, parameter values and schemas, counters, lateness
//   GET /healthz     "ok"
//   WebSocket on /   subprotocol foxglove.websocket.v1 (docs/network-api.md#websocket-protocol)
//
// Every topic of the graph is a channel `/NODE/OUTPUT` with `encoding: json` and the JSON
// Schema of its message type (message_codec.hpp); every node parameter is a Foxglove
// parameter `/NODE/PARAM`. Runtime-settable parameters can be changed with setParameters
// through Runtime::set_parameter (validated, applied between two process() calls and
// announced on runtime/events); writes need the token, passed as `?token=...` on the
// WebSocket URL. Without a configured token nobody can write. The server hears every
// applied change from the runtime (Runtime::add_parameter_observer, handed over like a
// message) and pushes it, in order, to the clients subscribed to that parameter.
//
// Threads and back-pressure: the server runs on its own threads. The pipeline hands each
// message of a subscribed topic (and every event) over through a bounded queue under a
// short lock, never waiting for the network; the server encodes it once and queues it for
// every subscriber. Each subscription of each client has a bounded queue that drops its
// oldest message when full; drops are counted and reported to the client with a status
// message (level 1) about once a second. A client that stops reading therefore loses data
// but never slows the pipeline or the other clients.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <yaml-cpp/yaml.h>

#include "tipcast/runtime.hpp"

namespace tipcast::server {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

struct ServerOptions {
  std::string listen = "127.0.0.1:8765";  ///< HOST:PORT; port 0 picks a free port
  std::string token;                      ///< empty: writes are off
  std::size_t max_clients = 32;           ///< WebSocket clients at once; more get HTTP 503
  std::size_t max_connections = 128;      ///< HTTP connections open at once (not yet WebSocket); more get 503
  std::size_t max_message_bytes = 1 << 16;  ///< largest incoming WebSocket message or HTTP request
  double idle_timeout_s = 30.0;           ///< close a client silent this long (pings at half of it)
  double request_timeout_s = 10.0;        ///< a whole HTTP request (headers and body) must arrive within this
  std::size_t handover_size = 65536;      ///< messages the pipeline may hand over before the oldest is dropped
  int threads = 2;                        ///< network threads
  // A client's backlog: the messages encoded for it and not yet written to its socket. Past
  // either bound the oldest are dropped, counted, and reported to it once a second.
  std::size_t message_backlog = 65536;     ///< messages waiting per client
  std::size_t send_buffer_limit = 16 << 20;  ///< bytes (payloads) waiting per client
  /// Many frames per socket write (true), or one write per frame as before 2026-12 (for
  /// the benchmark's comparison only).
  bool coalesce = true;
  double history_s = 30.0;         ///< GET /api/history keeps this much of every numeric topic; 0: off
  double history_bucket_s = 0.01;  ///< its resolution: min and max of every field per bucket
  double image_rate = 10.0;        ///< image channel frames per wall second per subscriber, at most
};

/// Reads the pipeline's `server:` block into `options`: listen, max_clients, max_connections,
/// max_message_bytes, idle_timeout (s), request_timeout (s), queue_size, threads. Throws std::runtime_error
/// naming the key for a bad value.
void apply_server_block(const YAML::Node& block, ServerOptions& options);

/// Counters of a running server (thread-safe snapshot).
struct ServerStats {
  std::size_t clients = 0;            ///< WebSocket clients connected now
  std::uint64_t clients_total = 0;    ///< accepted since the start
  std::uint64_t clients_refused = 0;  ///< refused: no subprotocol, too many clients, bad path
  std::uint64_t messages_sent = 0;    ///< MessageData frames written
  std::uint64_t client_drops = 0;     ///< messages dropped from full subscription queues
  std::uint64_t handover_drops = 0;   ///< messages (and parameter changes) dropped before the server could take them
  std::uint64_t http_requests = 0;
  std::uint64_t accept_errors = 0;    ///< failed accepts (out of file descriptors), retried after 100 ms
  std::uint64_t connections_refused = 0;  ///< HTTP connections closed at once: max_connections were open
  std::uint64_t socket_writes = 0;        ///< WebSocket socket writes (each carries one frame or more)
  std::uint64_t bytes_sent = 0;           ///< bytes written to WebSocket sockets
  std::uint64_t images_encoded = 0;       ///< image channel frames encoded (PNG, base64)
  std::uint64_t image_errors = 0;         ///< image frames that could not be encoded (not 8-bit grey), skipped
  std::uint64_t history_requests = 0;     ///< GET /api/history answered
};

class MonitorServer {
 public:
  virtual ~MonitorServer() = default;
  /// The bound HOST:PORT (the real port when 0 was asked for).
  virtual std::string address() const = 0;
  virtual ServerStats stats() const = 0;
};

/// True when this build has a monitoring server.
bool monitor_available();

/// Starts serving the runtime; call before runtime.run() (it adds an observer). The
/// server must be destroyed before the runtime. Throws std::runtime_error when the
/// address cannot be parsed or bound.
std::unique_ptr<MonitorServer> start_monitor(Runtime& runtime, const ServerOptions& options);

}  // namespace tipcast::server
