// Reads an MCAP file with the format's official TypeScript library (@mcap/core, installed here by
// `make deps`: npm ci in tests/mcap) and prints what it found, for tests/integration/mcap_core_reader_test.cpp.
//   usage: node tests/mcap/read_mcap.mjs FILE
// Two readers of the library, each over the whole file:
//  - McapStreamReader: every record in file order (magic, framing, known opcodes; it throws on a
//    malformed record); messages counted per channel, each message's JSON parsed, log times in order;
//  - McapIndexedReader: the footer, the summary and its CRC (Initialize throws on a wrong one), the
//    schemas, channels and Statistics it reads from the summary, then every message through the chunk
//    indexes and message indexes (readMessages: the chunks' CRCs checked), counted per channel.
// Then the checks between them: the summary's schemas, channels and per-channel counts equal what the
// stream held; the Data End CRC (the library reads it but does not check it) equals the CRC32 of the
// data section, computed with the library's own CRC package.
// Prints one line "schema ID NAME ENCODING", "channel ID TOPIC SCHEMA_NAME ENCODING MESSAGES" each,
// then "messages N" and "mcap-core: ok"; any failure: "mcap-core: FAILED: why" on stderr, exit 1.

import { readFileSync } from "node:fs";
import { crc32 } from "@foxglove/crc";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";

const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};

const file = process.argv[2];
if (!file) {
  console.error("usage: node read_mcap.mjs FILE");
  process.exit(2);
}
const bytes = new Uint8Array(readFileSync(file));

// --- the stream reader: every record
const stream = { schemas: new Map(), channels: new Map(), counts: new Map(), total: 0, dataEnd: undefined };
let dataEndOffset = -1;
try {
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(bytes);
  let lastTime = -1n;
  const decoder = new TextDecoder("utf-8", { fatal: true });
  for (let rec; (rec = reader.nextRecord()); ) {
    switch (rec.type) {
      case "Schema":
        if (!stream.schemas.has(rec.id)) stream.schemas.set(rec.id, rec);
        break;
      case "Channel":
        if (!stream.channels.has(rec.id)) stream.channels.set(rec.id, rec);
        check(rec.schemaId === 0 || stream.schemas.has(rec.schemaId), `channel ${rec.id} before its schema ${rec.schemaId}`);
        break;
      case "Message": {
        check(stream.dataEnd === undefined, "a message after Data End");
        check(stream.channels.has(rec.channelId), `a message on channel ${rec.channelId} before its Channel record`);
        stream.counts.set(rec.channelId, (stream.counts.get(rec.channelId) ?? 0) + 1);
        ++stream.total;
        check(rec.logTime >= lastTime, `log time ${rec.logTime} before ${lastTime}`);
        lastTime = rec.logTime;
        const enc = stream.channels.get(rec.channelId)?.messageEncoding;
        if (enc === "json") {
          try {
            JSON.parse(decoder.decode(rec.data));
          } catch (e) {
            check(false, `message ${stream.total} on channel ${rec.channelId}: not JSON (${e.message})`);
          }
        }
        break;
      }
      case "DataEnd":
        stream.dataEnd = rec.dataSectionCrc;
        break;
      default:
        break;
    }
  }
  check(reader.done(), `the stream reader did not reach the trailing magic (${reader.bytesRemaining()} bytes left)`);
} catch (e) {
  check(false, `stream reader: ${e.message}`);
}

// Where Data End starts: the data section's CRC covers every byte before it. The summary starts
// right after Data End (opcode 1 + length 8 + crc 4 bytes).
// --- the indexed reader: footer, summary, its CRC
try {
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable });
  const summaryStart = Number(indexed.footer.summaryStart);
  check(summaryStart > 0, "no summary section (summary_start 0)");
  dataEndOffset = summaryStart - 13;
  check(bytes[dataEndOffset] === 0x0f, `no Data End record right before the summary (byte ${dataEndOffset})`);
  if (stream.dataEnd !== undefined && stream.dataEnd !== 0)
    check(crc32(bytes.subarray(0, dataEndOffset)) === stream.dataEnd, "data section CRC32 differs from Data End's");
  check(stream.dataEnd !== undefined && stream.dataEnd !== 0, "Data End has no CRC");
  check(indexed.footer.summaryCrc !== 0, "the footer has no summary CRC");
  check(indexed.dataSectionCrc === stream.dataEnd, "the indexed reader's data section CRC differs from the stream's");
  const st = indexed.statistics;
  check(st !== undefined, "no Statistics record");
  if (st) {
    check(st.messageCount === BigInt(stream.total), `statistics: ${st.messageCount} messages, the stream held ${stream.total}`);
    check(st.schemaCount === stream.schemas.size, `statistics: ${st.schemaCount} schemas, the stream held ${stream.schemas.size}`);
    check(st.channelCount === stream.channels.size, `statistics: ${st.channelCount} channels, the stream held ${stream.channels.size}`);
    for (const [id] of stream.channels)
      check((st.channelMessageCounts.get(id) ?? 0n) === BigInt(stream.counts.get(id) ?? 0),
            `statistics: channel ${id} has ${st.channelMessageCounts.get(id)} messages, the stream held ${stream.counts.get(id) ?? 0}`);
  }
  // Every message again through the chunk and message indexes (how a viewer seeks), in time order.
  check(indexed.chunkIndexes.length > 0, "no chunk indexes");
  const viaIndex = new Map();
  let total = 0;
  let last = -1n;
  for await (const m of indexed.readMessages()) {
    viaIndex.set(m.channelId, (viaIndex.get(m.channelId) ?? 0) + 1);
    ++total;
    check(m.logTime >= last, `indexed read: log time ${m.logTime} before ${last}`);
    last = m.logTime;
  }
  check(total === stream.total, `indexed read: ${total} messages, the stream held ${stream.total}`);
  for (const [id] of stream.channels)
    check((viaIndex.get(id) ?? 0) === (stream.counts.get(id) ?? 0),
          `indexed read: channel ${id} has ${viaIndex.get(id) ?? 0} messages, the stream held ${stream.counts.get(id) ?? 0}`);
  check(indexed.channelsById.size === stream.channels.size, "the summary's channels differ from the data section's");
  for (const [id, c] of stream.channels) {
    const s = indexed.channelsById.get(id);
    check(s !== undefined && s.topic === c.topic && s.schemaId === c.schemaId && s.messageEncoding === c.messageEncoding,
          `the summary's channel ${id} differs from the data section's`);
  }
  check(indexed.schemasById.size === stream.schemas.size, "the summary's schemas differ from the data section's");
  for (const [id, s] of stream.schemas) {
    const t = indexed.schemasById.get(id);
    check(t !== undefined && t.name === s.name && Buffer.compare(Buffer.from(t.data), Buffer.from(s.data)) === 0,
          `the summary's schema ${id} differs from the data section's`);
    if (s.encoding === "jsonschema") {
      try {
        JSON.parse(new TextDecoder().decode(s.data));
      } catch (e) {
        check(false, `schema ${id} (${s.name}): not JSON (${e.message})`);
      }
    }
  }
} catch (e) {
  check(false, `indexed reader: ${e.message}`);
}

for (const [id, s] of stream.schemas) console.log(`schema ${id} ${s.name} ${s.encoding}`);
for (const [id, c] of stream.channels)
  console.log(`channel ${id} ${c.topic} ${stream.schemas.get(c.schemaId)?.name ?? "-"} ${c.messageEncoding} ${stream.counts.get(id) ?? 0}`);
console.log(`messages ${stream.total}`);
if (failures.length) {
  for (const f of failures) console.error(`mcap-core: FAILED: ${f}`);
  process.exit(1);
}
console.log("mcap-core: ok");
