// A Foxglove client that subscribes to every channel and reads everything until the server
// closes (or --hold seconds), then prints one JSON line: messages and bytes per topic.
// For the viewer's benchmark (bench/bench_viewer.sh).
//
//   node reading_client.mjs --url ws://127.0.0.1:PORT [--hold S=7200]
import WebSocket from "ws";

const args = process.argv.slice(2);
const arg = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : dflt;
};
const url = arg("--url");
const hold = Number(arg("--hold", "7200"));
if (!url || !Number.isFinite(hold)) {
  console.error("usage: node reading_client.mjs --url ws://HOST:PORT [--hold S]");
  process.exit(2);
}
const ws = new WebSocket(url, ["foxglove.websocket.v1"]);
const topicOfSub = new Map();
const counts = {};
let subscribed = false;
let nextSub = 1;
const done = () => {
  console.log(JSON.stringify({ channels: counts }));
  process.exit(0);
};
ws.on("message", (data, isBinary) => {
  if (isBinary) {
    const buf = Buffer.from(data);
    if (buf[0] !== 0x01) return;  // time
    const topic = topicOfSub.get(buf.readUInt32LE(1));
    if (!topic) return;
    counts[topic].messages += 1;
    counts[topic].bytes += buf.length - 13;
    return;
  }
  const msg = JSON.parse(data.toString("utf8"));
  if (msg.op !== "advertise") return;
  const subs = [];
  for (const c of msg.channels) {
    const id = nextSub++;
    topicOfSub.set(id, c.topic);
    counts[c.topic] = { messages: 0, bytes: 0 };
    subs.push({ id, channelId: c.id });
  }
  ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
  if (!subscribed) console.error(`subscribed ${subs.length}`);
  subscribed = true;
});
ws.on("error", (e) => {
  console.error(`reading client: ${e.message}`);
  process.exit(1);
});
ws.on("close", done);
setTimeout(done, hold * 1000);
