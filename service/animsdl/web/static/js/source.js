// The source view of a file: every line reachable, however many (only the lines in sight are in
// the document, drawn again as the view scrolls: a file of 300,000 lines costs a screenful of
// elements; past MAX_PX of text the scroll bar is scaled), numbered, with single-line
// diagnostics highlighted. show() scrolls it to a line and
// column, horizontally too, and marks the line.

import { el } from "./dom.js";

// Must match `.source .line` in app.css (line-height in px): lines are placed by arithmetic.
const LINE_PX = 20;
const AROUND = 30;
// The scroll height past which the view scales (one pixel of scroll then moves more than one
// pixel of text): Chromium's renderer dies laying out an element millions of pixels tall.
const MAX_PX = 100000;

export function lineId(entry, line) {
  return `f${entry.index}-line-${line}`;
}

// The line's text with the part of `range` on it wrapped in a .hit span. Columns count Unicode
// code points, as the report does.
export function highlighted(text, line, range) {
  const chars = Array.from(text);
  const from = line === range.start.line ? range.start.column - 1 : 0;
  const to = line === range.end.line ? range.end.column - 1 : chars.length;
  if (to <= from) return [document.createTextNode(text)];
  return [
    document.createTextNode(chars.slice(0, from).join("")),
    el("span", { class: "hit", text: chars.slice(from, to).join("") }),
    document.createTextNode(chars.slice(to).join("")),
  ];
}

export function sourceView(entry, diagnostics) {
  const hits = new Map();
  for (const d of diagnostics) {
    if (d.range.start.line === d.range.end.line && !hits.has(d.range.start.line)) hits.set(d.range.start.line, d.range);
  }
  const lines = entry.lines;
  const digits = String(lines.length).length;
  let widest = 0;
  for (const text of lines) widest = Math.max(widest, text.length);
  const view = el("div", { class: "source", tabindex: "0", role: "region", "aria-label": `Source of ${entry.path}, ${lines.length} lines` });
  view.style.setProperty("--digits", `${digits + 1}ch`);
  const sizer = el("div", { class: "sizer" });
  const total = lines.length * LINE_PX;
  const sized = Math.min(total, MAX_PX);
  sizer.style.height = `${sized}px`;
  sizer.style.width = `calc(${widest + digits + 3}ch + 1.4rem)`;
  const shown = el("div", { class: "window" });
  sizer.append(shown);
  view.append(sizer);
  const state = { first: -1, last: -1, marked: null };

  function line(number) {
    const text = lines[number - 1];
    const content = hits.has(number) ? highlighted(text, number, hits.get(number)) : [text];
    return el("span", { class: number === state.marked ? "line marked" : "line", id: lineId(entry, number), "data-line": number },
      el("span", { class: "number", text: String(number) }), ...content);
  }

  // The text's own position at the view's top: scrollTop itself unless the view is scaled.
  // Text pixels per scroll pixel: 1 unless scaled, then so that the ends of both meet.
  const ratio = () => (sized > view.clientHeight ? Math.max(1, (total - view.clientHeight) / (sized - view.clientHeight)) : 1);
  const textTop = () => view.scrollTop * ratio();

  function draw(force = false) {
    const height = view.clientHeight || 24 * LINE_PX;
    const top = textTop();
    const first = Math.max(1, Math.floor(top / LINE_PX) + 1 - AROUND);
    const last = Math.min(lines.length, Math.ceil((top + height) / LINE_PX) + AROUND);
    if (!force && first === state.first && last === state.last && sized === total) return;
    state.first = first;
    state.last = last;
    // Where line `first` goes in the sizer so that the line at `top` is at the view's top.
    shown.style.transform = `translateY(${view.scrollTop - (top - (first - 1) * LINE_PX)}px)`;
    const made = [];
    for (let number = first; number <= last; number += 1) made.push(line(number));
    shown.replaceChildren(...made);
  }

  view.addEventListener("scroll", () => draw(), { passive: true });
  // Drawn once it has a size (it is built before it is in the page).
  requestAnimationFrame(() => draw(true));

  // Scrolls the view (and the page, as little as needed) to `number`, with `column` in sight.
  view.show = (number, column = 1) => {
    state.marked = number;
    view.scrollIntoView({ block: "nearest" });
    view.scrollTop = Math.max(0, (number - 1) * LINE_PX - view.clientHeight / 2 + LINE_PX / 2) / ratio();
    draw(true);
    const target = document.getElementById(lineId(entry, number));
    const gutter = target?.querySelector(".number")?.offsetWidth ?? 0;
    const ch = target ? charWidth(target) : 8;
    view.scrollLeft = Math.max(0, gutter + (column - 1) * ch - view.clientWidth / 3);
  };
  return view;
}

function charWidth(line) {
  const probe = el("span", { text: "0".repeat(10), "aria-hidden": "true" });
  probe.style.position = "absolute";
  probe.style.visibility = "hidden";
  line.append(probe);
  const width = probe.getBoundingClientRect().width / 10;
  probe.remove();
  return width || 8;
}
