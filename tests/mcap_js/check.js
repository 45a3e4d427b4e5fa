// Reads an MCAP file with the official TypeScript reader (@mcap/core), both indexed (through the
// summary) and streamed (record by record), and prints what it found as JSON on stdout:
// { library, profile, schemas: [{id,name,encoding}], channels: [{id,topic,schemaId,messageEncoding}],
//   counts: {topic: n}, streamCounts: {topic: n}, statistics: {...}, metadata: [names] }.
// Usage: node check.js FILE.mcap
"use strict";
const fs = require("node:fs/promises");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");

async function main() {
  const file = process.argv[2];
  if (!file) throw new Error("usage: node check.js FILE.mcap");
  const decompressHandlers = await loadDecompressHandlers();
  const fh = await fs.open(file, "r");
  const size = BigInt((await fh.stat()).size);
  const readable = {
    size: async () => size,
    read: async (offset, length) => {
      const buf = Buffer.alloc(Number(length));
      await fh.read(buf, 0, Number(length), Number(offset));
      return new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength);
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const out = {
    library: reader.header.library,
    profile: reader.header.profile,
    schemas: [...reader.schemasById.values()].map((s) => ({ id: s.id, name: s.name, encoding: s.encoding, size: s.data.length })),
    channels: [...reader.channelsById.values()].map((c) => ({
      id: c.id, topic: c.topic, schemaId: c.schemaId, messageEncoding: c.messageEncoding,
    })),
    counts: {},
    streamCounts: {},
    statistics: reader.statistics
      ? { messageCount: Number(reader.statistics.messageCount), chunkCount: reader.statistics.chunkCount,
          channelCount: reader.statistics.channelCount }
      : null,
    chunkIndexes: reader.chunkIndexes.length,
    metadata: [...reader.metadataIndexes].map((m) => m.name),
  };
  for await (const msg of reader.readMessages()) {
    const topic = reader.channelsById.get(msg.channelId).topic;
    out.counts[topic] = (out.counts[topic] || 0) + 1;
  }
  await fh.close();

  // The streaming reader checks every record's framing and the chunk CRCs.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(await fs.readFile(file));
  const topics = new Map();
  for (let rec; (rec = stream.nextRecord()); ) {
    if (rec.type === "Channel") topics.set(rec.id, rec.topic);
    if (rec.type === "Message") {
      const t = topics.get(rec.channelId);
      out.streamCounts[t] = (out.streamCounts[t] || 0) + 1;
    }
  }
  if (!stream.done()) throw new Error("stream reader did not reach the end of the file");
  process.stdout.write(JSON.stringify(out, null, 1) + "\n");
}

main().catch((e) => {
  process.stderr.write(`check.js: ${e && e.stack ? e.stack : e}\n`);
  process.exit(1);
});
