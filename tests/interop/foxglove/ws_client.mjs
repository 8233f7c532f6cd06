#!/usr/bin/env node
// A Foxglove WebSocket client (protocol foxglove.websocket.v1, through @foxglove/ws-protocol's
// FoxgloveClient over the `ws` package) that checks a server:
//
//   node ws_client.mjs --url ws://127.0.0.1:PORT [--timeout S] [--min-messages N]
//                      [--expect /tf,/status,...] [--strict] [--garbage]
//
// It waits for serverInfo and advertise, subscribes to every advertised channel and decodes
// every message: "json" channels are parsed and checked against their schema (see
// foxglove_schemas.mjs; --strict also needs every field the official schema marks required).
// Done once every expected topic (--expect, default every advertised topic) has at least N
// valid messages (--min-messages, default 1) and, when serverInfo lists the "time"
// capability, at least one Time message came. Then one JSON line goes to stdout:
//   {"serverInfo":{...},"time_messages":n,"status":[...],"channels":[{"id","topic",
//    "schemaName","encoding","schemaEncoding","messages","bytes","invalid","first_ns",
//    "last_ns"}]}
// and the exit code is 0. On a timeout (--timeout seconds, default 20), an invalid message or
// channel, a protocol error or a lost connection the same line carries "error" and the exit
// code is 1 (2 for bad arguments). *_ns are exact integers (message data timestamps).
//
// --garbage: after the first advertise, sends the text frame "}{garbage" (not JSON) and waits.
// Expected of the server: a status message of level 2 (error) and then the connection closed.
// Prints {"status":[...],"closed":true,"close_code":n} and exits 0 when both happened within
// the timeout; otherwise the same with "error" and exit 1.
import WebSocket from 'ws';
import wsProtocol from '@foxglove/ws-protocol';
import { validateMessage, validateJsonSchemaText, jsonWithBigInts } from './foxglove_schemas.mjs';

const { FoxgloveClient } = wsProtocol; // a CommonJS package: no named ESM exports

function parseArgs(argv) {
  const opts = { url: undefined, timeout: 20, minMessages: 1, expect: undefined, garbage: false, strict: false };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) usage(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '--url') opts.url = value();
    else if (a === '--timeout') opts.timeout = Number(value());
    else if (a === '--min-messages') opts.minMessages = Number(value());
    else if (a === '--expect') opts.expect = value().split(',').map((s) => s.trim()).filter(Boolean);
    else if (a === '--garbage') opts.garbage = true;
    else if (a === '--strict') opts.strict = true;
    else usage(`unknown argument ${a}`);
  }
  if (!opts.url) usage('--url is required');
  if (!(opts.timeout > 0)) usage('--timeout must be a positive number of seconds');
  if (!Number.isInteger(opts.minMessages) || opts.minMessages < 0) usage('--min-messages must be an integer >= 0');
  return opts;
}

function usage(why) {
  process.stderr.write(`ws_client: ${why}\nusage: node ws_client.mjs --url ws://HOST:PORT [--timeout S] ` +
    '[--min-messages N] [--expect TOPIC,...] [--strict] [--garbage]\n');
  process.exit(2);
}

const opts = parseArgs(process.argv.slice(2));
const textDecoder = new TextDecoder('utf-8', { fatal: true });

let serverInfo;
const statuses = [];
const channels = new Map(); // channel id -> record
const bySubscription = new Map(); // subscription id -> channel record
let timeMessages = 0;
let lastTimeNs;
let advertised = false;
let finished = false;
let closed = false;
let closeCode;
let closeReason;
let garbageSent = false;

function channelReport(c) {
  return {
    id: c.id, topic: c.topic, schemaName: c.schemaName, encoding: c.encoding,
    schemaEncoding: c.schemaEncoding ?? null, messages: c.messages, bytes: c.bytes, invalid: c.invalid,
    first_ns: c.firstNs ?? null, last_ns: c.lastNs ?? null,
    ...(c.unadvertised ? { unadvertised: true } : {}),
    ...(c.problems.length ? { problems: c.problems.slice(0, 5) } : {}),
  };
}

function report(extra) {
  if (opts.garbage) {
    return { serverInfo: serverInfo ?? null, status: statuses, closed, close_code: closeCode ?? null,
      ...(closeReason ? { close_reason: closeReason } : {}), ...extra };
  }
  return {
    serverInfo: serverInfo ?? null,
    time_messages: timeMessages,
    ...(lastTimeNs !== undefined ? { last_time_ns: lastTimeNs } : {}),
    status: statuses,
    channels: [...channels.values()].map(channelReport),
    ...extra,
  };
}

function finish(error) {
  if (finished) return;
  finished = true;
  clearTimeout(timer);
  process.stdout.write(jsonWithBigInts(report(error ? { error } : {})) + '\n');
  process.exitCode = error ? 1 : 0;
  try {
    client.close();
  } catch { /* already closed */ }
  // Do not wait for the closing handshake of a misbehaving server.
  setTimeout(() => process.exit(process.exitCode), 200).unref();
}

const timer = setTimeout(() => {
  if (opts.garbage) {
    const got = statuses.some((s) => s.level === 2);
    finish(`timeout after ${opts.timeout} s: ${got ? 'error status received' : 'no error status (level 2)'}, ` +
      `${closed ? 'connection closed' : 'connection still open'}`);
  } else {
    finish(`timeout after ${opts.timeout} s: ${pendingDescription()}`);
  }
}, opts.timeout * 1000);

function expectedTopics() {
  if (opts.expect) return opts.expect;
  return [...new Set([...channels.values()].filter((c) => !c.unadvertised).map((c) => c.topic))];
}

function pendingDescription() {
  const parts = [];
  if (!serverInfo) parts.push('no serverInfo');
  if (!advertised) parts.push('no advertise');
  for (const topic of expectedTopics()) {
    const cs = [...channels.values()].filter((c) => c.topic === topic);
    if (cs.length === 0) parts.push(`topic ${topic} never advertised`);
    else {
      const n = cs.reduce((s, c) => s + c.messages, 0);
      if (n < opts.minMessages) parts.push(`topic ${topic}: ${n} of ${opts.minMessages} messages`);
    }
  }
  if (serverInfo?.capabilities?.includes('time') && timeMessages === 0) parts.push('no Time message (capability "time")');
  return parts.join('; ') || 'nothing pending';
}

function checkDone() {
  if (opts.garbage || finished || !serverInfo || !advertised) return;
  for (const topic of expectedTopics()) {
    const n = [...channels.values()].filter((c) => c.topic === topic).reduce((s, c) => s + c.messages, 0);
    if (n < opts.minMessages) return;
  }
  if (serverInfo.capabilities.includes('time') && timeMessages === 0) return;
  finish();
}

const ws = new WebSocket(opts.url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL], { handshakeTimeout: opts.timeout * 1000 });
const client = new FoxgloveClient({ ws });

client.on('open', () => {
  if (ws.protocol !== FoxgloveClient.SUPPORTED_SUBPROTOCOL)
    finish(`server selected subprotocol "${ws.protocol}", expected "${FoxgloveClient.SUPPORTED_SUBPROTOCOL}"`);
});

client.on('error', (err) => {
  // Connection failures, text frames that are not JSON, unknown binary opcodes.
  finish(`connection or protocol error: ${err?.message ?? String(err)}`);
});

client.on('close', (event) => {
  closed = true;
  closeCode = event?.code;
  closeReason = event?.reason || undefined;
  if (opts.garbage) {
    if (statuses.some((s) => s.level === 2)) finish();
    else finish(`connection closed (code ${closeCode}) without a status of level 2 before it`);
  } else {
    finish(`connection closed by the server (code ${closeCode}${closeReason ? `, ${closeReason}` : ''}) before the checks were done: ${pendingDescription()}`);
  }
});

client.on('serverInfo', (info) => {
  const problems = [];
  if (typeof info.name !== 'string') problems.push('name is not a string');
  if (!Array.isArray(info.capabilities) || !info.capabilities.every((c) => typeof c === 'string'))
    problems.push('capabilities is not an array of strings');
  if (info.supportedEncodings !== undefined && info.supportedEncodings !== null &&
      !(Array.isArray(info.supportedEncodings) && info.supportedEncodings.every((e) => typeof e === 'string')))
    problems.push('supportedEncodings is not an array of strings');
  if (info.metadata !== undefined && info.metadata !== null &&
      !(typeof info.metadata === 'object' && !Array.isArray(info.metadata) &&
        Object.values(info.metadata).every((v) => typeof v === 'string')))
    problems.push('metadata is not a map of strings');
  if (info.sessionId !== undefined && info.sessionId !== null && typeof info.sessionId !== 'string')
    problems.push('sessionId is not a string');
  const { op: _op, ...fields } = info;
  serverInfo = fields;
  if (problems.length) finish(`invalid serverInfo: ${problems.join('; ')}`);
  if (serverInfo && !Array.isArray(serverInfo.capabilities)) serverInfo.capabilities = [];
});

client.on('status', (s) => {
  statuses.push({ level: s.level, message: s.message, ...(s.id !== undefined ? { id: s.id } : {}) });
  if (![0, 1, 2].includes(s.level) || typeof s.message !== 'string')
    finish(`invalid status message ${JSON.stringify(s)}`);
  if (opts.garbage && s.level === 2 && closed) finish();
});

client.on('advertise', (list) => {
  if (!serverInfo) {
    finish('advertise before serverInfo');
    return;
  }
  advertised = true;
  for (const ch of list) {
    const problems = [];
    if (!Number.isInteger(ch.id) || ch.id < 0) problems.push('id is not an integer >= 0');
    for (const k of ['topic', 'encoding', 'schemaName', 'schema'])
      if (typeof ch[k] !== 'string') problems.push(`${k} is not a string`);
    if (ch.schemaEncoding !== undefined && typeof ch.schemaEncoding !== 'string') problems.push('schemaEncoding is not a string');
    if (ch.encoding === 'json' && typeof ch.schema === 'string' &&
        (ch.schemaEncoding === undefined || ch.schemaEncoding === 'jsonschema'))
      problems.push(...validateJsonSchemaText(ch.schema));
    const old = channels.get(ch.id);
    if (old && !old.unadvertised && (old.topic !== ch.topic || old.encoding !== ch.encoding ||
        old.schemaName !== ch.schemaName || old.schema !== ch.schema))
      problems.push(`channel id ${ch.id} re-advertised with a different topic, encoding or schema`);
    if (problems.length) {
      finish(`invalid advertise of channel ${JSON.stringify(ch.topic ?? ch.id)}: ${problems.join('; ')}`);
      return;
    }
    if (old && !old.unadvertised) continue; // already subscribed
    const rec = {
      id: ch.id, topic: ch.topic, encoding: ch.encoding, schemaName: ch.schemaName, schema: ch.schema,
      schemaEncoding: ch.schemaEncoding, messages: old?.messages ?? 0, bytes: old?.bytes ?? 0,
      invalid: old?.invalid ?? 0, firstNs: old?.firstNs, lastNs: old?.lastNs, problems: [], unadvertised: false,
    };
    channels.set(ch.id, rec);
    if (!opts.garbage) bySubscription.set(client.subscribe(ch.id), rec);
  }
  if (opts.garbage && !garbageSent) {
    garbageSent = true;
    ws.send('}{garbage'); // a text frame that is not JSON
  }
  checkDone();
});

client.on('unadvertise', (ids) => {
  for (const id of ids) {
    const c = channels.get(id);
    if (c) c.unadvertised = true;
    for (const [sub, rec] of bySubscription) if (rec.id === id) bySubscription.delete(sub);
  }
  checkDone();
});

client.on('message', ({ subscriptionId, timestamp, data }) => {
  const c = bySubscription.get(subscriptionId);
  if (!c) {
    finish(`message data for unknown subscription id ${subscriptionId}`);
    return;
  }
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  let problems = [];
  if (c.encoding === 'json') {
    let value;
    try {
      value = JSON.parse(textDecoder.decode(bytes));
    } catch (e) {
      problems = [`payload is not UTF-8 JSON: ${e.message}`];
    }
    if (!problems.length) problems = validateMessage(c.schemaName, value, { strict: opts.strict });
  }
  c.bytes += bytes.byteLength;
  if (c.firstNs === undefined) c.firstNs = timestamp;
  c.lastNs = timestamp;
  if (problems.length) {
    c.invalid++;
    c.problems.push(...problems);
    finish(`invalid message on ${c.topic} (${c.schemaName}): ${problems.slice(0, 3).join('; ')}`);
    return;
  }
  c.messages++;
  checkDone();
});

client.on('time', ({ timestamp }) => {
  if (serverInfo && !serverInfo.capabilities.includes('time')) {
    finish('Time message from a server without the "time" capability');
    return;
  }
  timeMessages++;
  lastTimeNs = timestamp;
  checkDone();
});
