// A Foxglove WebSocket protocol server (subprotocol "foxglove.websocket.v1",
// https://github.com/foxglove/ws-protocol): Foxglove or Lichtblick connect to it, receive the
// server's channels (advertise), subscribe to some, and receive their messages as binary
// frames (opcode 0x01, the subscription id, a nanosecond stamp, the payload) and the run's
// time (opcode 0x02, capability "time").
//
// The server runs on its own I/O thread; publish() and broadcastTime() never block the
// caller. A client that falls behind (its queued bytes past client_buffer_bytes) has messages
// dropped, counted per channel, and the run never waits for it; the work waiting for the I/O
// thread is bounded too (pending_bytes). Client input is bounded (client_message_bytes per
// message, max_subscriptions): a client that sends what is not the protocol (not JSON, not an
// operation, binary frames, too large a message) gets a status message of level error and is
// disconnected; an operation the server does not offer (parameters, services, client
// publishing) gets a warning.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace voxplore::viz {

struct FoxgloveServerOptions {
  std::string name = "voxplore";
  std::string bind_address = "127.0.0.1";  ///< an IPv4 or IPv6 address
  std::uint16_t port = 8765;               ///< 0: an ephemeral port (port() tells)
  std::size_t max_clients = 16;            ///< [1, 1024]
  std::size_t client_message_bytes = 64 * 1024;       ///< [1 KiB, 16 MiB]
  std::size_t max_subscriptions = 1024;               ///< per client, [1, 65536]
  std::size_t client_buffer_bytes = 8u << 20;         ///< per client, [64 KiB, 1 GiB]
  std::size_t pending_bytes = 64u << 20;              ///< waiting for the I/O thread, [64 KiB, 4 GiB]
  /// Throws InvalidArgument naming the field, its value and the range.
  void validate() const;
};

struct FoxgloveChannel {
  std::string topic;
  std::string encoding = "json";
  std::string schema_name;
  std::string schema;
  std::string schema_encoding = "jsonschema";
};

struct FoxgloveChannelStats {
  std::string topic;
  std::uint64_t published = 0;      ///< publish() calls
  std::uint64_t sent = 0;           ///< messages queued to a client (one per subscriber)
  std::uint64_t sent_bytes = 0;     ///< their payload bytes
  std::uint64_t dropped = 0;        ///< messages not sent to a subscriber that fell behind
};

struct FoxgloveServerStats {
  std::uint64_t clients_accepted = 0;
  std::uint64_t clients_refused = 0;       ///< past max_clients, or without the subprotocol
  std::uint64_t clients_disconnected_for_input = 0;
  std::uint64_t time_messages = 0;
  std::size_t clients_now = 0;
  double io_thread_cpu_s = 0.0;  ///< CPU time of the server's I/O thread so far
  std::vector<FoxgloveChannelStats> channels;  ///< by channel id
};

/// A port given as text: a whole number in [0, 65535]; InvalidArgument naming `what` else.
std::uint16_t parsePort(const std::string& text, const std::string& what);

class FoxgloveServer {
 public:
  /// Validates the options and listens. Throws InvalidArgument for bad options, Error naming
  /// the address and the port when it cannot listen there (a port in use, an address that is
  /// not this machine's).
  explicit FoxgloveServer(const FoxgloveServerOptions& options);
  /// Closes every connection and joins the I/O thread.
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  /// The port listened on (the ephemeral one for port 0).
  std::uint16_t port() const;
  /// A channel (ids from 1), advertised to the connected clients and to every later one.
  /// Thread-safe.
  std::uint32_t addChannel(const FoxgloveChannel& channel);
  /// Sends `payload` stamped `t_ns` to every subscriber of `channel`; never blocks; copies
  /// what it sends. A channel nobody subscribes to costs a lock and a lookup. Unknown
  /// channels are ignored (and not counted). Thread-safe.
  void publish(std::uint32_t channel, std::uint64_t t_ns, std::string_view payload);
  /// The "time" message to every client. Thread-safe.
  void broadcastTime(std::uint64_t t_ns);
  /// True when someone subscribes to `channel` (so that its message need not be built).
  bool hasSubscribers(std::uint32_t channel) const;
  /// Subscriptions now, over every channel and client.
  std::size_t subscriptions() const;
  /// How many subscriptions to `channel` were ever made: a publisher of incremental state
  /// (changed map blocks) sends its whole state again when this grows.
  std::uint64_t subscriptionsMade(std::uint32_t channel) const;
  FoxgloveServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace voxplore::viz
