#!/usr/bin/env node
// voxplore's MAVLink codec against node-mavlink (npm, an independent implementation):
//
//   node interop.mjs TOOL WORKDIR
//
// TOOL is tests' mavlink_interop. Four checks, each over every message of the codec:
//   1. the field lists: voxplore's wire order, types, array lengths, CRC_EXTRA and lengths
//      equal node-mavlink's;
//   2. frames voxplore writes (two of them signed) decode in node-mavlink to the values voxplore
//      says it wrote, with valid signatures;
//   3. frames node-mavlink writes (two signed, one with an all-zero payload) decode in voxplore
//      to the values node-mavlink was given, the signed ones verified;
//   4. a stream of node-mavlink frames with garbage between them loses no frame in voxplore.
// Exit 0 when everything matches; otherwise each difference is printed and the exit is 1.
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { Readable } from 'node:stream';
import { join } from 'node:path';
import { MavLinkProtocolV2, MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } from 'node-mavlink';

const [tool, workdir] = process.argv.slice(2);
if (!tool || !workdir) {
  console.error('usage: node interop.mjs MAVLINK_INTEROP_TOOL WORKDIR');
  process.exit(2);
}
mkdirSync(workdir, { recursive: true });
const KEY = Buffer.alloc(32, 0x42);
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };  // common's registry lacks HEARTBEAT
const BY_NAME = Object.fromEntries(Object.values(REGISTRY).map(c => [c.MSG_NAME, c]));
let failures = 0;
const fail = (what) => { failures++; console.log(`FAIL ${what}`); };
const ok = (what) => console.log(`ok   ${what}`);
const run = (args) => execFileSync(tool, args, { encoding: 'utf8', maxBuffer: 1 << 24 });
const jsonLines = (text) => text.split('\n').filter(l => l.trim()).map(l => JSON.parse(l));
const baseType = (t) => t.replace('[]', '').replace('_mavlink_version', '');
const plain = (v) => typeof v === 'bigint' ? v.toString()
  : typeof v === 'number' && !Number.isFinite(v) ? String(v)
  : Array.isArray(v) ? v.map(plain) : v;
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);

function fieldsOf(clazz, data) {
  const out = {};
  for (const f of clazz.FIELDS) out[f.source] = plain(data[f.name]);
  return out;
}
function sortedKeys(o) { return Object.fromEntries(Object.keys(o).sort().map(k => [k, o[k]])); }

async function decodeWithNode(bytes) {
  const splitter = new MavLinkPacketSplitter();
  const lines = [];
  // The splitter keeps an incomplete candidate at the end of the input forever: zero padding
  // (which never starts a frame) lets it finish the file.
  const input = Readable.from([bytes, Buffer.alloc(280)]);
  for await (const packet of input.pipe(splitter).pipe(new MavLinkPacketParser())) {
    const clazz = REGISTRY[packet.header.msgid];
    if (!clazz) continue;
    const sig = packet.signature;
    lines.push({
      name: clazz.MSG_NAME, seq: packet.header.seq, sysid: packet.header.sysid, compid: packet.header.compid, signed: !!sig,
      ...(sig ? { signature_ok: sig.matches(KEY), link_id: sig.linkId, timestamp: sig.timestamp } : {}),
      fields: fieldsOf(clazz, packet.protocol.data(packet.payload, clazz)),
    });
  }
  return { lines, invalid: splitter.invalidPackages };
}

// ---- 1. the field lists
const defs = jsonLines(run(['defs', '-']));
for (const d of defs) {
  const clazz = BY_NAME[d.name];
  if (!clazz) { fail(`${d.name}: node-mavlink has no such message`); continue; }
  const theirs = clazz.FIELDS.map(f => [f.source, baseType(f.type), f.length, !!f.extension]);
  const base = clazz.FIELDS.filter(f => !f.extension).reduce((n, f) => n + f.size * Math.max(1, f.length), 0);
  if (clazz.MSG_ID !== d.id) fail(`${d.name}: id ${d.id}, node-mavlink ${clazz.MSG_ID}`);
  else if (clazz.MAGIC_NUMBER !== d.crc_extra) fail(`${d.name}: CRC_EXTRA ${d.crc_extra}, node-mavlink ${clazz.MAGIC_NUMBER}`);
  else if (clazz.PAYLOAD_LENGTH !== d.max_length || base !== d.min_length)
    fail(`${d.name}: lengths ${d.min_length}/${d.max_length}, node-mavlink ${base}/${clazz.PAYLOAD_LENGTH}`);
  else if (!same(theirs, d.fields)) fail(`${d.name}: fields ${JSON.stringify(d.fields)}, node-mavlink ${JSON.stringify(theirs)}`);
  else ok(`${d.name}: ${d.fields.length} fields, CRC_EXTRA ${d.crc_extra}, ${d.min_length}/${d.max_length} bytes`);
}

// ---- 2. voxplore writes, node-mavlink reads
const fromVoxplore = join(workdir, 'from_voxplore.bin');
const written = jsonLines(run(['write', fromVoxplore]));
const decoded = await decodeWithNode(readFileSync(fromVoxplore));
if (decoded.lines.length !== written.length || decoded.invalid !== 0)
  fail(`node-mavlink decoded ${decoded.lines.length} of ${written.length} voxplore frames (${decoded.invalid} invalid)`);
for (let i = 0; i < Math.min(written.length, decoded.lines.length); ++i) {
  const w = written[i], n = decoded.lines[i];
  const what = `voxplore -> node-mavlink ${w.name}${w.signed ? ' (signed)' : ''}`;
  if (!same({ ...w, fields: sortedKeys(w.fields) }, { ...n, fields: sortedKeys(n.fields) }))
    fail(`${what}:\n  wrote   ${JSON.stringify(w)}\n  decoded ${JSON.stringify(n)}`);
  else ok(what);
}

// ---- 3. node-mavlink writes, voxplore reads
function valueFor(type, k, e, name) {
  const t = baseType(type);
  const i = 31 * k + 7 * e + 3;
  switch (t) {
    case 'uint8_t': return (i * 13 + 1) % 256;
    case 'int8_t': return ((i * 13 + 1) % 256) - 128;
    case 'uint16_t': return (i * 2741 + 9) % 65536;
    case 'int16_t': return ((i * 2741 + 9) % 65536) - 32768;
    case 'uint32_t': return (i * 2246822519) % 4294967296;
    case 'int32_t': return -((i * 2246822519) % 2147483647);
    case 'uint64_t': return 0x8000000000000000n + BigInt(i) * 123456789n;
    case 'int64_t': return -BigInt(i) * 987654321987n;
    case 'float': return Math.fround(i / 7 - 3);
    case 'double': return i / 7 - 3;
    case 'char': return `node-mavlink ${name}`;
  }
  throw new Error(`no value for type ${type}`);
}
function messageOf(clazz, zero = false) {
  const m = new clazz();
  clazz.FIELDS.forEach((f, k) => {
    if (f.type.startsWith('char')) m[f.name] = zero ? '' : valueFor('char', k, 0, clazz.MSG_NAME).slice(0, f.length - 1);
    else if (f.length > 0) m[f.name] = Array.from({ length: f.length }, (_, e) => zero ? (f.type.includes('64') ? 0n : 0) : valueFor(f.type, k, e));
    else m[f.name] = zero ? (f.type.includes('64') ? 0n : 0) : valueFor(f.type, k, 0);
  });
  return m;
}
const plainProto = new MavLinkProtocolV2(42, 1);
const signedProto = new MavLinkProtocolV2(42, 1, MavLinkProtocolV2.IFLAG_SIGNED);
const frames = [], expected = [];
let seq = 0;
let signMs = Date.now();  // a current timestamp (voxplore refuses old ones), strictly increasing
function add(clazz, { signed = false, zero = false } = {}) {
  const m = messageOf(clazz, zero);
  const s = seq++ % 256;
  let buf = (signed ? signedProto : plainProto).serialize(m, s);
  const line = { name: clazz.MSG_NAME, seq: s, sysid: 42, compid: 1, signed };
  if (signed) {
    buf = signedProto.sign(buf, 3, KEY, signMs++);
    const ts = buf.readUIntLE(buf.length - 12, 6);
    Object.assign(line, { signature_ok: true, link_id: 3, timestamp: ts });
  }
  line.fields = fieldsOf(clazz, m);
  frames.push(buf);
  expected.push(line);
}
for (const d of defs) add(BY_NAME[d.name]);
add(BY_NAME.HEARTBEAT, { signed: true });
add(BY_NAME.SET_POSITION_TARGET_LOCAL_NED, { signed: true });
add(BY_NAME.EXTENDED_SYS_STATE, { zero: true });  // node-mavlink sends an all-zero payload with length 0
const fromNode = join(workdir, 'from_node_mavlink.bin');
writeFileSync(fromNode, Buffer.concat(frames));
const read = jsonLines(run(['read', fromNode]));
if (read.length !== expected.length) fail(`voxplore decoded ${read.length} of ${expected.length} node-mavlink frames`);
for (let i = 0; i < Math.min(read.length, expected.length); ++i) {
  const e = expected[i], r = read[i];
  const what = `node-mavlink -> voxplore ${e.name}${e.signed ? ' (signed)' : ''}`;
  if (!same({ ...e, fields: sortedKeys(e.fields) }, { ...r, fields: sortedKeys(r.fields) }))
    fail(`${what}:\n  wrote   ${JSON.stringify(e)}\n  decoded ${JSON.stringify(r)}`);
  else ok(what);
}

// ---- 4. node-mavlink frames with garbage between them
let seed = 12345;
const rand = () => (seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648;
const noisy = [];
for (const f of frames) {
  const n = Math.floor(rand() * 30);
  noisy.push(Buffer.from(Array.from({ length: n }, () => { const r = rand(); return r < 0.15 ? 0xfd : r < 0.25 ? 0xfe : Math.floor(rand() * 256); })));
  noisy.push(f);
}
const noisyPath = join(workdir, 'noisy.bin');
writeFileSync(noisyPath, Buffer.concat(noisy));
const readNoisy = jsonLines(run(['read', noisyPath]));
// The signed frames come again: the same timestamps are replays by then only within one parser,
// and this is a new one, so every frame must arrive.
if (readNoisy.length !== expected.length) fail(`with garbage between frames voxplore decoded ${readNoisy.length} of ${expected.length}`);
else if (!readNoisy.every((r, i) => r.name === expected[i].name && r.seq === expected[i].seq)) fail('with garbage between frames the frames differ');
else ok(`${expected.length} node-mavlink frames with garbage between them: none lost`);

console.log(failures === 0 ? 'interop: every check passed' : `interop: ${failures} check(s) failed`);
process.exit(failures === 0 ? 0 : 1);
