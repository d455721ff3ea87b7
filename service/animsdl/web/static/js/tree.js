// The hierarchy tree of a parsed file: IK handles, then the DAG nodes with the channels each
// writes, each channel linked to its plot. The document lists the nodes flat, in document
// order, each naming its parent; the tree nests them again in one pass, NESTED levels deep: the
// nodes below that level are listed in document order in the list of their ancestor at that
// level, each saying its level (a file 1,000 levels deep then stays as wide as the page, and
// Chromium does not give up on nesting thousands of elements deep). Levels from OPEN down start
// folded. A node is labelled by its name or the last part of its id, the whole id in its
// tooltip. describe() words an action with its time warps (already flat: the last is applied
// first); the plots caption with it too.

import { el, plotId, shortLabel } from "./dom.js";

const NESTED = 12;
const OPEN = 3;

function named(ref) {
  return `${ref.name}${ref.axis ? ` [${ref.axis}]` : ""}`;
}

export function describe(action) {
  const warps = action.warps.length ? ` (${action.warps.map(named).join(", ")})` : "";
  return `${named(action)}${warps}`;
}

function channelList(entry, owner, channels) {
  if (!channels.length) return null;
  return el("ul", { class: "channels" }, ...channels.map((c) =>
    el("li", { "data-channel": c.channel },
      el("a", { href: `#${plotId(entry, `${owner}/${c.channel}`)}`, class: "to-plot", title: `The plot of ${c.channel}` }, el("strong", { text: c.channel })),
      ` ← ${describe(c.action)}`,
      c.errors.length ? el("span", { class: "broken", text: `  not evaluated: ${c.errors.join(", ")}` }) : null)));
}

function treeNode(entry, node) {
  const args = node.arguments.length ? ` (${node.arguments.join(", ")})` : "";
  const type = node.item_type ? `${node.item_type}${node.item_type === "Dag Node" ? "" : args}` : "placeholder";
  const level = node.depth >= NESTED ? el("span", { class: "level", text: `level ${node.depth}` }) : null;
  return el("li", { "data-node": node.id },
    el("details", { open: node.depth < OPEN },
      el("summary", {}, level, level ? " " : null,
        el("span", { class: node.name ? "id named" : "id", title: node.id, text: shortLabel(node.id, node.name) }), " ",
        el("span", { class: node.item_type ? "type" : "placeholder", text: type })),
      channelList(entry, node.id, node.channels)));
}

// Nests the flat list: a node's parent comes before it, so the list it goes in already exists;
// below NESTED levels, a node's children go in the list the node itself is in, right after it.
function nodeTree(entry, nodes) {
  const top = el("ul", { class: "tree", "aria-label": "Hierarchy" });
  const lists = new Map();
  for (const node of nodes) {
    const item = treeNode(entry, node);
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

function folding(root) {
  const all = (open) => () => { for (const details of root.querySelectorAll("details")) details.open = open; };
  return el("div", { class: "tree-tools" },
    el("button", { type: "button", class: "expand", onclick: all(true) }, "Expand all"),
    el("button", { type: "button", class: "collapse", onclick: all(false) }, "Collapse all"));
}

// `valid` is the verdict of the report: a file with errors is told apart from a library.
export function hierarchy(entry, doc, valid) {
  const parts = [];
  if (doc.ik.length) {
    parts.push(el("ul", { class: "tree ik", "aria-label": "IK handles" }, ...doc.ik.map((h) =>
      el("li", { "data-ik": h.id },
        el("details", { open: true },
          el("summary", {}, el("span", { class: "id", text: h.id }), ` IK ${h.solver ?? "?"} ${h.handle ?? ""}`),
          channelList(entry, h.id, h.channels))))));
  }
  if (doc.hierarchy.length) parts.push(nodeTree(entry, doc.hierarchy));
  if (!parts.length) {
    const text = !valid ? "No hierarchy could be read: the file has errors."
      : doc.actions.length || doc.curves.length ? "No hierarchy: this file is a library of actions."
        : "No hierarchy and no action: the file declares nothing to animate.";
    return el("p", { class: "empty", text });
  }
  const root = el("div", { class: "hierarchy" }, ...parts);
  return el("div", {},
    valid ? null : el("p", { class: "hint", text: "The file has errors: this is what could be read of its hierarchy." }),
    doc.hierarchy.some((n) => n.depth >= OPEN) ? folding(root) : null, root);
}
