// Opens an MCAP file with the official reader (@mcap/core, zstd through
// @mcap/support) and decodes every "cdr" message with Foxglove's OMG IDL
// parser and CDR decoder, as Foxglove does for schema encoding "omgidl".
// Prints one JSON document: channels and the decoded messages in log-time
// order. 64-bit integers are printed as decimal strings (they are BigInts).
// Usage: node decode.mjs FILE.mcap
import { open } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const file = process.argv[2];
if (!file) {
  console.error("usage: node decode.mjs FILE.mcap");
  process.exit(2);
}
const handle = await open(file, "r");
const readable = {
  size: async () => BigInt((await handle.stat()).size),
  read: async (offset, size) => {
    const buffer = new Uint8Array(Number(size));
    const { bytesRead } = await handle.read(buffer, 0, Number(size), Number(offset));
    if (bytesRead !== Number(size)) throw new Error(`short read at ${offset}`);
    return buffer;
  },
};
const reader = await McapIndexedReader.Initialize({
  readable,
  decompressHandlers: await loadDecompressHandlers(),
});

const decoders = new Map();
const channels = [];
for (const channel of reader.channelsById.values()) {
  const schema = reader.schemasById.get(channel.schemaId);
  channels.push({
    topic: channel.topic,
    messageEncoding: channel.messageEncoding,
    metadata: Object.fromEntries(channel.metadata),
    schemaName: schema?.name,
    schemaEncoding: schema?.encoding,
  });
  if (channel.messageEncoding !== "cdr" || schema?.encoding !== "omgidl") continue;
  const definitions = parseIDL(new TextDecoder().decode(schema.data));
  decoders.set(channel.id, new MessageReader(schema.name, definitions));
}

const messages = [];
for await (const message of reader.readMessages()) {
  const decoder = decoders.get(message.channelId);
  if (!decoder) continue;
  messages.push({
    topic: reader.channelsById.get(message.channelId).topic,
    sequence: message.sequence,
    logTime: message.logTime,
    publishTime: message.publishTime,
    message: decoder.readMessage(message.data),
  });
}
await handle.close();

const json = JSON.stringify({ channels, messages }, (key, value) => {
  if (typeof value === "bigint") return value.toString();
  if (ArrayBuffer.isView(value)) return Array.from(value, (v) => (typeof v === "bigint" ? v.toString() : v));
  return value;
});
process.stdout.write(json + "\n");
