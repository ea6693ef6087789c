// The monitoring server: Boost.Beast HTTP + WebSocket sessions around a Hub that takes
// messages from the pipeline and fans them out. See monitor.hpp for the design.
#include <pthread.h>

#include <atomic>
#include <csignal>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <system_error>
#include <thread>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <spdlog/spdlog.h>

#include "client_backlog.hpp"
#include "coalescing_stream.hpp"
#include "history.hpp"
#include "http_routes.hpp"
#include "image_channel.hpp"
#include "protocol.hpp"
#include "tipcast/diagnostics.hpp"
#include "tipcast/message_codec.hpp"
#include "tipcast/server/monitor.hpp"
#include "tipcast/param_json.hpp"
#include "web_assets.hpp"

namespace tipcast::server {

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxControlQueue = 4096;
// How often the hub takes what the pipeline handed over: the latency it adds is at most this.
constexpr auto kPumpInterval = std::chrono::milliseconds(1);
constexpr auto kIdlePumpInterval = std::chrono::milliseconds(10);  // no WebSocket client connected  // replies a client has not read: beyond, close it
// Unread replies at which the server stops reading a client's requests until they are sent
// (TCP then holds the client back), and the level below which it reads again.
constexpr std::size_t kPauseReadingAt = 256, kResumeReadingBelow = 64;

beast::string_view bsv(std::string_view s) { return {s.data(), s.size()}; }

std::string random_session_id() {
  std::random_device rd;
  std::mt19937_64 gen((static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^
                      static_cast<std::uint64_t>(Clock::now().time_since_epoch().count()));
  return fmt::format("{:016x}", gen());
}

/// Constant-time comparison, so the token cannot be guessed byte by byte from timing.
bool same_secret(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

tcp::endpoint parse_listen(const std::string& listen) {
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos || colon + 1 >= listen.size()) {
    throw std::runtime_error("listen address '" + listen + "' is not HOST:PORT");
  }
  std::string host = listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  if (host == "localhost" || host.empty()) host = "127.0.0.1";
  int port = -1;
  try {
    std::size_t used = 0;
    port = std::stoi(listen.substr(colon + 1), &used);
    if (used != listen.size() - colon - 1) port = -1;
  } catch (const std::exception&) {
    port = -1;
  }
  if (port < 0 || port > 65535) throw std::runtime_error("listen address '" + listen + "': bad port");
  boost::system::error_code ec;
  const auto addr = net::ip::make_address(host, ec);
  if (ec) throw std::runtime_error("listen address '" + listen + "': '" + host + "' is not an IP address");
  return tcp::endpoint(addr, static_cast<unsigned short>(port));
}

std::string endpoint_text(const tcp::endpoint& ep) {
  const auto a = ep.address();
  return (a.is_v6() ? "[" + a.to_string() + "]" : a.to_string()) + ":" + std::to_string(ep.port());
}

class WsSession;

/// Signals are the application's business (tipcast run takes SIGINT and SIGTERM on a thread
/// of its own): the server's threads never let one land on them.
void block_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGPIPE, SIGALRM, SIGCHLD}) sigaddset(&set, sig);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

/// A data message encoded once for every client subscribed to its topic.
struct EncodedMessage {
  int topic;
  std::uint64_t t_ns;
  std::shared_ptr<const std::string> payload;
};


/// A message handed over by the pipeline.
struct Handover {
  int topic;
  Message msg;
};

/// The pipeline's side of the hand-over. The runtime's observer holds it, and it may
/// outlive the server's threads and io_context, so it holds no Asio object. The run thread
/// only appends under a short lock, never wakes a server thread (a wake-up is a system call
/// and, on a virtual machine, a context switch costing more than the message): the hub
/// drains it on its own clock, every kPumpInterval.
struct HandoverLink {
  HandoverLink(std::size_t topics, std::size_t capacity)
      : sub_counts(std::make_unique<std::atomic<int>[]>(topics)), kept(topics, false), capacity(capacity) {}

  /// Called by the observer on the run thread: a short lock, never the network.
  void offer(int topic, const Message& msg) {
    if (detached.load(std::memory_order_relaxed)) return;
    if (!seen_running.load(std::memory_order_relaxed)) seen_running.store(true);
    if (topic != 0 && sub_counts[topic].load(std::memory_order_relaxed) == 0 && !kept[topic]) return;
    std::lock_guard lock(mutex);
    if (!attached) return;
    // Events (parameter changes, faults) are rare and matter: they have their own queue,
    // so a flood of data cannot push them out.
    auto& queue = topic == 0 ? events : incoming;
    if (queue.size() >= capacity) {
      queue.pop_front();
      drops.fetch_add(1, std::memory_order_relaxed);
    }
    queue.push_back(Handover{topic, msg});
  }

  /// Called by the runtime's parameter observer on the run thread, after the node got the
  /// value: queued like a message (a short lock, no wake-up), pushed to the clients that
  /// subscribed to the parameter at the next drain.
  void offer_change(const ParameterChange& change) {
    if (detached.load(std::memory_order_relaxed)) return;
    std::lock_guard lock(mutex);
    if (!attached) return;
    if (changes.size() >= capacity) {
      changes.pop_front();
      drops.fetch_add(1, std::memory_order_relaxed);
    }
    changes.push_back(change);
  }

  void detach() {
    detached.store(true);
    std::lock_guard lock(mutex);
    attached = false;
    incoming.clear();
    events.clear();
    changes.clear();
  }

  std::unique_ptr<std::atomic<int>[]> sub_counts;  ///< subscriptions per topic
  std::vector<bool> kept;  ///< topics the history keeps: handed over whether subscribed or not (set before the run)
  const std::size_t capacity;
  std::atomic<bool> detached{false}, seen_running{false};
  std::atomic<std::uint64_t> drops{0};
  std::mutex mutex;
  std::deque<Handover> incoming, events;
  std::deque<ParameterChange> changes;  ///< applied parameter changes, in the order the nodes got them
  bool attached = false;
};

/// Shared state of the server: the runtime, the channels, the subscriptions and the
/// hand-over queue from the pipeline.
class Hub : public std::enable_shared_from_this<Hub> {
 public:
  Hub(Runtime& runtime, ServerOptions options, net::io_context& ioc)
      : runtime_(runtime),
        options_(std::move(options)),
        session_id_(random_session_id()),
        channels_(protocol::make_channels(runtime.graph())),
        strand_(net::make_strand(ioc)),
        timer_(strand_),
        link_(std::make_shared<HandoverLink>(runtime.graph().topics.size(), options_.handover_size)) {
    topic_json_.resize(runtime.graph().topics.size());
    if (options_.history_s > 0) {
      history_ = std::make_unique<History>(runtime.graph(), options_.history_s, options_.history_bucket_s);
      for (std::size_t t = 0; t < runtime.graph().topics.size(); ++t) link_->kept[t] = history_->keeps(static_cast<int>(t));
    }
  }

  /// GET /api/history's answer: the status and the body.
  std::pair<http::status, std::string> history_response(const http_routes::Route& route) {
    if (!history_) return {http::status::not_found, "history is off (server.history: 0)\n"};
    // Up to kIdlePumpInterval of messages may still wait in the hand-over: not seen here.
    try {
      json doc = history_->to_json(route.topics, route.seconds, time_to_seconds(runtime_.now()));
      history_requests_.fetch_add(1, std::memory_order_relaxed);
      return {http::status::ok, doc.dump()};
    } catch (const std::invalid_argument& e) {
      return {http::status::bad_request, std::string(e.what()) + "\n"};
    }
  }

  /// Opens the hand-over and starts draining it every kPumpInterval on this hub's strand.
  std::shared_ptr<HandoverLink> link() {
    {
      std::lock_guard lock(link_->mutex);
      link_->attached = true;
    }
    net::post(strand_, [self = shared_from_this()] { self->pump(); });
    return link_;
  }

  Runtime& runtime() { return runtime_; }
  const ServerOptions& options() const { return options_; }
  const std::string& session_id() const { return session_id_; }
  const std::vector<protocol::Channel>& channels() const { return channels_; }
  const protocol::Channel* find_channel(std::uint64_t id) const {
    for (const auto& c : channels_) {
      if (c.id == id) return &c;
    }
    return nullptr;
  }
  bool run_ended() const { return link_->seen_running.load() && !runtime_.running(); }

  /// A subscription to `topic` began or ended: the hand-over only passes topics somebody
  /// subscribed to (and those the history keeps).
  void count_subscription(int topic, int delta) { link_->sub_counts[topic].fetch_add(delta); }

  bool add_session(const std::shared_ptr<WsSession>& s) {
    std::lock_guard lock(sessions_mutex_);
    std::erase_if(sessions_, [](const auto& w) { return w.expired(); });
    if (sessions_.size() >= options_.max_clients) return false;
    sessions_.push_back(s);
    clients_total_.fetch_add(1);
    return true;
  }
  void remove_session(const WsSession* s) {
    std::lock_guard lock(sessions_mutex_);
    std::erase_if(sessions_, [&](const std::weak_ptr<WsSession>& w) {
      auto p = w.lock();
      return !p || p.get() == s;
    });
  }
  std::vector<std::shared_ptr<WsSession>> sessions() {
    std::lock_guard lock(sessions_mutex_);
    std::vector<std::shared_ptr<WsSession>> out;
    for (auto& w : sessions_) {
      if (auto p = w.lock()) out.push_back(std::move(p));
    }
    return out;
  }
  std::size_t session_count() {
    std::lock_guard lock(sessions_mutex_);
    return static_cast<std::size_t>(
        std::count_if(sessions_.begin(), sessions_.end(), [](const auto& w) { return !w.expired(); }));
  }

  void start_timer();

  ~Hub() {
    worker_guard_.reset();
    worker_ioc_.stop();
    if (worker_.joinable()) {
      if (worker_.get_id() == std::this_thread::get_id()) {
        worker_.detach();
      } else {
        worker_.join();
      }
    }
  }

  /// Starts the worker thread (throws std::system_error when it cannot).
  void start_worker() {
    worker_ = std::thread([this] {
      block_signals();
      worker_ioc_.run();
    });
  }
  /// Runs `job` on the worker thread, away from the network threads; once the server stops,
  /// drops it (a job holds its HTTP session, which holds the hub: queued past the worker's
  /// end it would keep both alive for ever).
  void off_network(std::function<void()> job) {
    std::lock_guard lock(worker_mutex_);
    if (worker_closed_) return;
    net::post(worker_ioc_, std::move(job));
  }

  void stop() {
    stopping_.store(true);
    {
      std::lock_guard lock(worker_mutex_);
      worker_closed_ = true;
    }
    // The jobs already queued still run (run() returns once they are done), then the thread ends.
    worker_guard_.reset();
    if (worker_.joinable()) worker_.join();
    link_->detach();
    net::post(strand_, [self = shared_from_this()] {
      self->timer_.cancel();
      self->pump_timer_.cancel();
    });
  }

  ServerStats stats() {
    ServerStats s;
    s.clients = session_count();
    s.clients_total = clients_total_.load();
    s.clients_refused = clients_refused_.load();
    s.messages_sent = messages_sent_.load();
    s.client_drops = client_drops_.load();
    s.handover_drops = link_->drops.load();
    s.http_requests = http_requests_.load();
    s.accept_errors = accept_errors_.load();
    s.connections_refused = connections_refused_.load();
    s.socket_writes = socket_writes_.load();
    s.bytes_sent = bytes_sent_.load();
    s.images_encoded = images_encoded_.load();
    s.image_errors = image_errors_.load();
    s.history_requests = history_requests_.load();
    return s;
  }

  std::atomic<std::uint64_t> clients_total_{0}, clients_refused_{0}, messages_sent_{0}, client_drops_{0},
      http_requests_{0}, accept_errors_{0}, connections_refused_{0}, socket_writes_{0}, bytes_sent_{0},
      images_encoded_{0}, history_requests_{0}, image_errors_{0};

  /// Logs a parameter write by a client, at most one a second (a flood of writes would
  /// otherwise be a flood of log lines); the ones left out are counted in the next.
  void log_client_write(const std::string& line) {
    std::lock_guard lock(log_mutex_);
    const auto now = Clock::now();
    if (now - last_write_log_ < std::chrono::seconds(1)) {
      ++unlogged_writes_;
      return;
    }
    if (unlogged_writes_ > 0) spdlog::info("monitor: {} more parameter writes by clients", unlogged_writes_);
    spdlog::info("{}", line);
    unlogged_writes_ = 0;
    last_write_log_ = now;
  }

 private:
  void pump();
  void drain();
  void deliver_image(const Handover& h, std::uint64_t t_ns, Clock::time_point now,
                     const std::vector<std::shared_ptr<WsSession>>& sessions);
  void push_parameter_changes(const std::vector<std::shared_ptr<WsSession>>& sessions);

  Runtime& runtime_;
  const ServerOptions options_;
  const std::string session_id_;
  const std::vector<protocol::Channel> channels_;
  net::strand<net::io_context::executor_type> strand_;
  net::steady_timer timer_;
  net::steady_timer pump_timer_{strand_};
  std::atomic<bool> stopping_{false};

  std::shared_ptr<HandoverLink> link_;
  // drain()'s, on the strand; capacity kept between drains.
  std::deque<Handover> batch_, events_;
  std::deque<ParameterChange> changes_;
  std::vector<EncodedMessage> encoded_;
  std::vector<json> topic_json_;  // one object per topic, refilled per message (assign_message_json)
  std::unique_ptr<History> history_;
  net::io_context worker_ioc_;
  net::executor_work_guard<net::io_context::executor_type> worker_guard_{net::make_work_guard(worker_ioc_)};
  std::thread worker_;
  std::mutex worker_mutex_;
  bool worker_closed_ = false;  // under worker_mutex_
  std::map<int, bool> image_error_said_;  // drain()'s, on the strand

  std::mutex sessions_mutex_;
  std::vector<std::weak_ptr<WsSession>> sessions_;

  std::mutex log_mutex_;
  Clock::time_point last_write_log_{};
  std::uint64_t unlogged_writes_ = 0;
};

/// Bytes of data frames put into one socket write at most (more wait in the backlog, where
/// the oldest can still be dropped for a client that falls behind).
constexpr std::size_t kBatchBytes = 256 * 1024;

/// One WebSocket client.
///
/// Send path: replies and statuses (`control_`) and data (`backlog_`, one per client, in
/// publication order) wait under q_mutex_; on the session's strand, whenever no socket
/// write is in flight, fill() frames everything waiting (replies first, data up to
/// kBatchBytes) with Beast's synchronous write into the CoalescingStream below the
/// WebSocket stream and flushes it as one socket write. With `coalesce: false` each frame
/// is its own socket write (the benchmark's comparison).
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, std::shared_ptr<Hub> hub, bool can_write, bool bad_token)
      : ws_(std::move(socket)),
        hub_(std::move(hub)),
        can_write_(can_write),
        bad_token_(bad_token),
        backlog_(hub_->options().message_backlog, hub_->options().send_buffer_limit,
                 hub_->runtime().graph().topics.size()),
        subs_by_topic_(hub_->runtime().graph().topics.size()) {}

  void start(http::request<http::string_body> req) {
    ws_.next_layer().set_owner(weak_from_this());
    ws_.next_layer().on_written([this](beast::error_code ec, std::size_t bytes) { on_written(ec, bytes); });
    websocket::stream_base::timeout t{};
    t.handshake_timeout = std::chrono::seconds(10);
    t.idle_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(hub_->options().idle_timeout_s * 1000));
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.read_message_max(hub_->options().max_message_bytes);
    ws_.auto_fragment(false);
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, kSubprotocol);
      res.set(http::field::server, "tipcast");
    }));
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::on_accept, shared_from_this()));
  }

  /// Any thread (the hub's drain): queues the messages of topics this client subscribed to,
  /// one lock for the whole batch.
  void enqueue(const std::vector<EncodedMessage>& batch) {
    std::lock_guard lock(q_mutex_);
    const std::uint64_t dropped_before = backlog_.drops_total();
    bool queued = false;
    for (const EncodedMessage& m : batch) {
      for (const std::uint32_t id : subs_by_topic_[m.topic]) {
        backlog_.push(id, m.t_ns, m.payload);
        queued = true;
      }
    }
    count_drops_since(dropped_before);
    if (queued) kick_locked();
  }

  /// Any thread: true when a subscription of this client to image topic `topic` is due a
  /// frame at `now` (image_rate per subscriber); with `take`, queues `payload` for every
  /// due subscription and starts their next interval.
  bool image_due(int topic, Clock::time_point now, const EncodedMessage* take) {
    std::lock_guard lock(q_mutex_);
    bool due = false;
    for (const std::uint32_t id : subs_by_topic_[topic]) {
      auto& next = next_image_[id];
      if (now < next) continue;
      due = true;
      if (!take) continue;
      next = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / hub_->options().image_rate));
      const std::uint64_t dropped_before = backlog_.drops_total();
      backlog_.push(id, take->t_ns, take->payload);
      count_drops_since(dropped_before);
    }
    if (due && take) kick_locked();
    return due;
  }

  /// Any thread: queues a JSON text message.
  void send_json(const json& j) {
    std::lock_guard lock(q_mutex_);
    if (control_.size() >= kMaxControlQueue) {
      // Closed at once, not at the next write: a client that reads nothing has a write
      // pending forever, and the next write would never come.
      if (!overflowed_) {
        overflowed_ = true;
        spdlog::warn("monitor: closing a client that does not read its replies ({} queued)", control_.size());
        abort();
      }
      return;
    }
    control_.push_back(j.dump());
    kick_locked();
  }

  /// Any thread, once a second: tells the client, in one status line, how many messages it
  /// lost since the last report and of which topics.
  void report_drops() {
    std::vector<std::uint64_t> drops;
    {
      std::lock_guard lock(q_mutex_);
      drops = backlog_.take_drops();
    }
    std::uint64_t total = 0;
    std::string detail;
    for (std::size_t topic = 0; topic < drops.size(); ++topic) {
      if (drops[topic] == 0) continue;
      total += drops[topic];
      if (!detail.empty()) detail += ", ";
      detail += fmt::format("/{}: {}", hub_->runtime().graph().topics[topic].name, drops[topic]);
    }
    if (total == 0) return;
    send_json(protocol::status(
        1, fmt::format("client too slow: dropped {} oldest messages in the last second ({}); backlog limit {} "
                       "messages, {} MiB",
                       total, detail, backlog_.max_messages(), backlog_.max_bytes() / (1024.0 * 1024.0))));
  }

  bool parameter_subscribed(const std::string& name) {
    std::lock_guard lock(q_mutex_);
    return param_subs_.count(name) > 0;
  }

  /// Any thread: closes the connection at once (server shutdown, a client too slow).
  void abort() {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      beast::error_code ec;
      beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
      beast::get_lowest_layer(self->ws_).socket().close(ec);
      // No read may be pending (reading paused) to fail and unsubscribe: do it here.
      self->finish();
    });
  }

 private:
  void count_drops_since(std::uint64_t before) {
    if (backlog_.drops_total() != before) hub_->client_drops_.fetch_add(backlog_.drops_total() - before, std::memory_order_relaxed);
  }

  void kick_locked() {
    if (kick_pending_) return;
    kick_pending_ = true;
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      {
        std::lock_guard lock(self->q_mutex_);
        self->kick_pending_ = false;
      }
      self->fill();
    });
  }

  void on_accept(beast::error_code ec) {
    if (ec) {
      finish();
      return;
    }
    accepted_ = true;
    send_json(protocol::server_info(hub_->runtime().graph().config.name, hub_->session_id()));
    send_json(protocol::advertise(hub_->channels()));
    if (bad_token_) send_json(protocol::status(1, "token not accepted: this connection is read-only"));
    do_read();
  }

  void do_read() { ws_.async_read(rbuf_, beast::bind_front_handler(&WsSession::on_read, shared_from_this())); }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec) {
      finish();
      return;
    }
    handle(protocol::parse_client_message(beast::buffers_to_string(rbuf_.data()), ws_.got_text()));
    rbuf_.consume(rbuf_.size());
    if (control_backlog() >= kPauseReadingAt) return pause_reading();
    do_read();
  }

  std::size_t control_backlog() {
    std::lock_guard lock(q_mutex_);
    return control_.size();
  }

  /// A client sending requests faster than it reads the replies (a flood, or one that never
  /// reads) is not read from until its replies are out; one that stays so for the idle
  /// timeout is closed.
  void pause_reading() {
    paused_ = true;
    pause_timer_.expires_after(std::chrono::milliseconds(static_cast<std::int64_t>(hub_->options().idle_timeout_s * 1000)));
    pause_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec || !self->paused_) return;
      spdlog::warn("monitor: closing a client that has not read its replies for {} s", self->hub_->options().idle_timeout_s);
      self->abort();
    });
  }

  void resume_reading_if_drained() {
    if (!paused_ || finished_ || control_backlog() >= kResumeReadingBelow) return;
    paused_ = false;
    pause_timer_.cancel();
    do_read();
  }

  /// On the strand: frames what waits into the stream below and writes it, unless a socket
  /// write is in flight (its completion calls this again).
  void fill() {
    auto& out = ws_.next_layer();
    // Not once the closing handshake has begun (is_open() is false then): nothing may follow
    // the close frame, and the teardown waits for the writes to end.
    if (!accepted_ || finished_ || !ws_.is_open() || out.writing()) return;
    const bool coalesce = hub_->options().coalesce;
    texts_.clear();
    batch_.clear();
    {
      std::lock_guard lock(q_mutex_);
      if (overflowed_) return;
      // Replies and statuses go before data.
      while (!control_.empty() && (coalesce || texts_.empty())) {
        texts_.push_back(std::move(control_.front()));
        control_.pop_front();
      }
      std::size_t bytes = 0;
      while (!backlog_.empty() && (coalesce ? bytes < kBatchBytes : texts_.empty() && batch_.empty())) {
        bytes += backlog_.next_bytes();
        batch_.push_back(backlog_.pop());
      }
    }
    if (texts_.empty() && batch_.empty()) return;
    beast::error_code ec;
    ws_.text(true);
    for (const std::string& text : texts_) {
      ws_.write(net::buffer(text), ec);
      if (ec) break;
    }
    ws_.binary(true);
    for (std::size_t i = 0; i < batch_.size() && !ec; ++i) {
      const auto header = protocol::message_data_header(batch_[i].subscription, batch_[i].t_ns);
      const std::array<net::const_buffer, 2> frame{net::buffer(header), net::buffer(*batch_[i].payload)};
      ws_.write(frame, ec);
    }
    in_flight_data_ = batch_.size();
    batch_.clear();  // the bytes are in the stream's buffer: release the payloads now
    texts_.clear();
    if (ec) return abort();
    out.flush();
  }

  /// On the strand, after each socket write (Beast's own ones too: their bytes count, and
  /// the data frames of the write fill() started, if it was this one).
  void on_written(beast::error_code ec, std::size_t bytes) {
    hub_->socket_writes_.fetch_add(1, std::memory_order_relaxed);
    hub_->bytes_sent_.fetch_add(bytes, std::memory_order_relaxed);
    if (ec) {
      in_flight_data_ = 0;
      return abort();
    }
    hub_->messages_sent_.fetch_add(in_flight_data_, std::memory_order_relaxed);
    in_flight_data_ = 0;
    resume_reading_if_drained();
    fill();
  }

  void finish() {
    if (finished_) return;
    finished_ = true;
    pause_timer_.cancel();
    for (const auto& [id, topic] : subscriptions_) hub_->count_subscription(topic, -1);
    subscriptions_.clear();
    {
      std::lock_guard lock(q_mutex_);
      for (auto& ids : subs_by_topic_) ids.clear();
      backlog_.clear();
      control_.clear();
    }
    hub_->remove_session(this);
  }

  void error(const std::string& text) { send_json(protocol::status(2, text)); }

  /// Acts on a client message (protocol::parse_client_message read it).
  void handle(const protocol::ClientMessage& m) {
    using Op = protocol::ClientMessage::Op;
    switch (m.op) {
      case Op::refused: return error(m.error);
      case Op::subscribe: return on_subscribe(m);
      case Op::unsubscribe: return on_unsubscribe(m);
      case Op::get_parameters: return on_get_parameters(m);
      case Op::set_parameters: return on_set_parameters(m);
      case Op::subscribe_parameter_updates: return on_parameter_updates(m, true);
      case Op::unsubscribe_parameter_updates: return on_parameter_updates(m, false);
    }
  }

  void on_subscribe(const protocol::ClientMessage& m) {
    for (const auto& s : m.subscriptions) {
      if (!s.error.empty()) {
        error(s.error);
        continue;
      }
      if (subscriptions_.count(s.id)) {
        error(fmt::format("subscribe: subscription id {} is already in use", s.id));
        continue;
      }
      const protocol::Channel* c = hub_->find_channel(s.channel);
      if (!c) {
        error(fmt::format("subscribe: unknown channel {}", s.channel));
        continue;
      }
      {
        std::lock_guard lock(q_mutex_);
        subs_by_topic_[c->topic].push_back(s.id);
        backlog_.add_subscription(s.id, c->topic);
        next_image_[s.id] = Clock::time_point{};
      }
      subscriptions_[s.id] = c->topic;
      hub_->count_subscription(c->topic, +1);
    }
  }

  void on_unsubscribe(const protocol::ClientMessage& m) {
    for (const auto& u : m.unsubscriptions) {
      auto it = u.id ? subscriptions_.find(*u.id) : subscriptions_.end();
      if (it == subscriptions_.end()) {
        error("unsubscribe: unknown subscription id " + u.text);
        continue;
      }
      hub_->count_subscription(it->second, -1);
      {
        std::lock_guard lock(q_mutex_);
        std::erase(subs_by_topic_[it->second], it->first);
        next_image_.erase(it->first);
        backlog_.remove_subscription(it->first);
      }
      subscriptions_.erase(it);
    }
  }

  void on_get_parameters(const protocol::ClientMessage& m) {
    std::vector<std::string> unknown;
    json entries = protocol::parameter_entries(hub_->runtime(), m.names, &unknown);
    for (const auto& u : unknown) error("getParameters: unknown parameter '" + u + "'");
    send_json(protocol::parameter_values(std::move(entries), m.id));
  }

  void on_set_parameters(const protocol::ClientMessage& m) {
    std::vector<std::string> names;
    for (const auto& a : m.assignments) {
      if (a.error.empty()) names.push_back(a.name);
    }
    if (!can_write_) {
      error(hub_->options().token.empty()
                ? "setParameters refused: writes are off (the server was started without a token)"
                : "setParameters refused: this connection is read-only (connect with ?token=...)");
      if (m.id) send_json(protocol::parameter_values(protocol::parameter_entries(hub_->runtime(), names, nullptr), m.id));
      return;
    }
    if (hub_->run_ended()) {
      error("setParameters refused: the run has ended");
      return;
    }
    const Graph& g = hub_->runtime().graph();
    json entries = json::array();
    for (const auto& a : m.assignments) {
      if (!a.error.empty()) {
        error(a.error);
        continue;
      }
      const std::string& name = a.name;
      const auto ref = protocol::split_parameter_name(name);
      const int node = ref ? g.find_node(ref->node) : -1;
      const ParamSpec* spec = node >= 0 ? g.nodes[node].spec.find_param(ref->param) : nullptr;
      if (!spec) {
        error("setParameters: unknown parameter '" + name + "'");
        continue;
      }
      if (a.value.is_null()) {
        error("setParameters: parameter '" + name + "' cannot be unset");
        continue;
      }
      const auto value = param_value_from_json(*spec, a.value);
      if (!value) {
        error(fmt::format("setParameters: parameter '{}' is {}, not {}", name, param_type_name(spec->type),
                          a.value.dump()));
        continue;
      }
      if (auto why = hub_->runtime().set_parameter(ref->node, ref->param, *value)) {
        error("setParameters: " + *why);
        continue;
      }
      entries.push_back(protocol::parameter_entry(name, *spec, normalize_param_value(*spec, *value)));
      hub_->log_client_write(fmt::format("monitor: {} set to {} by a client", name, param_value_text(*value)));
    }
    if (m.id) send_json(protocol::parameter_values(std::move(entries), m.id));
  }

  void on_parameter_updates(const protocol::ClientMessage& m, bool subscribe) {
    const std::vector<std::string>& names = m.names;
    std::vector<std::string> unknown;
    std::lock_guard lock(q_mutex_);
    if (names.empty()) {
      if (!subscribe) {
        param_subs_.clear();
        return;
      }
      for (const json& e : protocol::parameter_entries(hub_->runtime(), {}, nullptr)) param_subs_.insert(e["name"]);
      return;
    }
    protocol::parameter_entries(hub_->runtime(), names, &unknown);
    for (const auto& n : names) {
      if (std::find(unknown.begin(), unknown.end(), n) != unknown.end()) continue;
      if (subscribe) {
        param_subs_.insert(n);
      } else {
        param_subs_.erase(n);
      }
    }
    if (!unknown.empty()) {
      control_.push_back(protocol::status(2, "parameter updates: unknown parameter '" + unknown.front() + "'").dump());
      kick_locked();
    }
  }

  websocket::stream<CoalescingStream> ws_;
  std::shared_ptr<Hub> hub_;
  const bool can_write_, bad_token_;
  beast::flat_buffer rbuf_;

  // On the session's strand.
  bool accepted_ = false, finished_ = false, paused_ = false;
  net::steady_timer pause_timer_{ws_.get_executor()};
  std::vector<std::string> texts_;      // fill()'s scratch, capacity kept
  std::vector<OutgoingMessage> batch_;  // fill()'s scratch, capacity kept
  std::size_t in_flight_data_ = 0;  // data frames in the socket write fill() started
  std::map<std::uint32_t, int> subscriptions_;  // id -> topic

  // Under q_mutex_: shared with the fan-out.
  std::mutex q_mutex_;
  bool kick_pending_ = false, overflowed_ = false;
  std::deque<std::string> control_;
  ClientBacklog backlog_;
  std::vector<std::vector<std::uint32_t>> subs_by_topic_;  // topic -> subscription ids
  std::map<std::uint32_t, Clock::time_point> next_image_;  // image subscriptions: next frame due
  std::set<std::string> param_subs_;
};

/// The hub's clock: drains the hand-over every kPumpInterval (about a thousand wake-ups a
/// second, whatever the message rate: each client then gets one socket write per interval
/// with everything published in it).
void Hub::pump() {
  drain();
  // Without clients only the history needs the messages, and it is read on request: a
  // tenth of the wake-ups.
  pump_timer_.expires_after(session_count() > 0 ? kPumpInterval : kIdlePumpInterval);
  pump_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (!ec && !self->stopping_.load()) self->pump();
  });
}

void Hub::drain() {
  {
    std::lock_guard lock(link_->mutex);
    batch_.swap(link_->incoming);
    events_.swap(link_->events);
    changes_.swap(link_->changes);
  }
  const auto now = Clock::now();
  const auto sessions = this->sessions();
  const Graph& g = runtime_.graph();
  for (const auto* list : {&events_, &batch_}) {
    for (const Handover& h : *list) {
      if (history_) history_->add(h.topic, h.msg);
      if (link_->sub_counts[h.topic].load(std::memory_order_relaxed) == 0) continue;
      const auto t = static_cast<std::uint64_t>(std::max<Time>(h.msg.t, 0));
      if (g.topics[h.topic].type == MessageType::image) {
        // What came before the frame is queued before it (publication order; frames are rare).
        for (const auto& s : sessions) s->enqueue(encoded_);
        encoded_.clear();
        deliver_image(h, t, now, sessions);
        continue;
      }
      json& doc = topic_json_[h.topic];
      if (!doc.is_object() || doc.size() == 0 || h.msg.type() != g.topics[h.topic].type) doc = json::object();
      assign_message_json(h.msg, doc);
      encoded_.push_back(EncodedMessage{h.topic, t, std::make_shared<const std::string>(doc.dump())});
    }
  }
  if (!encoded_.empty()) {
    for (const auto& s : sessions) s->enqueue(encoded_);
  }
  encoded_.clear();
  batch_.clear();
  events_.clear();
  if (!changes_.empty()) push_parameter_changes(sessions);
  changes_.clear();
}

/// Image frames are encoded only for a subscriber due one (image_rate a wall second each),
/// once for all of them.
void Hub::deliver_image(const Handover& h, std::uint64_t t_ns, Clock::time_point now,
                        const std::vector<std::shared_ptr<WsSession>>& sessions) {
  const bool due = std::any_of(sessions.begin(), sessions.end(), [&](const auto& s) { return s->image_due(h.topic, now, nullptr); });
  if (!due) return;
  const protocol::Channel* channel = find_channel(protocol::channel_id_of_topic(h.topic));
  std::shared_ptr<const std::string> payload;
  try {
    payload = std::make_shared<const std::string>(compressed_image_json(h.msg, channel ? channel->frame_id : "tipcast"));
  } catch (const std::invalid_argument& e) {
    // A frame that is not an 8-bit grey image: counted, and said once per topic.
    image_errors_.fetch_add(1, std::memory_order_relaxed);
    if (!image_error_said_[h.topic]) {
      image_error_said_[h.topic] = true;
      spdlog::warn("monitor: /{}: cannot encode a frame ({}); such frames are skipped", runtime_.graph().topics[h.topic].name, e.what());
    }
    return;
  }
  const EncodedMessage encoded{h.topic, t_ns, std::move(payload)};
  images_encoded_.fetch_add(1, std::memory_order_relaxed);
  for (const auto& s : sessions) s->image_due(h.topic, now, &encoded);
}

/// Every parameter change the runtime told the hand-over of, in order, as one
/// parameterValues (no id) per change to each client subscribed to that parameter: a value
/// set and set back between two drains is seen twice, not missed.
void Hub::push_parameter_changes(const std::vector<std::shared_ptr<WsSession>>& sessions) {
  const Graph& g = runtime_.graph();
  for (const ParameterChange& c : changes_) {
    const int node = g.find_node(c.node);
    const ParamSpec* spec = node >= 0 ? g.nodes[node].spec.find_param(c.param) : nullptr;
    if (!spec) continue;
    const std::string full = protocol::parameter_name(c.node, c.param);
    std::optional<json> message;
    for (const auto& s : sessions) {
      if (!s->parameter_subscribed(full)) continue;
      if (!message) message = protocol::parameter_values(json::array({protocol::parameter_entry(full, *spec, c.new_value)}), std::nullopt);
      s->send_json(*message);
    }
  }
}

/// Once a second: tells each client what it lost (parameter changes are pushed as they
/// come, by the drain).
void Hub::start_timer() {
  timer_.expires_after(std::chrono::seconds(1));
  timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (ec || self->stopping_.load()) return;
    for (const auto& s : self->sessions()) s->report_drops();
    self->start_timer();
  });
}

/// One HTTP connection: serves the routes, or hands a WebSocket upgrade to a WsSession.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<Hub> hub) : stream_(std::move(socket)), hub_(std::move(hub)) {}

  void start() { do_read(); }

  /// True once the connection has been answered for the last time (it only drains, for at
  /// most 2 s): it no longer counts against max_connections.
  bool closing() const { return closing_.load(std::memory_order_relaxed); }

  /// Answers 503 and closes, without waiting for anything: the 130-byte answer fits the new
  /// socket's empty send buffer, so the non-blocking write is whole. What the client already
  /// sent is read first (closing with unread data would reset the connection and could lose
  /// the answer); a request arriving later may still see a reset.
  void refuse_at_once() {
    static constexpr std::string_view kAnswer =
        "HTTP/1.1 503 Service Unavailable\r\nServer: tipcast\r\nContent-Type: text/plain\r\n"
        "Content-Length: 26\r\nConnection: close\r\n\r\ntoo many open connections\n";
    beast::error_code ec;
    auto& socket = stream_.socket();
    socket.non_blocking(true, ec);
    net::write(socket, net::buffer(kAnswer.data(), kAnswer.size()), ec);
    socket.read_some(net::buffer(discard_), ec);
    socket.shutdown(tcp::socket::shutdown_both, ec);
    socket.close(ec);
  }

  /// Any thread: closes the connection at once (server shutdown).
  void abort() {
    net::post(stream_.get_executor(), [self = shared_from_this()] {
      beast::error_code ec;
      self->stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
      self->stream_.socket().close(ec);
    });
  }

 private:
  void do_read() {
    parser_.emplace();
    http_routes::limit(*parser_, hub_->options().max_message_bytes);
    // One deadline for the whole request, not per read: a client trickling a byte at a time
    // (slowloris) is cut off as surely as a silent one.
    stream_.expires_after(std::chrono::milliseconds(static_cast<std::int64_t>(hub_->options().request_timeout_s * 1000)));
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    switch (http_routes::read_outcome(ec)) {
      case http_routes::ReadOutcome::request: break;
      case http_routes::ReadOutcome::close: return close();
      case http_routes::ReadOutcome::too_large:
        return reply_and_close(http::status::payload_too_large, "request too large\n");
      case http_routes::ReadOutcome::malformed: return reply_and_close(http::status::bad_request, "malformed request\n");
    }
    hub_->http_requests_.fetch_add(1, std::memory_order_relaxed);
    request_ = parser_->release();
    const http_routes::Route route = http_routes::route(request_);
    switch (route.kind) {
      case http_routes::Route::Kind::websocket_wrong_path:
        hub_->clients_refused_.fetch_add(1);
        return reply_and_close(http::status::not_found, "WebSocket endpoint is /\n");
      case http_routes::Route::Kind::websocket_no_subprotocol:
        hub_->clients_refused_.fetch_add(1);
        return reply_and_close(http::status::bad_request,
                               std::string("WebSocket clients must ask for subprotocol ") + kSubprotocol + "\n");
      case http_routes::Route::Kind::websocket: return upgrade(route.token);
      default: return respond(route);
    }
  }

  void upgrade(const std::optional<std::string>& token) {
    if (hub_->session_count() >= hub_->options().max_clients) {
      hub_->clients_refused_.fetch_add(1);
      return reply_and_close(http::status::service_unavailable, "too many clients\n");
    }
    const std::string& expected = hub_->options().token;
    const bool can_write = !expected.empty() && token && same_secret(*token, expected);
    const bool bad_token = token && !token->empty() && !can_write;
    stream_.expires_never();
    auto ws = std::make_shared<WsSession>(stream_.release_socket(), hub_, can_write, bad_token);
    if (!hub_->add_session(ws)) {
      hub_->clients_refused_.fetch_add(1);
      return;  // lost a race for the last slot: the socket closes with the session
    }
    ws->start(std::move(request_));
  }

  void respond(const http_routes::Route& route) {
    auto res = std::make_shared<http::response<http::string_body>>();
    res->version(request_.version());
    res->keep_alive(request_.keep_alive());
    res->set(http::field::server, "tipcast");
    res->set(http::field::cache_control, "no-store");
    const bool head = request_.method() == http::verb::head;
    using Kind = http_routes::Route::Kind;
    if (route.kind == Kind::method_not_allowed) {
      res->result(http::status::method_not_allowed);
      res->set(http::field::allow, "GET, HEAD");
      res->set(http::field::content_type, "text/plain");
      res->body() = "only GET and HEAD\n";
    } else if (route.kind == Kind::healthz) {
      res->set(http::field::content_type, "text/plain");
      res->body() = "ok\n";
    } else if (route.kind == Kind::graph) {
      res->set(http::field::content_type, "application/json");
      res->body() = protocol::graph_json(hub_->runtime(), hub_->stats(), hub_->session_id()).dump();
    } else if (route.kind == Kind::history) {
      // A 30 s history is about a megabyte of JSON (100-200 ms here): built on the worker
      // thread, so that the network threads keep every client's writes going meanwhile.
      hub_->off_network([self = shared_from_this(), route, res, head]() mutable {
        auto [status, body] = self->hub_->history_response(route);
        net::post(self->stream_.get_executor(), [self, res, head, status, body = std::move(body)]() mutable {
          res->result(status);
          res->set(http::field::content_type, status == http::status::ok ? "application/json" : "text/plain");
          res->body() = std::move(body);
          self->send(res, head);
        });
      });
      return;
    } else if (route.kind == Kind::bad_request) {
      res->result(http::status::bad_request);
      res->set(http::field::content_type, "text/plain");
      res->body() = route.error + "\n";
    } else if (route.kind == Kind::asset) {
      res->set(http::field::content_type, bsv(route.asset->content_type));
      res->body() = std::string(route.asset->body);
    } else {
      res->result(http::status::not_found);
      res->set(http::field::content_type, "text/plain");
      res->body() = "not found\n";
    }
    send(res, head);
  }

  void send(const std::shared_ptr<http::response<http::string_body>>& res, bool head) {
    res->prepare_payload();
    if (head) res->body().clear();
    const bool keep = res->keep_alive();
    http::async_write(stream_, *res, [self = shared_from_this(), res, keep](beast::error_code ec, std::size_t) {
      if (ec || !keep) return self->close();
      self->do_read();
    });
  }

  void reply_and_close(http::status status, std::string text) {
    closing_.store(true, std::memory_order_relaxed);
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "tipcast");
    res->set(http::field::content_type, "text/plain");
    res->keep_alive(false);
    res->body() = std::move(text);
    res->prepare_payload();
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
      self->close();
      self->drain_and_drop();
    });
  }

  /// After refusing a request, reads and discards what the client still sends (for at most
  /// 2 s and 1 MiB), so closing does not reset the connection before it read the answer.
  void drain_and_drop() {
    stream_.expires_after(std::chrono::seconds(2));
    stream_.async_read_some(net::buffer(discard_), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->discarded_ += n;
      if (!ec && self->discarded_ < (1u << 20)) self->drain_and_drop();
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  std::shared_ptr<Hub> hub_;
  beast::flat_buffer buffer_{http_routes::kHeaderLimit};
  std::optional<http::request_parser<http::string_body>> parser_;
  http::request<http::string_body> request_;
  std::array<char, 4096> discard_{};
  std::size_t discarded_ = 0;
  std::atomic<bool> closing_{false};
};

class MonitorServerImpl final : public MonitorServer {
 public:
  MonitorServerImpl(Runtime& runtime, const ServerOptions& options)
      : acceptor_(ioc_), work_(net::make_work_guard(ioc_)) {
    const tcp::endpoint ep = parse_listen(options.listen);
    beast::error_code ec;
    acceptor_.open(ep.protocol(), ec);
    if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(ep, ec);
    if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
    if (ec) throw std::runtime_error("cannot listen on " + options.listen + ": " + ec.message());
    address_ = endpoint_text(acceptor_.local_endpoint());
    hub_ = std::make_shared<Hub>(runtime, options, ioc_);
    auto link = hub_->link();
    runtime.add_observer([link](int topic, const Topic&, const Message& msg) { link->offer(topic, msg); });
    runtime.add_parameter_observer([link](const ParameterChange& change) { link->offer_change(change); });
    hub_->start_timer();
    do_accept();
    const int n = std::max(1, options.threads);
    try {
      hub_->start_worker();
    } catch (const std::system_error& e) {
      shut_down();
      throw std::runtime_error(std::string("monitor: cannot start the worker thread: ") + e.what());
    }
    for (int i = 0; i < n; ++i) {
      try {
        start_network_thread();
      } catch (const std::system_error& e) {
        // Out of threads (the process's or the machine's limit): the ones started are
        // joinable, and leaving the constructor with them would std::terminate.
        shut_down();
        throw std::runtime_error("monitor: cannot start network thread " + std::to_string(i + 1) + " of " +
                                 std::to_string(n) + ": " + e.what());
      }
    }
  }

  ~MonitorServerImpl() override { shut_down(); }

  std::string address() const override { return address_; }
  ServerStats stats() const override { return hub_->stats(); }

 private:
  void start_network_thread() {
    threads_.emplace_back([this] {
      block_signals();
      ioc_.run();
    });
  }

  void shut_down() {
    hub_->stop();
    net::post(acceptor_.get_executor(), [this] {
      beast::error_code ec;
      acceptor_.close(ec);
      accept_timer_.cancel();
    });
    for (const auto& s : hub_->sessions()) s->abort();
    {
      std::lock_guard lock(http_mutex_);
      for (const auto& w : http_sessions_) {
        if (auto p = w.lock()) p->abort();
      }
    }
    work_.reset();
    for (auto& t : threads_) t.join();
    threads_.clear();
  }

  void do_accept() {
    acceptor_.async_accept(net::make_strand(ioc_), [this](beast::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
      if (ec) {
        // Out of file descriptors (EMFILE, ENFILE) or buffers: the pending connection stays
        // in the backlog and accepting again at once fails again, which would spin a network
        // thread at 100 % and starve the pipeline. Wait a little and try again.
        const auto now = Clock::now();
        if (now - last_accept_warning_ > std::chrono::seconds(5)) {
          last_accept_warning_ = now;
          spdlog::warn("monitor: cannot accept a connection ({}); retrying in 100 ms", ec.message());
        }
        hub_->accept_errors_.fetch_add(1, std::memory_order_relaxed);
        accept_timer_.expires_after(std::chrono::milliseconds(100));
        accept_timer_.async_wait([this](beast::error_code wait_ec) {
          if (!wait_ec && acceptor_.is_open()) do_accept();
        });
        return;
      }
      {
        socket.set_option(tcp::no_delay(true), ec);
        auto session = std::make_shared<HttpSession>(std::move(socket), hub_);
        bool room = false;
        {
          std::lock_guard lock(http_mutex_);
          std::erase_if(http_sessions_, [](const auto& w) { return w.expired(); });
          const auto open = std::count_if(http_sessions_.begin(), http_sessions_.end(), [](const auto& w) {
            const auto p = w.lock();
            return p && !p->closing();
          });
          room = static_cast<std::size_t>(open) < hub_->options().max_connections;
          if (room) http_sessions_.push_back(session);
        }
        // Idle or half-sent connections each hold a descriptor until request_timeout: past
        // max_connections, a new one is answered 503 and closed at once (WebSocket clients
        // have their own limit, max_clients).
        if (room) {
          session->start();
        } else {
          hub_->connections_refused_.fetch_add(1, std::memory_order_relaxed);
          session->refuse_at_once();
        }
      }
      do_accept();
    });
  }

  net::io_context ioc_;
  tcp::acceptor acceptor_;
  net::steady_timer accept_timer_{ioc_};  // the accept loop's back-off (on the acceptor's side)
  Clock::time_point last_accept_warning_{};
  std::mutex http_mutex_;
  std::vector<std::weak_ptr<HttpSession>> http_sessions_;
  net::executor_work_guard<net::io_context::executor_type> work_;
  std::shared_ptr<Hub> hub_;
  std::string address_;
  std::vector<std::thread> threads_;
};

}  // namespace

void apply_server_block(const YAML::Node& block, ServerOptions& o) {
  if (!block || block.IsNull()) return;
  if (!block.IsMap()) throw std::runtime_error("server: expected a map");
  std::vector<std::string> known;  // every key get() reads: the others are refused below
  auto get = [&](const char* key, auto& out) {
    known.emplace_back(key);
    if (!block[key]) return;
    try {
      out = block[key].as<std::decay_t<decltype(out)>>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(std::string("server.") + key + ": bad value");
    }
  };
  get("listen", o.listen);
  get("max_clients", o.max_clients);
  get("max_connections", o.max_connections);
  get("max_message_bytes", o.max_message_bytes);
  get("idle_timeout", o.idle_timeout_s);
  get("request_timeout", o.request_timeout_s);
  get("threads", o.threads);
  get("message_backlog", o.message_backlog);
  get("send_buffer_limit", o.send_buffer_limit);
  get("coalesce", o.coalesce);
  get("history", o.history_s);
  get("history_bucket", o.history_bucket_s);
  get("image_rate", o.image_rate);
  for (const auto& entry : block) {
    const auto key = entry.first.as<std::string>("");
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    if (key == "queue_size") {
      throw std::runtime_error("server.queue_size: replaced by message_backlog (messages per client) and "
                               "send_buffer_limit (bytes per client)");
    }
    throw std::runtime_error("server: unknown key '" + key + "'" + did_you_mean(key, known));
  }
  if (o.max_clients < 1) throw std::runtime_error("server.max_clients: must be at least 1");
  if (o.max_connections < 1) throw std::runtime_error("server.max_connections: must be at least 1");
  if (o.max_message_bytes < 1024) throw std::runtime_error("server.max_message_bytes: must be at least 1024");
  if (!(o.idle_timeout_s >= 1.0)) throw std::runtime_error("server.idle_timeout: must be at least 1 s");
  if (!(o.request_timeout_s >= 0.1)) throw std::runtime_error("server.request_timeout: must be at least 0.1 s");
  if (o.message_backlog < 1) throw std::runtime_error("server.message_backlog: must be at least 1");
  if (o.send_buffer_limit < 65536) throw std::runtime_error("server.send_buffer_limit: must be at least 65536 bytes");
  if (!(o.history_s >= 0.0 && o.history_s <= 3600.0)) throw std::runtime_error("server.history: must be 0 to 3600 s");
  if (!(o.history_bucket_s >= 1e-4 && o.history_bucket_s <= 10.0))
    throw std::runtime_error("server.history_bucket: must be 0.0001 to 10 s");
  if (o.history_s > 0 && !(o.history_bucket_s <= o.history_s && o.history_s / o.history_bucket_s <= History::kMaxBuckets)) {
    throw std::runtime_error(fmt::format("server.history_bucket: must be at most server.history and give at most {} "
                                         "buckets ({} s / {} s)",
                                         History::kMaxBuckets, o.history_s, o.history_bucket_s));
  }
  if (!(o.image_rate > 0.0 && o.image_rate <= 1000.0)) throw std::runtime_error("server.image_rate: must be above 0 and at most 1000 per s");
  if (o.threads < 1 || o.threads > 16) throw std::runtime_error("server.threads: must be 1 to 16");
}

bool monitor_available() { return true; }

std::unique_ptr<MonitorServer> start_monitor(Runtime& runtime, const ServerOptions& options) {
  return std::make_unique<MonitorServerImpl>(runtime, options);
}

}  // namespace tipcast::server
