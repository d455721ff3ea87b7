// The hierarchy tree of a parsed file: IK handles, then the DAG nodes with the channels each
// writes. describe() words an action with its time warps; the plots caption with it too.

import { el } from "./dom.js";

export function describe(action) {
  const axis = action.axis ? ` [${action.axis}]` : "";
  const warps = action.warps.length ? ` (${action.warps.map(describe).join(", ")})` : "";
  return `${action.name}${axis}${warps}`;
}

function channelList(channels) {
  if (!channels.length) return null;
  return el("ul", { class: "channels" }, ...channels.map((c) =>
    el("li", { "data-channel": c.channel },
      el("strong", { text: c.channel }), ` ← ${describe(c.action)}`,
      c.errors.length ? el("span", { class: "broken", text: `  not evaluated: ${c.errors.join(", ")}` }) : null)));
}

function treeNode(node) {
  const args = node.arguments.length ? ` (${node.arguments.join(", ")})` : "";
  const label = node.item_type ? `${node.item_type}${node.name ? ` ${node.name}` : ""}${node.item_type === "Dag Node" ? "" : args}` : "placeholder";
  return el("li", { "data-node": node.id },
    el("details", { open: true },
      el("summary", {}, el("span", { class: "id", text: node.id }), " ", el("span", { class: node.item_type ? "type" : "placeholder", text: label })),
      channelList(node.channels),
      node.children.length ? el("ul", {}, ...node.children.map(treeNode)) : null));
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
  if (doc.hierarchy.length) parts.push(el("ul", { class: "tree", "aria-label": "Hierarchy" }, ...doc.hierarchy.map(treeNode)));
  if (!parts.length) return el("p", { class: "empty", text: "No hierarchy: this file is a library of actions." });
  return el("div", {}, ...parts);
}
