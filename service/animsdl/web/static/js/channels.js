// The channels of a parsed file in the order /v1/evaluate samples them (IK handles first, then
// the hierarchy depth-first, which is the document's order), each with its key
// "<node>/<channel>", and the batches they are sampled in: a big file's plots are asked for a
// few nodes at a time, as they come into view, rather than all at once.

// A batch holds at most this many channels, and its node ids at most this many characters (the
// ids go in the query string, and a deep node's id runs to hundreds of characters).
const BATCH_CHANNELS = 48;
const BATCH_ID_CHARS = 3000;

export function channelsOf(doc) {
  const found = [];
  for (const handle of doc.ik) {
    for (const c of handle.channels) found.push({ key: `${handle.id}/${c.channel}`, node: handle.id, name: handle.id, ...c });
  }
  for (const node of doc.hierarchy) {
    for (const c of node.channels) found.push({ key: `${node.id}/${c.channel}`, node: node.id, name: node.name, ...c });
  }
  return found;
}

// Consecutive channels grouped by node into batches: [{ nodes: [id...], channels: [...] }].
// A single batch asks for no node at all (everything, as a small file is sampled).
export function batches(channels) {
  const made = [];
  let current = null;
  for (const c of channels) {
    const fresh = !current || !current.nodes.includes(c.node);
    if (fresh && current && (current.channels.length >= BATCH_CHANNELS || current.chars + c.node.length > BATCH_ID_CHARS)) current = null;
    if (!current) { current = { nodes: [], channels: [], chars: 0 }; made.push(current); }
    if (fresh) { current.nodes.push(c.node); current.chars += c.node.length; }
    current.channels.push(c);
  }
  if (made.length === 1) made[0].nodes = [];
  return made;
}
