// The uPlot plots of a file: one per parameter curve and one per channel, sampled by /v1/evaluate
// with the curve's vertices marked. A plot is drawn when it comes near the view (IntersectionObserver).

import { json, post, sampling } from "./api.js";
import { el } from "./dom.js";
import { describe } from "./tree.js";

function merged(times, values, vertices, start, end) {
  // The sampled curve and its vertices on one x axis: at a vertex time the value is the vertex's.
  const marks = (vertices || []).filter((v) => v.time !== null && v.value !== null && v.time >= start && v.time <= end);
  if (!marks.length) return [times, values];
  const xs = [], line = [], points = [];
  let i = 0, j = 0;
  while (i < times.length || j < marks.length) {
    if (j >= marks.length || (i < times.length && times[i] < marks[j].time)) {
      xs.push(times[i]); line.push(values[i]); points.push(null); i += 1;
    } else if (i < times.length && times[i] === marks[j].time) {
      xs.push(times[i]); line.push(values[i]); points.push(marks[j].value); i += 1; j += 1;
    } else {
      xs.push(marks[j].time); line.push(marks[j].value); points.push(marks[j].value); j += 1;
    }
  }
  return [xs, line, points];
}

const observer = "IntersectionObserver" in window
  ? new IntersectionObserver((seen) => {
    for (const item of seen) {
      if (item.isIntersecting) { observer.unobserve(item.target); item.target.draw(); }
    }
  }, { rootMargin: "400px" })
  : null;

function figure(kind, title, subtitle, data, errors, label) {
  const caption = el("figcaption", {}, el("strong", { text: title }), subtitle ? ` ${subtitle}` : "");
  const box = el("figure", { class: `plot ${kind}`, "data-plot": kind, "data-title": title, role: "group", "aria-label": label }, caption);
  if (!data) {
    box.append(el("p", { class: "broken", text: `Not evaluated: ${errors.join(", ") || "no values"}.` }));
    return box;
  }
  const values = data[1].filter((v) => v !== null);
  box.append(el("p", { class: "visually-hidden", text: values.length ? `From ${Math.min(...values)} to ${Math.max(...values)}.` : "No finite value." }));
  box.draw = () => {
    const width = Math.max(240, box.clientWidth - 12);
    const series = [{ label: "frame" }, { label: "value", stroke: "#2457a6", width: 1.5, spanGaps: true, points: { show: false } }];
    if (data.length > 2) series.push({ label: "vertices", stroke: "#b3261e", fill: "#b3261e", paths: () => null, points: { show: true, size: 6 } });
    const chart = new window.uPlot({
      width, height: 180, scales: { x: { time: false } }, series, legend: { show: false },
      axes: [{ label: "frame", size: 40 }, { size: 64 }], cursor: { drag: { x: true, y: false } },
    }, data, box);
    if ("ResizeObserver" in window) {
      new ResizeObserver(() => chart.setSize({ width: Math.max(240, box.clientWidth - 12), height: 180 })).observe(box);
    }
  };
  return box;
}

function channelsOf(doc) {
  const found = new Map();
  for (const handle of doc.ik) for (const c of handle.channels) found.set(`${handle.id}/${c.channel}`, c);
  for (const node of doc.hierarchy) for (const c of node.channels) found.set(`${node.id}/${c.channel}`, c);
  return found;
}

// Samples the file over `range` (the form's values, see api.sampling) and fills entry.plots.
export async function plot(entry, range) {
  const doc = entry.doc;
  entry.plots.replaceChildren(el("p", { class: "empty", text: "Sampling…" }));
  const asked = { ...sampling(doc, range), actions: "true" };
  let samples;
  try {
    samples = await json(await post("/v1/evaluate", entry, asked));
  } catch (error) {
    entry.plots.replaceChildren(el("p", { class: "problem", role: "alert", text: error.message }));
    return;
  }
  entry.samples = samples;
  const vertices = new Map(doc.actions.filter((a) => a.kind === "parameter_curve").map((a) => [a.name, a.vertices.map((v) => ({ time: v.time, value: v.value }))]));
  const channels = channelsOf(doc);
  const figures = [];
  for (const action of samples.actions) {
    const data = action.values ? merged(samples.times, action.values, vertices.get(action.name), asked.start, asked.end) : null;
    figures.push(figure("action", action.name, "parameter curve", data, action.errors, `Plot of the parameter curve ${action.name}`));
  }
  for (const c of samples.channels) {
    const written = channels.get(`${c.node}/${c.channel}`);
    const direct = written && !written.action.warps.length ? vertices.get(written.action.name) : undefined;
    const data = c.values ? merged(samples.times, c.values, direct, asked.start, asked.end) : null;
    const title = `${c.node}${c.name ? ` ${c.name}` : ""} · ${c.channel}`;
    const figureBox = figure("channel", title, written ? `← ${describe(written.action)}` : "", data, c.errors, `Plot of ${c.channel} of node ${c.node}`);
    figureBox.dataset.node = c.node;
    figureBox.dataset.channel = c.channel;
    figures.push(figureBox);
  }
  entry.plots.replaceChildren(...(figures.length ? figures : [el("p", { class: "empty", text: "Nothing to plot: no channel and no parameter curve." })]));
  for (const box of figures) {
    if (!box.draw) continue;
    if (observer) observer.observe(box); else box.draw();
  }
}
