#include "voxplore/viz/foxglove_server.hpp"

// websocketpp on standalone asio (Debian's libwebsocketpp-dev and libasio-dev), private to
// this file.
#define ASIO_STANDALONE
#define _WEBSOCKETPP_CPP11_STL_
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <pthread.h>
#include <set>
#include <thread>
#include <time.h>

#include "voxplore/core/error.hpp"

namespace voxplore::viz {

namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;
using Json = nlohmann::json;
constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::uint8_t kOpMessageData = 0x01, kOpTime = 0x02;
constexpr int kStatusInfo = 0, kStatusWarning = 1, kStatusError = 2;

void putLe(std::string& o, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) o.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

void checkRange(const char* field, std::size_t v, std::size_t lo, std::size_t hi) {
  if (v < lo || v > hi)
    throw InvalidArgument("foxglove server: " + std::string(field) + " " + std::to_string(v) + " outside [" + std::to_string(lo) +
                          ", " + std::to_string(hi) + "]");
}

}  // namespace

std::uint16_t parsePort(const std::string& text, const std::string& what) {
  std::uint32_t v = 0;
  if (text.empty() || text.size() > 5) throw InvalidArgument(what + ": '" + text + "' is not a port in [0, 65535]");
  for (const char c : text) {
    if (c < '0' || c > '9') throw InvalidArgument(what + ": '" + text + "' is not a port in [0, 65535]");
    v = v * 10 + static_cast<std::uint32_t>(c - '0');
  }
  if (v > 65535) throw InvalidArgument(what + ": '" + text + "' is not a port in [0, 65535]");
  return static_cast<std::uint16_t>(v);
}

void FoxgloveServerOptions::validate() const {
  checkRange("max_clients", max_clients, 1, 1024);
  checkRange("client_message_bytes", client_message_bytes, 1024, std::size_t{16} << 20);
  checkRange("max_subscriptions", max_subscriptions, 1, 65536);
  checkRange("client_buffer_bytes", client_buffer_bytes, std::size_t{64} << 10, std::size_t{1} << 30);
  checkRange("pending_bytes", pending_bytes, std::size_t{64} << 10, std::size_t{4} << 30);
  if (name.empty()) throw InvalidArgument("foxglove server: name is empty");
}

struct FoxgloveServer::Impl {
  struct Channel {
    FoxgloveChannel spec;
    std::size_t subscribers = 0;
    std::uint64_t subscriptions_made = 0;
    FoxgloveChannelStats stats;
  };
  struct Client {
    std::map<std::uint32_t, std::uint32_t> subscriptions;  // subscription id → channel id
    bool closing = false;
  };

  FoxgloveServerOptions options;
  WsServer ws;
  std::thread io_thread;
  std::atomic<bool> io_done{false};
  std::uint16_t port = 0;
  std::string session_id;

  mutable std::mutex mutex;  // channels and the counters
  std::vector<Channel> channels;  // index = id - 1
  FoxgloveServerStats counters;
  std::atomic<std::size_t> pending{0};

  // The I/O thread's own.
  std::map<Hdl, Client, std::owner_less<Hdl>> clients;

  explicit Impl(const FoxgloveServerOptions& o) : options(o) {
    ws.clear_access_channels(websocketpp::log::alevel::all);
    ws.clear_error_channels(websocketpp::log::elevel::all);
    std::error_code ec;
    ws.init_asio(ec);
    if (ec) throw Error("foxglove server: cannot start its I/O: " + ec.message());
    ws.set_reuse_addr(true);
    ws.set_max_message_size(options.client_message_bytes);
    ws.set_listen_backlog(16);
    ws.set_validate_handler([this](Hdl h) { return validate(h); });
    ws.set_open_handler([this](Hdl h) { onOpen(h); });
    ws.set_close_handler([this](Hdl h) { onClose(h); });
    ws.set_fail_handler([this](Hdl h) { onClose(h); });
    ws.set_message_handler([this](Hdl h, WsServer::message_ptr m) { onMessage(h, m); });

    asio::error_code aec;
    const asio::ip::address address = asio::ip::make_address(options.bind_address, aec);
    if (aec) throw InvalidArgument("foxglove server: bind address '" + options.bind_address + "' is not an IP address");
    const std::string where = options.bind_address + ":" + std::to_string(options.port);
    ws.listen(asio::ip::tcp::endpoint(address, options.port), ec);
    if (ec) throw Error("foxglove server: cannot listen on " + where + ": " + ec.message());
    const auto ep = ws.get_local_endpoint(aec);
    if (aec) throw Error("foxglove server: cannot read the port listened on at " + where + ": " + aec.message());
    port = ep.port();
    ws.start_accept(ec);
    if (ec) throw Error("foxglove server: cannot accept on " + where + ": " + ec.message());
    session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
    io_thread = std::thread([this] {
      try {
        ws.run();
      } catch (const std::exception&) {
        // A failure of the I/O loop ends the server's service, never the run.
      }
      io_done = true;
    });
  }

  ~Impl() {
    asio::post(ws.get_io_service(), [this] {
      std::error_code ec;
      ws.stop_listening(ec);
      for (auto& [h, c] : clients) {
        c.closing = true;
        ws.close(h, websocketpp::close::status::going_away, "server shutting down", ec);
      }
    });
    // The clients' close handshakes, then whatever is left is cut.
    for (int i = 0; i < 30 && !io_done; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!io_done) ws.stop();
    if (io_thread.joinable()) io_thread.join();
  }

  // --- the I/O thread -------------------------------------------------------------------

  bool validate(Hdl h) {
    std::error_code ec;
    WsServer::connection_ptr con = ws.get_con_from_hdl(h, ec);
    if (ec) return false;
    std::lock_guard<std::mutex> lock(mutex);
    if (clients.size() >= options.max_clients) {
      ++counters.clients_refused;
      con->set_status(websocketpp::http::status_code::service_unavailable);
      return false;
    }
    for (const std::string& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol, ec);
        return !ec;
      }
    }
    ++counters.clients_refused;
    con->set_status(websocketpp::http::status_code::bad_request);
    return false;
  }

  void sendText(Hdl h, const std::string& text) {
    std::error_code ec;
    ws.send(h, text, websocketpp::frame::opcode::text, ec);
  }

  void status(Hdl h, int level, const std::string& message) {
    sendText(h, Json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
  }

  /// A status of level error, then the connection closed.
  void disconnect(Hdl h, const std::string& why) {
    auto it = clients.find(h);
    if (it == clients.end() || it->second.closing) return;
    it->second.closing = true;
    status(h, kStatusError, why);
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.clients_disconnected_for_input;
    }
    std::error_code ec;
    ws.close(h, websocketpp::close::status::policy_violation, why.substr(0, 120), ec);
  }

  static Json channelJson(std::uint32_t id, const FoxgloveChannel& c) {
    return Json{{"id", id}, {"topic", c.topic}, {"encoding", c.encoding}, {"schemaName", c.schema_name},
                {"schema", c.schema}, {"schemaEncoding", c.schema_encoding}};
  }

  void onOpen(Hdl h) {
    clients.emplace(h, Client{});
    Json list = Json::array();
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.clients_accepted;
      ++counters.clients_now;
      for (std::size_t i = 0; i < channels.size(); ++i) list.push_back(channelJson(static_cast<std::uint32_t>(i + 1), channels[i].spec));
    }
    sendText(h, Json{{"op", "serverInfo"},
                     {"name", options.name},
                     {"capabilities", Json::array({"time"})},
                     {"supportedEncodings", Json::array()},
                     {"metadata", Json::object()},
                     {"sessionId", session_id}}
                    .dump());
    if (!list.empty()) sendText(h, Json{{"op", "advertise"}, {"channels", list}}.dump());
  }

  void onClose(Hdl h) {
    auto it = clients.find(h);
    if (it == clients.end()) return;
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& [sub, ch] : it->second.subscriptions) --channels[ch - 1].subscribers;
      --counters.clients_now;
    }
    clients.erase(it);
  }

  static bool isId(const Json& v) { return v.is_number_unsigned() && v.get<std::uint64_t>() <= 0xFFFFFFFFu; }

  void onMessage(Hdl h, const WsServer::message_ptr& m) {
    auto it = clients.find(h);
    if (it == clients.end() || it->second.closing) return;
    Client& client = it->second;
    if (m->get_opcode() != websocketpp::frame::opcode::text) {
      disconnect(h, "binary messages (client publishing, service calls) are not offered by this server");
      return;
    }
    const Json j = Json::parse(m->get_payload(), nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      disconnect(h, "a message that is not a JSON object");
      return;
    }
    const auto op = j.find("op");
    if (op == j.end() || !op->is_string()) {
      disconnect(h, "a JSON message without an \"op\" string");
      return;
    }
    const std::string name = op->get<std::string>();
    if (name == "subscribe") {
      const auto subs = j.find("subscriptions");
      if (subs == j.end() || !subs->is_array()) {
        disconnect(h, "subscribe: \"subscriptions\" is not an array");
        return;
      }
      for (const Json& s : *subs) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !isId(s["id"]) || !isId(s["channelId"])) {
          disconnect(h, "subscribe: a subscription is not {\"id\": uint32, \"channelId\": uint32}");
          return;
        }
        const auto sub = s["id"].get<std::uint32_t>();
        const auto ch = s["channelId"].get<std::uint32_t>();
        if (client.subscriptions.count(sub)) {
          status(h, kStatusWarning, "subscribe: subscription " + std::to_string(sub) + " exists; ignored");
          continue;
        }
        if (client.subscriptions.size() >= options.max_subscriptions) {
          status(h, kStatusWarning, "subscribe: more than " + std::to_string(options.max_subscriptions) + " subscriptions; ignored");
          continue;
        }
        std::lock_guard<std::mutex> lock(mutex);
        if (ch == 0 || ch > channels.size()) {
          status(h, kStatusWarning, "subscribe: no channel " + std::to_string(ch));
          continue;
        }
        client.subscriptions[sub] = ch;
        ++channels[ch - 1].subscribers;
        ++channels[ch - 1].subscriptions_made;
      }
    } else if (name == "unsubscribe") {
      const auto ids = j.find("subscriptionIds");
      if (ids == j.end() || !ids->is_array()) {
        disconnect(h, "unsubscribe: \"subscriptionIds\" is not an array");
        return;
      }
      for (const Json& v : *ids) {
        if (!isId(v)) {
          disconnect(h, "unsubscribe: a subscription id is not a uint32");
          return;
        }
        const auto found = client.subscriptions.find(v.get<std::uint32_t>());
        if (found == client.subscriptions.end()) continue;  // already gone: nothing to do
        std::lock_guard<std::mutex> lock(mutex);
        --channels[found->second - 1].subscribers;
        client.subscriptions.erase(found);
      }
    } else {
      static const std::set<std::string> kKnown = {"advertise", "unadvertise", "getParameters", "setParameters",
                                                   "subscribeParameterUpdates", "unsubscribeParameterUpdates",
                                                   "subscribeConnectionGraph", "unsubscribeConnectionGraph", "fetchAsset"};
      status(h, kStatusWarning,
             (kKnown.count(name) ? "\"" + name + "\" is not offered by this server" : "unknown operation \"" + name + "\"") +
                 "; ignored");
    }
  }

  /// Queues a binary frame to every client `wants`, unless it has fallen behind.
  template <typename Wants, typename Count>
  void deliver(const std::string& frame, Wants wants, Count count) {
    for (auto& [h, c] : clients) {
      if (c.closing) continue;
      const std::uint32_t sub = wants(c);
      if (sub == 0xFFFFFFFFu) continue;
      std::error_code ec;
      WsServer::connection_ptr con = ws.get_con_from_hdl(h, ec);
      if (ec) continue;
      if (con->get_buffered_amount() + frame.size() > options.client_buffer_bytes) {
        count(false);
        continue;
      }
      std::string f = frame;
      if (sub != 0xFFFFFFFEu) {
        for (int i = 0; i < 4; ++i) f[1 + i] = static_cast<char>((sub >> (8 * i)) & 0xFF);
      }
      con->send(f.data(), f.size(), websocketpp::frame::opcode::binary);
      count(true);
    }
  }

  void post(std::size_t bytes, std::function<void()> work) {
    pending += bytes;
    asio::post(ws.get_io_service(), [this, bytes, work = std::move(work)] {
      pending -= bytes;
      work();
    });
  }
};

FoxgloveServer::FoxgloveServer(const FoxgloveServerOptions& options) {
  options.validate();
  impl_ = std::make_unique<Impl>(options);
}

FoxgloveServer::~FoxgloveServer() = default;

std::uint16_t FoxgloveServer::port() const { return impl_->port; }

std::uint32_t FoxgloveServer::addChannel(const FoxgloveChannel& channel) {
  if (channel.topic.empty()) throw InvalidArgument("foxglove server: a channel without a topic");
  std::uint32_t id = 0;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->channels.size() >= 65535) throw Error("foxglove server: more than 65535 channels");
    Impl::Channel c;
    c.spec = channel;
    c.stats.topic = channel.topic;
    impl_->channels.push_back(std::move(c));
    id = static_cast<std::uint32_t>(impl_->channels.size());
  }
  Impl* impl = impl_.get();
  const std::string advertise = Json{{"op", "advertise"}, {"channels", Json::array({Impl::channelJson(id, channel)})}}.dump();
  impl->post(advertise.size(), [impl, advertise] {
    for (auto& [h, c] : impl->clients)
      if (!c.closing) impl->sendText(h, advertise);
  });
  return id;
}

bool FoxgloveServer::hasSubscribers(std::uint32_t channel) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return channel >= 1 && channel <= impl_->channels.size() && impl_->channels[channel - 1].subscribers > 0;
}

std::size_t FoxgloveServer::subscriptions() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::size_t n = 0;
  for (const Impl::Channel& c : impl_->channels) n += c.subscribers;
  return n;
}

std::uint64_t FoxgloveServer::subscriptionsMade(std::uint32_t channel) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return channel >= 1 && channel <= impl_->channels.size() ? impl_->channels[channel - 1].subscriptions_made : 0;
}

void FoxgloveServer::publish(std::uint32_t channel, std::uint64_t t_ns, std::string_view payload) {
  Impl* impl = impl_.get();
  {
    std::lock_guard<std::mutex> lock(impl->mutex);
    if (channel == 0 || channel > impl->channels.size()) return;
    Impl::Channel& c = impl->channels[channel - 1];
    ++c.stats.published;
    if (c.subscribers == 0) return;
    if (impl->pending + payload.size() + 13 > impl->options.pending_bytes) {
      c.stats.dropped += c.subscribers;
      return;
    }
  }
  // Message data: opcode, subscription id (per client, filled in), stamp, payload.
  auto frame = std::make_shared<std::string>();
  frame->reserve(13 + payload.size());
  putLe(*frame, kOpMessageData, 1);
  putLe(*frame, 0, 4);
  putLe(*frame, t_ns, 8);
  frame->append(payload.data(), payload.size());
  const std::size_t payload_bytes = payload.size();
  impl->post(frame->size(), [impl, channel, frame, payload_bytes] {
    std::uint64_t sent = 0, dropped = 0;
    impl->deliver(
        *frame,
        [channel](const Impl::Client& c) {
          for (const auto& [sub, ch] : c.subscriptions)
            if (ch == channel) return sub;
          return 0xFFFFFFFFu;
        },
        [&](bool ok) { ++(ok ? sent : dropped); });
    std::lock_guard<std::mutex> lock(impl->mutex);
    FoxgloveChannelStats& s = impl->channels[channel - 1].stats;
    s.sent += sent;
    s.sent_bytes += sent * payload_bytes;
    s.dropped += dropped;
  });
}

void FoxgloveServer::broadcastTime(std::uint64_t t_ns) {
  Impl* impl = impl_.get();
  if (impl->pending + 9 > impl->options.pending_bytes) return;
  std::string frame;
  putLe(frame, kOpTime, 1);
  putLe(frame, t_ns, 8);
  impl->post(frame.size(), [impl, frame] {
    std::uint64_t sent = 0;
    impl->deliver(frame, [](const Impl::Client&) { return 0xFFFFFFFEu; }, [&](bool ok) { sent += ok; });
    std::lock_guard<std::mutex> lock(impl->mutex);
    impl->counters.time_messages += sent;
  });
}

FoxgloveServerStats FoxgloveServer::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  FoxgloveServerStats s = impl_->counters;
  clockid_t cid;
  timespec ts{};
  if (!impl_->io_done && pthread_getcpuclockid(impl_->io_thread.native_handle(), &cid) == 0 && clock_gettime(cid, &ts) == 0)
    s.io_thread_cpu_s = static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  for (const Impl::Channel& c : impl_->channels) s.channels.push_back(c.stats);
  return s;
}

}  // namespace voxplore::viz
