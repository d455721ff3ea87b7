// A file's diagnostics and its source: the list with excerpts and rule links (the URL each
// diagnostic carries), the numbered source view, and marking a line when one is picked.

import { el } from "./dom.js";

const MAX_SOURCE_LINES = 50000;

function highlighted(lineText, line, range) {
  // Columns count Unicode code points, as the report does.
  const chars = Array.from(lineText);
  const from = line === range.start.line ? range.start.column - 1 : 0;
  const to = line === range.end.line ? range.end.column - 1 : chars.length;
  if (to <= from) return [document.createTextNode(lineText)];
  return [
    document.createTextNode(chars.slice(0, from).join("")),
    el("span", { class: "hit", text: chars.slice(from, to).join("") }),
    document.createTextNode(chars.slice(to).join("")),
  ];
}

function excerpt(entry, range) {
  const last = Math.min(range.end.line, range.start.line + 2, entry.lines.length);
  const block = el("pre", { class: "excerpt" });
  for (let line = range.start.line; line <= Math.max(last, range.start.line); line += 1) {
    const text = entry.lines[line - 1] ?? "";
    block.append(el("span", { class: "number", text: `${line}  ` }), ...highlighted(text, line, range), "\n");
  }
  return block;
}

function lineId(entry, line) {
  return `f${entry.index}-line-${line}`;
}

function mark(entry, line) {
  for (const marked of entry.article.querySelectorAll(".source .line.marked")) marked.classList.remove("marked");
  const target = document.getElementById(lineId(entry, line));
  if (!target) return;
  target.classList.add("marked");
  target.scrollIntoView({ block: "center", behavior: "smooth" });
}

export function diagnostics(entry) {
  const list = entry.doc.diagnostics;
  if (!list.length) return el("p", { class: "empty", text: "No diagnostic: nothing to report in this file." });
  return el("ol", { class: "diagnostics" }, ...list.map((d) => {
    const { line, column } = d.range.start;
    const item = el("li", {
      class: `diagnostic ${d.severity}`, "data-code": d.code, "data-line": line,
      onclick: (event) => { if (!event.target.closest("a")) mark(entry, line); },
    },
      el("div", { class: "head" },
        el("span", { class: "severity", text: d.severity }),
        el("a", { href: d.url, text: d.code, title: "What this code means" }),
        el("span", { class: "position", text: `line ${line}, column ${column}` }),
        d.where ? el("span", { class: "where", text: d.where }) : null,
        el("button", { type: "button", class: "goto", text: `Show line ${line}`, "aria-label": `Show line ${line} in the source` }),
      ),
      el("p", { class: "message", text: d.message }),
      d.hint ? el("p", { class: "hint", text: `Hint: ${d.hint}` }) : null,
      excerpt(entry, d.range),
    );
    return item;
  }));
}

export function source(entry) {
  const hits = new Map();
  for (const d of entry.doc.diagnostics) {
    if (d.range.start.line === d.range.end.line) hits.set(d.range.start.line, d.range);
  }
  const view = el("pre", { class: "source", tabindex: "0", "aria-label": `Source of ${entry.name}` });
  const shown = entry.lines.slice(0, MAX_SOURCE_LINES);
  shown.forEach((text, index) => {
    const line = index + 1;
    const content = hits.has(line) ? highlighted(text, line, hits.get(line)) : [text];
    view.append(el("span", { class: "line", id: lineId(entry, line), "data-line": line }, el("span", { class: "number", text: String(line) }), ...content, "\n"));
  });
  if (entry.lines.length > MAX_SOURCE_LINES) view.append(`… ${entry.lines.length - MAX_SOURCE_LINES} more lines not shown\n`);
  return view;
}
