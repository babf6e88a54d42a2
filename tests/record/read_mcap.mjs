// Reads an MCAP file with @mcap/core, the format's reference reader.
//   node read_mcap.mjs FILE            indexed read (the summary, then every message)
//   node read_mcap.mjs FILE --stream   streaming read (what survives a cut-short file)
// Prints one JSON object: schemas (name, encoding), channels (topic, schema,
// message encoding, count), and the total; exits 1 if the reader fails.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { open, readFile } from "node:fs/promises";

const [file, mode] = process.argv.slice(2);
try {
  const out = { schemas: {}, channels: {}, messages: 0 };
  if (mode === "--stream") {
    const reader = new McapStreamReader({ validateCrcs: true });
    reader.append(await readFile(file));
    const topics = new Map();
    for (let r; (r = reader.nextRecord()); ) {
      if (r.type === "Schema") out.schemas[r.name] = r.encoding;
      if (r.type === "Channel") topics.set(r.id, r);
      if (r.type === "Message") {
        const c = topics.get(r.channelId);
        const e = (out.channels[c.topic] ??= { messages: 0, encoding: c.messageEncoding, schema: c.schemaId });
        e.messages++;
        out.messages++;
      }
    }
    out.complete = reader.done();
  } else {
    const fh = await open(file, "r");
    const readable = {
      size: async () => BigInt((await fh.stat()).size),
      read: async (offset, length) => {
        const buf = new Uint8Array(Number(length));
        await fh.read(buf, 0, Number(length), Number(offset));
        return buf;
      },
    };
    const reader = await McapIndexedReader.Initialize({ readable });
    for (const s of reader.schemasById.values()) out.schemas[s.name] = s.encoding;
    for (const c of reader.channelsById.values()) out.channels[c.topic] = { messages: 0, encoding: c.messageEncoding, schema: reader.schemasById.get(c.schemaId)?.name };
    for await (const m of reader.readMessages()) {
      out.channels[reader.channelsById.get(m.channelId).topic].messages++;
      out.messages++;
    }
    out.statistics_messages = Number(reader.statistics?.messageCount ?? -1);
    out.chunks = reader.chunkIndexes.length;
    await fh.close();
  }
  console.log(JSON.stringify(out));
} catch (e) {
  console.error(`read_mcap: ${file}: ${e.message}`);
  process.exit(1);
}
