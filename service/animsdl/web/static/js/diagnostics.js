// A file's diagnostics: severity filters with counts, previous/next (buttons, and the keys p and
// n anywhere in the file's article), and the list in a scroll box of its own, each with its code
// (linked to the URL it carries), position, message, hint and an excerpt scrolled to the error's
// column. Picking one shows its line and column in the source view (source.js).

import { el, plural } from "./dom.js";
import { highlighted } from "./source.js";

const SEVERITIES = ["error", "warning", "info"];
// An excerpt shows at most this many code points of a long line, around the range.
const EXCERPT_BEFORE = 80;
const EXCERPT_AFTER = 160;
// Past this many, the items out of sight are not laid out until scrolled to (content-visibility).
const MANY = 100;

// One line of an excerpt, cut around the range on a long line ("…" where it is cut).
function excerptLine(text, line, range) {
  const chars = Array.from(text);
  if (chars.length <= EXCERPT_BEFORE + EXCERPT_AFTER) return highlighted(text, line, range);
  const at = line === range.start.line ? range.start.column - 1 : 0;
  const from = Math.max(0, at - EXCERPT_BEFORE);
  const to = Math.min(chars.length, at + EXCERPT_AFTER);
  const shift = (position) => (position.line === line ? { ...position, column: position.column - from + (from ? 1 : 0) } : position);
  const cut = `${from ? "…" : ""}${chars.slice(from, to).join("")}${to < chars.length ? "…" : ""}`;
  return highlighted(cut, line, { start: shift(range.start), end: shift(range.end) });
}

// Once in sight, an excerpt scrolls sideways so that its highlighted range shows.
const toColumn = "IntersectionObserver" in window
  ? new IntersectionObserver((seen) => {
    for (const item of seen) {
      if (!item.isIntersecting) continue;
      toColumn.unobserve(item.target);
      const hit = item.target.querySelector(".hit");
      if (hit) item.target.scrollLeft = Math.max(0, hit.offsetLeft - item.target.clientWidth / 3);
    }
  })
  : null;

function excerpt(entry, range) {
  const last = Math.min(range.end.line, range.start.line + 2, entry.lines.length);
  const block = el("pre", { class: "excerpt", tabindex: "0", "aria-label": `Excerpt at line ${range.start.line}` });
  for (let line = range.start.line; line <= Math.max(last, range.start.line); line += 1) {
    const text = entry.lines[line - 1] ?? "";
    block.append(el("span", { class: "number", text: `${line}  ` }), ...excerptLine(text, line, range), "\n");
  }
  toColumn?.observe(block);
  return block;
}

// Whether the keys typed there are text (then n and p are letters, not steps).
function typing(target) {
  if (target.closest("textarea, select, [contenteditable]")) return true;
  return target.tagName === "INPUT" && !["checkbox", "radio", "range", "button", "submit", "file"].includes(target.type);
}

function item(entry, d, show) {
  const { line, column } = d.range.start;
  return el("li", {
    class: `diagnostic ${d.severity}`, "data-code": d.code, "data-line": line, "data-severity": d.severity, tabindex: "-1",
    onclick: (event) => { if (!event.target.closest("a")) show(line, column); },
  },
    el("div", { class: "head" },
      el("span", { class: "severity", text: d.severity }),
      el("a", { href: d.url, text: d.code, title: "What this code means" }),
      el("span", { class: "position", text: `line ${line}, column ${column}` }),
      d.where ? el("span", { class: "where", title: d.where, text: d.where.length > 40 ? `${d.where.slice(0, 18)}…${d.where.slice(-18)}` : d.where }) : null,
      show.enabled ? el("button", { type: "button", class: "goto", text: `Show line ${line}`, "aria-label": `Show line ${line}, column ${column} in the source` }) : null,
    ),
    el("p", { class: "message", text: d.message }),
    d.hint ? el("p", { class: "hint", text: `Hint: ${d.hint}` }) : null,
    entry.lines.length ? excerpt(entry, d.range) : null,
  );
}

// `report` is the file's entry of the validation report; `show(line, column)` shows the source
// (show.enabled is false when there is no source view, for a binary file).
export function diagnostics(entry, report, show) {
  const list = report.diagnostics;
  if (!list.length) return el("p", { class: "empty", text: "No diagnostic: nothing to report in this file." });
  const items = list.map((d) => item(entry, d, show));
  const box = el("ol", { class: list.length > MANY ? "diagnostics many" : "diagnostics", "aria-label": `Diagnostics of ${entry.path}` }, ...items);
  const where = el("span", { class: "where-in", "aria-live": "polite" });
  let current = -1;

  function visible() {
    return items.filter((li) => !li.hidden);
  }
  function step(by) {
    const shown = visible();
    if (!shown.length) { where.textContent = "No diagnostic shown."; return; }
    const at = shown.indexOf(items[current]);
    const next = shown[(at === -1 ? (by > 0 ? 0 : shown.length - 1) : (at + by + shown.length) % shown.length)];
    current = items.indexOf(next);
    for (const li of items) li.classList.toggle("current", li === next);
    next.scrollIntoView({ block: "nearest" });
    next.focus({ preventScroll: true });
    const { line, column } = list[current].range.start;
    if (show.enabled) show(line, column);
    where.textContent = `${(shown.indexOf(next) + 1).toLocaleString("en")} of ${shown.length.toLocaleString("en")}: line ${line}, column ${column}`;
  }

  const counts = new Map(SEVERITIES.map((s) => [s, report.summary[`${s}s`] ?? 0]));
  const filters = SEVERITIES.filter((s) => list.some((d) => d.severity === s)).map((severity) => {
    const toggle = el("input", { type: "checkbox", checked: true, "data-severity": severity,
      onchange: (event) => {
        for (const [i, li] of items.entries()) if (list[i].severity === severity) li.hidden = !event.target.checked;
        where.textContent = `${plural(visible().length, "diagnostic")} shown.`;
      } });
    return el("label", { class: `filter ${severity}` }, toggle, ` ${plural(counts.get(severity), severity)}`);
  });
  const unlisted = report.summary.errors + report.summary.warnings + report.summary.infos - list.length;
  const tools = el("div", { class: "diagnostic-tools", role: "group", "aria-label": "Filter and step through the diagnostics" },
    el("span", { class: "filters" }, ...filters),
    el("button", { type: "button", class: "previous", "aria-keyshortcuts": "p", title: "Previous diagnostic (key p)", onclick: () => step(-1) }, "Previous"),
    el("button", { type: "button", class: "next", "aria-keyshortcuts": "n", title: "Next diagnostic (key n)", onclick: () => step(1) }, "Next"),
    where);
  entry.article.addEventListener("keydown", (event) => {
    if (event.ctrlKey || event.metaKey || event.altKey || typing(event.target)) return;
    if (event.key === "n") { event.preventDefault(); step(1); }
    if (event.key === "p") { event.preventDefault(); step(-1); }
  });
  return el("div", { class: "diagnostics-panel" }, tools,
    unlisted > 0 ? el("p", { class: "hint", text: `${plural(unlisted, "more diagnostic")} counted but not listed (the server lists a bounded number per file).` }) : null,
    box);
}
