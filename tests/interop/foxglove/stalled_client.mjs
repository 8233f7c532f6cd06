// A Foxglove client that subscribes to every channel and then never reads: the server must
// drop its messages rather than hold up the run. Prints "subscribed N" once it has
// subscribed, and exits when the server closes the connection or after --hold seconds.
//
//   node stalled_client.mjs --url ws://127.0.0.1:PORT [--hold S=120]
import WebSocket from "ws";

const args = process.argv.slice(2);
const arg = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : dflt;
};
const url = arg("--url");
const hold = Number(arg("--hold", "120"));
if (!url || !Number.isFinite(hold)) {
  console.error("usage: node stalled_client.mjs --url ws://HOST:PORT [--hold S]");
  process.exit(2);
}
const ws = new WebSocket(url, ["foxglove.websocket.v1"]);
let subscribed = 0;
ws.on("message", (data, isBinary) => {
  if (isBinary || subscribed > 0) return;
  const msg = JSON.parse(data.toString("utf8"));
  if (msg.op !== "advertise") return;
  const subs = msg.channels.map((c, i) => ({ id: i + 1, channelId: c.id }));
  ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
  subscribed = subs.length;
  console.log(`subscribed ${subscribed}`);
  // Stop reading: the socket's buffers fill and the server's queue for this client grows.
  setTimeout(() => ws._socket.pause(), 10);
});
ws.on("error", (e) => {
  console.error(`stalled client: ${e.message}`);
  process.exit(1);
});
ws.on("close", () => process.exit(0));
setTimeout(() => process.exit(0), hold * 1000);
