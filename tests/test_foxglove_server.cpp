// The Foxglove WebSocket server against the suites' client written from RFC 6455 and the
// protocol's description (ws_test_client.hpp) (handshake, masked frames, the protocol's JSON and binary opcodes):
// advertise, subscribe, message data with the subscription id and stamp, time, unsubscribe,
// bad input answered with a status and a disconnection, refused handshakes, a port in use,
// and a client that never reads costing dropped messages, never a blocked publisher.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "voxplore/core/error.hpp"
#include "voxplore/viz/foxglove_server.hpp"
#include "ws_test_client.hpp"

using namespace voxplore::viz;
using namespace voxplore::test;
using nlohmann::json;

namespace {

FoxgloveServerOptions ephemeral() {
  FoxgloveServerOptions o;
  o.port = 0;
  return o;
}

std::uint64_t le(const std::string& s, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= std::uint64_t(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

/// A connected client past serverInfo and the first advertise.
json handshake(WsClient& c, json* advertise = nullptr) {
  const std::string head = c.response();
  EXPECT_NE(head.find(" 101 "), std::string::npos) << head;
  EXPECT_NE(head.find("foxglove.websocket.v1"), std::string::npos) << head;
  const json info = c.readJson();
  if (advertise) *advertise = c.readJson();
  return info;
}

}  // namespace

TEST(FoxgloveServer, AdvertisesSendsSubscribedMessagesAndTime) {
  FoxgloveServer server(ephemeral());
  ASSERT_GT(server.port(), 0);
  const auto a = server.addChannel(FoxgloveChannel{"/a", "json", "voxplore.A", "{}", "jsonschema"});
  WsClient c(server.port());
  json adv;
  const json info = handshake(c, &adv);
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "voxplore");
  EXPECT_EQ(info["capabilities"], json::array({"time"}));
  EXPECT_TRUE(info["sessionId"].is_string());
  ASSERT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 1u);
  EXPECT_EQ(adv["channels"][0]["id"], a);
  EXPECT_EQ(adv["channels"][0]["topic"], "/a");
  EXPECT_EQ(adv["channels"][0]["encoding"], "json");
  EXPECT_EQ(adv["channels"][0]["schemaName"], "voxplore.A");
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "jsonschema");
  // A channel added later is advertised to the connected client.
  const auto b = server.addChannel(FoxgloveChannel{"/b", "json", "voxplore.B", "{}", "jsonschema"});
  const json adv_b = c.readJson();
  EXPECT_EQ(adv_b["channels"][0]["id"], b);
  EXPECT_EQ(adv_b["channels"][0]["topic"], "/b");

  c.sendJson({{"op", "subscribe"}, {"subscriptions", {{{"id", 42}, {"channelId", a}}}}});
  ASSERT_TRUE(eventually([&] { return server.hasSubscribers(a); }));
  EXPECT_FALSE(server.hasSubscribers(b));
  EXPECT_EQ(server.subscriptions(), 1u);
  EXPECT_EQ(server.subscriptionsMade(a), 1u);
  server.publish(b, 1, "not subscribed");
  server.publish(a, 123456789012ull, "hello");
  Frame f = c.read();
  ASSERT_EQ(f.opcode, 0x2);
  ASSERT_EQ(f.payload.size(), 13u + 5u);
  EXPECT_EQ(static_cast<unsigned char>(f.payload[0]), 0x01);
  EXPECT_EQ(le(f.payload, 1, 4), 42u);
  EXPECT_EQ(le(f.payload, 5, 8), 123456789012ull);
  EXPECT_EQ(f.payload.substr(13), "hello");
  server.broadcastTime(77);
  f = c.read();
  ASSERT_EQ(f.opcode, 0x2);
  ASSERT_EQ(f.payload.size(), 9u);
  EXPECT_EQ(static_cast<unsigned char>(f.payload[0]), 0x02);
  EXPECT_EQ(le(f.payload, 1, 8), 77u);
  const FoxgloveServerStats s = server.stats();
  ASSERT_EQ(s.channels.size(), 2u);
  EXPECT_EQ(s.channels[0].published, 1u);
  EXPECT_EQ(s.channels[0].sent, 1u);
  EXPECT_EQ(s.channels[0].sent_bytes, 5u);
  EXPECT_EQ(s.channels[1].published, 1u);
  EXPECT_EQ(s.channels[1].sent, 0u);
  EXPECT_EQ(s.clients_accepted, 1u);
  EXPECT_EQ(s.clients_now, 1u);
  EXPECT_EQ(s.time_messages, 1u);

  c.sendJson({{"op", "unsubscribe"}, {"subscriptionIds", {42, 999}}});
  ASSERT_TRUE(eventually([&] { return !server.hasSubscribers(a); }));
}

TEST(FoxgloveServer, WarnsOfWhatItDoesNotOfferAndStaysConnected) {
  FoxgloveServer server(ephemeral());
  const auto a = server.addChannel(FoxgloveChannel{"/a", "json", "voxplore.A", "{}", "jsonschema"});
  WsClient c(server.port());
  handshake(c);
  c.readJson();  // advertise
  c.sendJson({{"op", "getParameters"}, {"parameterNames", json::array()}});
  json st = c.readJson();
  EXPECT_EQ(st["op"], "status");
  EXPECT_EQ(st["level"], 1);
  EXPECT_NE(st["message"].get<std::string>().find("getParameters"), std::string::npos);
  c.sendJson({{"op", "somethingNew"}});
  st = c.readJson();
  EXPECT_EQ(st["level"], 1);
  c.sendJson({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", 99}}}}});
  st = c.readJson();
  EXPECT_EQ(st["level"], 1);
  EXPECT_NE(st["message"].get<std::string>().find("no channel 99"), std::string::npos);
  c.sendJson({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}});
  ASSERT_TRUE(eventually([&] { return server.hasSubscribers(a); }));
  EXPECT_EQ(server.stats().clients_disconnected_for_input, 0u);
}

TEST(FoxgloveServer, GarbageGetsAnErrorStatusAndTheConnectionClosed) {
  FoxgloveServer server(ephemeral());
  const std::vector<std::pair<int, std::string>> bad = {
      {0x1, "}{garbage"},
      {0x1, "[1, 2, 3]"},
      {0x1, R"({"no_op": 1})"},
      {0x1, R"({"op": "subscribe", "subscriptions": {"id": 1}})"},
      {0x1, R"({"op": "subscribe", "subscriptions": [{"id": -1, "channelId": 1}]})"},
      {0x1, R"({"op": "unsubscribe", "subscriptionIds": ["x"]})"},
      {0x2, std::string("\x01\x00\x00\x00", 4)},
  };
  std::uint64_t n = 0;
  for (const auto& [opcode, text] : bad) {
    WsClient c(server.port());
    handshake(c);
    c.send(opcode, text);
    const json st = c.readJson();
    EXPECT_EQ(st["op"], "status") << text;
    EXPECT_EQ(st["level"], 2) << text;
    const Frame close = c.read();
    EXPECT_EQ(close.opcode, 0x8) << text;
    ASSERT_GE(close.payload.size(), 2u);
    EXPECT_EQ((static_cast<unsigned char>(close.payload[0]) << 8) | static_cast<unsigned char>(close.payload[1]), 1008) << text;
    ++n;
    EXPECT_TRUE(eventually([&] { return server.stats().clients_disconnected_for_input == n; }));
  }
  EXPECT_TRUE(eventually([&] { return server.stats().clients_now == 0; }));
}

TEST(FoxgloveServer, AMessageTooLargeClosesTheConnection) {
  FoxgloveServerOptions o = ephemeral();
  o.client_message_bytes = 4096;
  FoxgloveServer server(o);
  WsClient c(server.port());
  handshake(c);
  c.send(0x1, std::string(10000, ' '));
  Frame f = c.read();
  if (f.opcode == 0x8) {
    ASSERT_GE(f.payload.size(), 2u);
    EXPECT_EQ((static_cast<unsigned char>(f.payload[0]) << 8) | static_cast<unsigned char>(f.payload[1]), 1009);
  } else {
    EXPECT_EQ(f.opcode, -2) << "closed without a close frame at least";
  }
}

TEST(FoxgloveServer, RefusesHandshakesWithoutTheSubprotocolOrPastItsClients) {
  FoxgloveServerOptions o = ephemeral();
  o.max_clients = 1;
  FoxgloveServer server(o);
  {
    WsClient c(server.port(), "");
    EXPECT_NE(c.response().find(" 400 "), std::string::npos);
  }
  WsClient first(server.port());
  handshake(first);
  WsClient second(server.port());
  EXPECT_NE(second.response().find(" 503 "), std::string::npos);
  EXPECT_EQ(server.stats().clients_refused, 2u);
}

TEST(FoxgloveServer, APortInUseAndBadSettingsAreNamed) {
  FoxgloveServer first(ephemeral());
  FoxgloveServerOptions o;
  o.port = first.port();
  try {
    FoxgloveServer second(o);
    FAIL() << "listened twice on one port";
  } catch (const voxplore::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(first.port())), std::string::npos)
        << e.what();
  }
  FoxgloveServerOptions bad = ephemeral();
  bad.bind_address = "not-an-address";
  EXPECT_THROW(FoxgloveServer{bad}, voxplore::InvalidArgument);
  bad = ephemeral();
  bad.max_clients = 0;
  EXPECT_THROW(FoxgloveServer{bad}, voxplore::InvalidArgument);
  bad = ephemeral();
  bad.client_buffer_bytes = 10;
  EXPECT_THROW(bad.validate(), voxplore::InvalidArgument);
  EXPECT_THROW(first.addChannel(FoxgloveChannel{}), voxplore::InvalidArgument);
}

TEST(FoxgloveServer, AClientThatNeverReadsCostsDroppedMessagesNotABlockedPublisher) {
  FoxgloveServerOptions o = ephemeral();
  o.client_buffer_bytes = 256 * 1024;
  FoxgloveServer server(o);
  const auto a = server.addChannel(FoxgloveChannel{"/big", "json", "voxplore.Big", "{}", "jsonschema"});
  WsClient stalled(server.port(), "foxglove.websocket.v1", 4096);
  handshake(stalled);
  stalled.readJson();  // advertise
  stalled.sendJson({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}});
  ASSERT_TRUE(eventually([&] { return server.hasSubscribers(a); }));
  // A reader beside it still gets what is published.
  WsClient reader(server.port());
  handshake(reader);
  reader.readJson();
  reader.sendJson({{"op", "subscribe"}, {"subscriptions", {{{"id", 5}, {"channelId", a}}}}});
  ASSERT_TRUE(eventually([&] { return server.subscriptionsMade(a) == 2; }));
  const std::string payload(32 * 1024, 'x');
  constexpr int kMessages = 2000;  // 64 MB to the stalled client
  for (int i = 0; i < kMessages; ++i) {
    server.publish(a, static_cast<std::uint64_t>(i), payload);
    // The reader takes each message before the next is published; the stalled one never reads.
    const Frame f = reader.read();
    ASSERT_EQ(f.opcode, 0x2) << "message " << i;
    ASSERT_EQ(le(f.payload, 5, 8), static_cast<std::uint64_t>(i));
  }
  ASSERT_TRUE(eventually([&] {
    const FoxgloveChannelStats s = server.stats().channels[0];
    return s.sent + s.dropped == 2u * kMessages;
  }));
  const FoxgloveChannelStats s = server.stats().channels[0];
  EXPECT_EQ(s.published, static_cast<std::uint64_t>(kMessages));
  EXPECT_GT(s.dropped, 0u) << "the stalled client's messages are dropped";
  EXPECT_LT(s.dropped, static_cast<std::uint64_t>(kMessages)) << "only the stalled client's";
  EXPECT_GE(s.sent, static_cast<std::uint64_t>(kMessages)) << "all of the reader's, some of the stalled client's";
}
