// The hierarchy tree of a parsed file: IK handles, then the DAG nodes with the channels each
// writes. The document lists the nodes flat, in document order, each naming its parent; the
// tree nests them again in one pass, NESTED levels deep: the nodes below that level are listed
// in document order in the list of their ancestor at that level, each saying its level (a file
// 1,000 levels deep then stays as wide as the page, and Chromium does not give up on nesting
// thousands of elements deep). A long id is shortened to its first and last parts, whole in its
// tooltip. describe() words an action with its time warps (already flat: the last is applied
// first); the plots caption with it too.

import { el } from "./dom.js";

const NESTED = 12;
const ID_PARTS = 6;

function named(ref) {
  return `${ref.name}${ref.axis ? ` [${ref.axis}]` : ""}`;
}

export function describe(action) {
  const warps = action.warps.length ? ` (${action.warps.map(named).join(", ")})` : "";
  return `${named(action)}${warps}`;
}

function channelList(channels) {
  if (!channels.length) return null;
  return el("ul", { class: "channels" }, ...channels.map((c) =>
    el("li", { "data-channel": c.channel },
      el("strong", { text: c.channel }), ` ← ${describe(c.action)}`,
      c.errors.length ? el("span", { class: "broken", text: `  not evaluated: ${c.errors.join(", ")}` }) : null)));
}

function shownId(id) {
  const parts = id.split(".");
  if (parts.length <= ID_PARTS) return el("span", { class: "id", text: id });
  const short = [parts[0], "…", ...parts.slice(-(ID_PARTS - 2))].join(".");
  return el("span", { class: "id", title: id, "aria-label": id, text: short });
}

function treeNode(node) {
  const args = node.arguments.length ? ` (${node.arguments.join(", ")})` : "";
  const label = node.item_type ? `${node.item_type}${node.name ? ` ${node.name}` : ""}${node.item_type === "Dag Node" ? "" : args}` : "placeholder";
  const level = node.depth >= NESTED ? el("span", { class: "level", text: `level ${node.depth}` }) : null;
  return el("li", { "data-node": node.id },
    el("details", { open: true },
      el("summary", {}, level, level ? " " : null, shownId(node.id), " ", el("span", { class: node.item_type ? "type" : "placeholder", text: label })),
      channelList(node.channels)));
}

// Nests the flat list: a node's parent comes before it, so the list it goes in already exists;
// below NESTED levels, a node's children go in the list the node itself is in, right after it.
function nodeTree(nodes) {
  const top = el("ul", { class: "tree", "aria-label": "Hierarchy" });
  const lists = new Map();
  for (const node of nodes) {
    const item = treeNode(node);
    const into = lists.get(node.parent) ?? top;
    into.append(item);
    if (!node.children.length) continue;
    if (node.depth < NESTED) {
      const list = el("ul");
      item.firstChild.append(list);
      lists.set(node.id, list);
    } else {
      lists.set(node.id, into);
    }
  }
  return top;
}

export function hierarchy(doc) {
  const parts = [];
  if (doc.ik.length) {
    parts.push(el("ul", { class: "tree ik", "aria-label": "IK handles" }, ...doc.ik.map((h) =>
      el("li", { "data-ik": h.id },
        el("details", { open: true },
          el("summary", {}, el("span", { class: "id", text: h.id }), ` IK ${h.solver ?? "?"} ${h.handle ?? ""}`),
          channelList(h.channels))))));
  }
  if (doc.hierarchy.length) parts.push(nodeTree(doc.hierarchy));
  if (!parts.length) return el("p", { class: "empty", text: "No hierarchy: this file is a library of actions." });
  return el("div", {}, ...parts);
}
