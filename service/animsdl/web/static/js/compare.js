// Comparing two versions of a file (/v1/diff, old and new parts): what changed, as the diff
// document says it (actions, nodes, channels), and for each channel whose values changed, both
// curves overlaid on one plot over the range the diff compared (each side sampled by
// /v1/evaluate for that node and channel alone). A file with errors is answered with both
// reports: their diagnostics are listed. A newer comparison aborts the older one.

import { RequestFailed, json, post } from "./api.js";
import { el, plural, setStatus, shortLabel } from "./dom.js";
import { chart, number, unitOf } from "./plots.js";

const SAMPLES = 400;
// Overlaid plots drawn at most; the other changed channels are listed with their difference.
const MAX_OVERLAYS = 24;

function picked(input) {
  const file = input.files[0];
  return file ? { path: file.name, blob: file } : null;
}

function rejection(body) {
  const lines = [];
  for (const [side, report] of [["old", body.old], ["new", body.new]]) {
    for (const file of report.files) {
      for (const d of file.diagnostics.filter((x) => x.severity === "error")) {
        lines.push(el("li", {}, `${side} ${file.path}, line ${d.range.start.line}: `, el("a", { href: d.url, text: d.code }), ` ${d.message}`));
      }
    }
  }
  return el("div", { class: "problem", role: "alert" },
    el("p", { text: "These files cannot be compared: a file has errors." }), el("ul", {}, ...lines));
}

function changeList(title, items, word) {
  if (!items.length) return null;
  return el("section", { class: "part" }, el("h2", { class: "minor", text: `${title} (${items.length})` }),
    el("ul", { class: `changes ${title.toLowerCase()}` }, ...items.map(word)));
}

function channelWords(c) {
  const where = `${shortLabel(c.node, c.name)} · ${c.channel}`;
  if (c.change === "values") {
    return c.max_difference === null ? `${where}: undefined on the ${c.undefined} side`
      : `${where}: values differ by up to ${number(c.max_difference)} at frame ${number(c.at_time)}`;
  }
  if (c.change === "retargeted") return `${where}: ${c.old_action} → ${c.new_action}${c.max_difference !== null ? `, up to ${number(c.max_difference)} at frame ${number(c.at_time)}` : ""}`;
  return `${where}: ${c.change}`;
}

async function overlay(box, c, range, sides, signal) {
  const ask = (node) => ({ start: range[0], end: range[1], count: range[1] > range[0] ? SAMPLES : 1, node, channel: c.channel });
  const [old, fresh] = await Promise.all([
    post("/v1/evaluate", [["file", sides.old]], ask(c.old_node ?? c.node), signal).then(json),
    post("/v1/evaluate", [["file", sides.new]], ask(c.node), signal).then(json),
  ]);
  const readout = el("output", { class: "readout", id: `compare-readout-${box.dataset.index}`, text: "Point at the plot, or focus it and use the arrow keys." });
  box.append(readout);
  box.tabIndex = 0;
  box.setAttribute("aria-describedby", readout.id);
  const series = [
    { label: "old", stroke: "#8a8a99", width: 1.5, dash: [6, 4], spanGaps: true, points: { show: false } },
    { label: "new", stroke: getComputedStyle(document.documentElement).getPropertyValue("--plot").trim(), width: 1.5, spanGaps: true, points: { show: false } },
  ];
  const made = chart(box, [fresh.times, old.channels[0]?.values ?? [], fresh.channels[0]?.values ?? []], series, unitOf(c.channel), readout);
  box.insertBefore(made.root, readout);
}

function shown(doc, sides, signal) {
  const parts = [el("p", { class: "compare-verdict", text: doc.same ? `Nothing differs beyond ${doc.tolerance}: ${doc.old} and ${doc.new} animate the same.` : `${doc.old} → ${doc.new}: changes below.` })];
  for (const file of doc.files) {
    parts.push(changeList("Actions", file.actions, (a) => el("li", { text: `${a.change === "renamed" ? `${a.old_name} → ` : ""}${a.name} (${a.kind}): ${a.change}${a.vertices_changed ? `, ${plural(a.vertices_changed, "vertex")} differ` : ""}` })));
    parts.push(changeList("Nodes", file.nodes, (n) => el("li", { title: n.id, text: `${shortLabel(n.id, n.name)}: ${n.change}` })));
    parts.push(changeList("Channels", file.channels, (c) => el("li", { title: c.node, text: channelWords(c) })));
    const changed = file.channels.filter((c) => (c.change === "values" || c.change === "retargeted") && file.range);
    const boxes = changed.slice(0, MAX_OVERLAYS).map((c, i) => el("figure", { class: "plot overlay", "data-index": i, "data-node": c.node, "data-channel": c.channel, "aria-label": `Old and new ${c.channel} of node ${c.node}` },
      el("figcaption", {}, el("strong", { title: c.node, text: `${shortLabel(c.node, c.name)} · ${c.channel}` }), " old (dashed) and new")));
    if (boxes.length) {
      parts.push(el("section", { class: "part" }, el("h2", { class: "minor", text: "Both curves of each changed channel" }),
        changed.length > boxes.length ? el("p", { class: "hint", text: `The first ${boxes.length} of ${changed.length} changed channels are plotted.` }) : null,
        el("div", { class: "plots-grid" }, ...boxes)));
      boxes.forEach((box, i) => overlay(box, changed[i], file.range, sides, signal).catch((error) => {
        if (!signal.aborted) box.append(el("p", { class: "broken", text: error.message }));
      }));
    }
  }
  return parts.filter(Boolean);
}

export function compare(form, results) {
  let controller = null;
  const status = form.querySelector(".compare-status");
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    const sides = { old: picked(form.elements.old), new: picked(form.elements.new) };
    if (!sides.old || !sides.new) { setStatus(status, "Choose an old and a new version first."); return; }
    controller?.abort();
    controller = new AbortController();
    const { signal } = controller;
    setStatus(status, `Comparing ${sides.old.path} and ${sides.new.path}…`, true);
    results.replaceChildren();
    try {
      const response = await post("/v1/diff", [["old", sides.old], ["new", sides.new]], {}, signal);
      if (response.status === 422) {
        const body = await response.json().catch(() => null);
        if (body?.old && body?.new) {
          results.replaceChildren(rejection(body));
          setStatus(status, "Not compared: a file has errors.");
          return;
        }
        throw new RequestFailed(`${body?.title ?? response.status}: ${body?.detail ?? ""}`);
      }
      const doc = await json(response);
      if (signal.aborted) return;
      results.replaceChildren(...shown(doc, sides, signal));
      setStatus(status, doc.same ? "Compared: the same." : "Compared: they differ.");
    } catch (error) {
      if (signal.aborted) return;
      setStatus(status, error.message);
    }
  });
}
