#!/usr/bin/env node
// An MCAP file checked with @mcap/core (the MCAP project's TypeScript reader):
//
//   node mcap_check.mjs FILE [--strict]
//
//   Chunks may be uncompressed or zstd (decoded by fzstd).
//   1. McapStreamReader over the whole file (chunk and attachment CRCs checked): every record
//      counted by type, messages per channel id; every "json" message parsed and checked
//      against its schema when that is a Foxglove one (foxglove_schemas.mjs; --strict also
//      needs every field the official schema marks required).
//   2. The data section's CRC (DataEnd) recomputed here over the bytes from the start of the
//      file to the DataEnd record (the readers do not check it).
//   3. McapIndexedReader (footer, summary and its CRC, chunk indexes, message indexes):
//      channels, schemas and statistics of the summary, then readMessages() over the whole
//      file (chunk CRCs checked). Summary offsets, when present, must point at groups of
//      records of their opcode.
// Both readers must agree on the messages per channel, the summary must list every channel
// and schema of the data, every chunk must have a chunk index, and the statistics must match
// the counts and the time span. Prints one JSON line
//   {"profile","library","schemas":[{id,name,encoding}],"channels":[{id,topic,
//    messageEncoding,schemaName,messages}],"message_count","chunk_count","statistics":{...},
//    "start_ns","end_ns","records":{type:count},"data_section_crc","summary_crc"}
// and exits 0, or prints {"error":"..."} (with what was read so far) and exits 1 (2 for bad
// arguments). Integers of 64 bits are written exactly.
import { readFileSync } from 'node:fs';
import zlib from 'node:zlib';
import { McapStreamReader, McapIndexedReader, Opcode } from '@mcap/core';
import { decompress as zstdDecompress } from 'fzstd';
import { validateMessage, validateJsonSchemaText, jsonWithBigInts } from './foxglove_schemas.mjs';

// zstd chunks through fzstd (an independent pure-JavaScript decoder); @mcap/core brings none.
const decompressHandlers = {
  zstd: (buffer, decompressedSize) => zstdDecompress(buffer, new Uint8Array(Number(decompressedSize))),
};

const args = process.argv.slice(2);
const strict = args.includes('--strict');
const files = args.filter((a) => a !== '--strict');
if (files.length !== 1 || files[0].startsWith('--')) {
  process.stderr.write('usage: node mcap_check.mjs FILE [--strict]\n');
  process.exit(2);
}
const path = files[0];
const out = {};

function fail(message) {
  process.stdout.write(jsonWithBigInts({ error: message, file: path, ...out }) + '\n');
  process.exit(1);
}

// CRC-32 (ISO-HDLC, as zlib): node's own where it has one, else a table.
const crc32 = typeof zlib.crc32 === 'function' ? (b) => zlib.crc32(b) >>> 0 : (() => {
  const table = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    table[n] = c >>> 0;
  }
  return (b) => {
    let c = 0xffffffff;
    for (let i = 0; i < b.length; i++) c = table[(c ^ b[i]) & 0xff] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
  };
})();

const textDecoder = new TextDecoder('utf-8', { fatal: true });
const OPCODE_NAMES = Object.fromEntries(Object.entries(Opcode).filter(([k]) => k !== 'MIN' && k !== 'MAX').map(([k, v]) => [v, k]));

async function main() {
  let buf;
  try {
    buf = readFileSync(path);
  } catch (e) {
    fail(`cannot read ${path}: ${e.message}`);
  }
  const bytes = new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength);

  // ---- 1. stream reader
  const records = {};
  const streamCounts = new Map(); // channel id -> messages
  const streamChannels = new Map();
  const streamSchemas = new Map();
  let header;
  let dataEnd;
  let chunkRecords = 0;
  let minLog;
  let maxLog;
  const jsonProblems = [];
  const schemaOk = new Map(); // schema id -> problems of its JSON Schema text
  try {
    const reader = new McapStreamReader({ validateCrcs: true, includeChunks: true, decompressHandlers });
    reader.append(bytes);
    for (let rec; (rec = reader.nextRecord()); ) {
      records[rec.type] = (records[rec.type] ?? 0) + 1;
      switch (rec.type) {
        case 'Header': header = rec; break;
        case 'Schema': streamSchemas.set(rec.id, rec); break;
        case 'Channel': streamChannels.set(rec.id, rec); break;
        case 'Chunk': chunkRecords++; break;
        case 'DataEnd': dataEnd = rec; break;
        case 'Message': {
          streamCounts.set(rec.channelId, (streamCounts.get(rec.channelId) ?? 0) + 1);
          if (minLog === undefined || rec.logTime < minLog) minLog = rec.logTime;
          if (maxLog === undefined || rec.logTime > maxLog) maxLog = rec.logTime;
          const ch = streamChannels.get(rec.channelId);
          if (ch?.messageEncoding === 'json') checkJson(rec, ch, streamSchemas.get(ch.schemaId), jsonProblems, schemaOk);
          break;
        }
        default: break;
      }
    }
    if (!reader.done()) fail(`stream reader: file ends before the footer and trailing magic (${reader.bytesRemaining()} bytes unparsed)`);
  } catch (e) {
    fail(`stream reader: ${e.message}`);
  }
  out.records = records;
  if (!header) fail('no Header record');
  if (!dataEnd) fail('no DataEnd record');
  if (jsonProblems.length) fail(`json messages: ${jsonProblems.slice(0, 5).join('; ')}`);
  for (const [id, problems] of schemaOk) if (problems.length) fail(`schema ${id}: ${problems.join('; ')}`);

  // ---- 2. data section CRC: walk the top-level records to the DataEnd record
  let offset = 8;
  let dataEndOffset;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  while (offset + 9 <= bytes.length) {
    const op = bytes[offset];
    const len = view.getBigUint64(offset + 1, true);
    if (op === Opcode.DATA_END) { dataEndOffset = offset; break; }
    offset += 9 + Number(len);
  }
  if (dataEndOffset === undefined) fail('DataEnd record not found walking the top-level records');
  if (dataEnd.dataSectionCrc === 0) {
    out.data_section_crc = 'absent';
  } else {
    const crc = crc32(bytes.subarray(0, dataEndOffset));
    if (crc !== dataEnd.dataSectionCrc)
      fail(`data section CRC ${crc} over bytes [0, ${dataEndOffset}) != DataEnd's ${dataEnd.dataSectionCrc}`);
    out.data_section_crc = 'ok';
  }

  // ---- 3. indexed reader
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (off, size) => {
      const start = Number(off);
      const end = start + Number(size);
      if (start < 0 || end > bytes.length) throw new Error(`read [${start}, ${end}) outside the file (${bytes.length} bytes)`);
      return bytes.subarray(start, end);
    },
  };
  let reader;
  try {
    reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  } catch (e) {
    fail(`indexed reader: ${e.message}`);
  }
  out.summary_crc = reader.footer.summaryCrc === 0 ? 'absent' : 'ok'; // Initialize checks it when non-zero
  const indexedCounts = new Map();
  let indexedTotal = 0;
  let lastLog;
  try {
    for await (const msg of reader.readMessages({ validateCrcs: true })) {
      indexedCounts.set(msg.channelId, (indexedCounts.get(msg.channelId) ?? 0) + 1);
      indexedTotal++;
      if (lastLog !== undefined && msg.logTime < lastLog) throw new Error('readMessages() out of log-time order');
      lastLog = msg.logTime;
      if (!reader.channelsById.has(msg.channelId)) throw new Error(`message on channel ${msg.channelId} missing from the summary`);
    }
  } catch (e) {
    fail(`indexed reader readMessages(): ${e.message}`);
  }

  out.profile = header.profile;
  out.library = header.library;
  out.schemas = [...reader.schemasById.values()].map((s) => ({ id: s.id, name: s.name, encoding: s.encoding }));
  out.channels = [...reader.channelsById.values()].map((c) => ({
    id: c.id, topic: c.topic, messageEncoding: c.messageEncoding,
    schemaName: reader.schemasById.get(c.schemaId)?.name ?? null,
    messages: indexedCounts.get(c.id) ?? 0,
  }));
  const streamTotal = [...streamCounts.values()].reduce((a, b) => a + b, 0);
  out.message_count = indexedTotal;
  out.chunk_count = reader.chunkIndexes.length;
  out.start_ns = minLog ?? null;
  out.end_ns = maxLog ?? null;
  const st = reader.statistics;
  if (st) {
    out.statistics = {
      messageCount: st.messageCount, schemaCount: st.schemaCount, channelCount: st.channelCount,
      attachmentCount: st.attachmentCount, metadataCount: st.metadataCount, chunkCount: st.chunkCount,
      messageStartTime: st.messageStartTime, messageEndTime: st.messageEndTime,
      channelMessageCounts: Object.fromEntries([...st.channelMessageCounts].map(([k, v]) => [k, v])),
    };
  }

  // ---- agreement
  const problems = [];
  const ids = new Set([...streamCounts.keys(), ...indexedCounts.keys()]);
  for (const id of ids) {
    const a = streamCounts.get(id) ?? 0;
    const b = indexedCounts.get(id) ?? 0;
    if (a !== b) problems.push(`channel ${id}: stream reader ${a} messages, indexed reader ${b}`);
  }
  for (const [id, ch] of streamChannels) {
    const s = reader.channelsById.get(id);
    if (!s) problems.push(`channel ${id} (${ch.topic}) missing from the summary`);
    else if (s.topic !== ch.topic || s.messageEncoding !== ch.messageEncoding || s.schemaId !== ch.schemaId)
      problems.push(`channel ${id}: summary copy differs from the data section's`);
  }
  for (const [id, sc] of streamSchemas) {
    const s = reader.schemasById.get(id);
    if (!s) problems.push(`schema ${id} (${sc.name}) missing from the summary`);
    else if (s.name !== sc.name || s.encoding !== sc.encoding || Buffer.compare(Buffer.from(s.data), Buffer.from(sc.data)) !== 0)
      problems.push(`schema ${id}: summary copy differs from the data section's`);
  }
  for (const c of reader.channelsById.values())
    if (c.schemaId !== 0 && !reader.schemasById.has(c.schemaId)) problems.push(`channel ${c.id}: schema ${c.schemaId} not in the summary`);
  if (reader.chunkIndexes.length !== chunkRecords)
    problems.push(`${chunkRecords} chunk records but ${reader.chunkIndexes.length} chunk indexes`);
  if (!st) problems.push('no Statistics record in the summary');
  else {
    if (Number(st.messageCount) !== streamTotal) problems.push(`statistics.messageCount ${st.messageCount}, file has ${streamTotal}`);
    if (st.chunkCount !== chunkRecords) problems.push(`statistics.chunkCount ${st.chunkCount}, file has ${chunkRecords}`);
    if (st.channelCount !== streamChannels.size) problems.push(`statistics.channelCount ${st.channelCount}, file has ${streamChannels.size}`);
    const schemaIds = [...streamSchemas.keys()].filter((id) => id !== 0);
    if (st.schemaCount !== schemaIds.length) problems.push(`statistics.schemaCount ${st.schemaCount}, file has ${schemaIds.length}`);
    if ((records.Attachment ?? 0) !== st.attachmentCount) problems.push(`statistics.attachmentCount ${st.attachmentCount}, file has ${records.Attachment ?? 0}`);
    if ((records.Metadata ?? 0) !== st.metadataCount) problems.push(`statistics.metadataCount ${st.metadataCount}, file has ${records.Metadata ?? 0}`);
    if (streamTotal > 0 && (st.messageStartTime !== minLog || st.messageEndTime !== maxLog))
      problems.push(`statistics time span [${st.messageStartTime}, ${st.messageEndTime}], messages [${minLog}, ${maxLog}]`);
    if (st.channelMessageCounts.size > 0) {
      for (const id of new Set([...st.channelMessageCounts.keys(), ...streamCounts.keys()])) {
        const a = Number(st.channelMessageCounts.get(id) ?? 0n);
        const b = streamCounts.get(id) ?? 0;
        if (a !== b) problems.push(`statistics.channelMessageCounts[${id}] ${a}, file has ${b}`);
      }
    }
  }
  // Summary offsets: each names a group of records of one opcode.
  for (const so of reader.summaryOffsetsByOpcode.values()) {
    let p = Number(so.groupStart);
    const end = p + Number(so.groupLength);
    if (end > bytes.length) { problems.push(`summary offset of opcode ${so.groupOpcode} runs past the file`); continue; }
    while (p < end) {
      if (bytes[p] !== so.groupOpcode) {
        problems.push(`summary offset group of ${OPCODE_NAMES[so.groupOpcode] ?? so.groupOpcode} holds a ${OPCODE_NAMES[bytes[p]] ?? bytes[p]} record at ${p}`);
        break;
      }
      p += 9 + Number(view.getBigUint64(p + 1, true));
    }
    if (p > end) problems.push(`summary offset group of opcode ${so.groupOpcode} does not end on a record boundary`);
  }
  if (problems.length) fail(problems.slice(0, 10).join('; '));

  process.stdout.write(jsonWithBigInts({
    profile: out.profile, library: out.library, schemas: out.schemas, channels: out.channels,
    message_count: out.message_count, chunk_count: out.chunk_count, statistics: out.statistics,
    start_ns: out.start_ns, end_ns: out.end_ns, records: out.records,
    data_section_crc: out.data_section_crc, summary_crc: out.summary_crc,
  }) + '\n');
  process.exit(0);
}

function checkJson(msg, channel, schema, problems, schemaOk) {
  if (schema && schema.encoding === 'jsonschema' && !schemaOk.has(schema.id))
    schemaOk.set(schema.id, validateJsonSchemaText(textOf(schema.data) ?? ''));
  let value;
  try {
    value = JSON.parse(textDecoder.decode(msg.data));
  } catch (e) {
    problems.push(`${channel.topic} message at log time ${msg.logTime}: not UTF-8 JSON (${e.message})`);
    return;
  }
  const found = validateMessage(schema?.name ?? '', value, { strict });
  if (found.length) problems.push(`${channel.topic} (${schema?.name ?? 'no schema'}) at log time ${msg.logTime}: ${found.slice(0, 3).join('; ')}`);
}

function textOf(data) {
  try {
    return textDecoder.decode(data);
  } catch {
    return undefined;
  }
}

main().catch((e) => fail(`unexpected: ${e.stack ?? e}`));
