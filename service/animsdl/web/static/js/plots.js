// The uPlot plots of a file: one per channel, and one per parameter curve on its own (up to
// MAX_ACTION_PLOTS), sampled by /v1/evaluate with the curve's vertices marked. A plot is drawn
// when it comes near the view, and a big file's channels are sampled a batch of nodes at a time
// as their plots come near (channels.js), so the first plots do not wait for the last; the
// plots themselves are made a slice at a time, for the same reason.
//
// Reading a plot: the cursor shows the frame and value under the pointer, and from the
// keyboard (the plot takes focus; arrow keys move the cursor a sample, Page Up/Down ten, Home
// and End to the ends). Axes are labelled with their units: frames, and degrees for rotations.
// A frame scrubber under the plots gives every sampled channel's value at one frame, in a table.

import { json, post, sampling } from "./api.js";
import { batches, channelsOf } from "./channels.js";
import { el, plotId, plural, shortLabel } from "./dom.js";
import { describe } from "./tree.js";

const MAX_ACTION_PLOTS = 200;
const HEIGHT = 180;
const MANY_PLOTS = 12;
// Plots made in one task (see plot()).
const SLICE = 120;

export function number(value) {
  return value === null || value === undefined ? "undefined" : String(Number(value.toPrecision(6)));
}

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

function colour(name) {
  return getComputedStyle(document.documentElement).getPropertyValue(name).trim() || "#444";
}

// The unit of a channel's values, for the y axis.
export function unitOf(channel) {
  return /Rotate/.test(channel) ? "degrees" : "value";
}

// A uPlot chart in `box` with a readout and keyboard cursor; `series` are [{ label, stroke, dash }]
// after the x series, `data` uPlot's columns. Returns the chart.
export function chart(box, data, series, yLabel, readout) {
  const ink = colour("--ink");
  const grid = colour("--line");
  const axis = { stroke: ink, grid: { stroke: grid, width: 1 }, ticks: { stroke: grid, width: 1 } };
  const width = () => Math.max(240, box.clientWidth - 12);
  const made = new window.uPlot({
    width: width(), height: HEIGHT, scales: { x: { time: false } }, legend: { show: false },
    series: [{ label: "frame" }, ...series],
    axes: [{ ...axis, label: "frame", size: 40, labelSize: 18 }, { ...axis, label: yLabel, size: 64, labelSize: 18 }],
    cursor: { drag: { x: true, y: false } },
    hooks: {
      setCursor: [(u) => {
        const i = u.cursor.idx;
        if (i === null || i === undefined) return;
        const shown = series.map((s, k) => [s, u.data[k + 1][i]]).filter(([s, v]) => !(s.marks && v === null));
        readout.textContent = `frame ${number(u.data[0][i])}: ${shown.map(([s, v]) => `${s.label} ${number(v)}`).join(", ")}`;
      }],
    },
  }, data, box);
  box.addEventListener("keydown", (event) => {
    // A chart drawn again (its vertex marks come later, see withVertices) leaves this one's
    // listener behind: only the box's current chart moves.
    if (box.chart && box.chart !== made) return;
    const steps = { ArrowRight: 1, ArrowLeft: -1, ArrowUp: 1, ArrowDown: -1, PageUp: 10, PageDown: -10 };
    const xs = made.data[0];
    let i = made.cursor.idx ?? -1;
    if (event.key in steps) i = Math.min(xs.length - 1, Math.max(0, (i === -1 ? 0 : i + steps[event.key])));
    else if (event.key === "Home") i = 0;
    else if (event.key === "End") i = xs.length - 1;
    else return;
    event.preventDefault();
    moveTo(made, i);
  });
  if ("ResizeObserver" in window) {
    made.resizer = new ResizeObserver(() => made.setSize({ width: width(), height: HEIGHT }));
    made.resizer.observe(box);
  }
  return made;
}

function moveTo(u, i) {
  const y = u.data[1][i];
  u.setCursor({ left: u.valToPos(u.data[0][i], "x"), top: y === null ? 0 : u.valToPos(y, "y") });
}

// Moves a chart's cursor to the sample nearest `time`.
function cursorAt(u, time) {
  const xs = u.data[0];
  let best = 0;
  for (let i = 1; i < xs.length; i += 1) if (Math.abs(xs[i] - time) < Math.abs(xs[best] - time)) best = i;
  moveTo(u, best);
}

let readouts = 0;

function figure(entry, kind, key, title, fullTitle, subtitle, label, unit) {
  const caption = el("figcaption", {}, el("strong", { text: title, title: fullTitle }), subtitle ? ` ${subtitle}` : "");
  readouts += 1;
  const readout = el("output", { class: "readout", id: `f${entry.index}-readout-${readouts}`, text: "Point at the plot, or focus it and use the arrow keys." });
  const box = el("figure", {
    class: `plot ${kind}`, "data-plot": kind, "data-title": fullTitle, "aria-label": label,
    id: key ? plotId(entry, key) : undefined,
  }, caption, el("p", { class: "empty waiting", text: "Waiting for its samples…" }), readout);
  box.unit = unit;
  box.readout = readout;
  return box;
}

function fill(box, data, errors) {
  box.querySelector(".waiting")?.remove();
  if (!data) {
    box.insertBefore(el("p", { class: "broken", text: `Not evaluated: ${errors?.join(", ") || "no values"}.` }), box.readout);
    box.readout.remove();
    return;
  }
  const values = data[1].filter((v) => v !== null);
  let low = Infinity, high = -Infinity;
  for (const v of values) { low = Math.min(low, v); high = Math.max(high, v); }
  const frames = `frames ${number(data[0][0])} to ${number(data[0][data[0].length - 1])}`;
  box.insertBefore(el("p", { class: "visually-hidden summary", text: values.length ? `Over ${frames}, ${box.unit} from ${number(low)} to ${number(high)}.` : `No finite value over ${frames}.` }), box.readout);
  box.data = data;
}

function draw(box) {
  if (box.chart || !box.data) return;
  box.tabIndex = 0;
  box.setAttribute("aria-describedby", box.readout.id);
  const series = [{ label: "value", stroke: colour("--plot"), width: 1.5, spanGaps: true, points: { show: false } }];
  if (box.data.length > 2) series.push({ label: "vertex", marks: true, stroke: colour("--error"), fill: colour("--error"), paths: () => null, points: { show: true, size: 6 } });
  box.chart = chart(box, box.data, series, box.unit, box.readout);
  box.insertBefore(box.chart.root, box.readout);
}

function scrubber(entry, values, times, rows) {
  const slider = el("input", { type: "range", id: `f${entry.index}-frame`, min: "0", max: String(times.length - 1), value: "0", step: "1" });
  const shown = el("output", { for: slider.id, class: "frame" });
  const body = el("tbody");
  const cells = new Map();
  for (const row of rows) {
    const cell = el("td", { class: "value", text: "…" });
    cells.set(row.key, cell);
    body.append(el("tr", { "data-key": row.key }, el("th", { scope: "row", title: row.node, text: shortLabel(row.node, row.name) }), el("td", { text: row.label }), cell));
  }
  const update = () => {
    const i = Number(slider.value);
    shown.textContent = `frame ${number(times[i])}`;
    for (const [key, cell] of cells) {
      const sampled = values.get(key);
      cell.textContent = sampled === undefined ? "not sampled yet" : sampled === null ? "not evaluated" : number(sampled[i]);
    }
    for (const box of entry.plots.querySelectorAll("figure.plot")) if (box.chart) cursorAt(box.chart, times[i]);
  };
  slider.addEventListener("input", update);
  const panel = el("div", { class: "scrubber" },
    el("label", { for: slider.id, text: "Frame" }), slider, shown,
    el("div", { class: "table-box", tabindex: "0", role: "region", "aria-label": "Every channel's value at the frame" },
      el("table", { class: "at-frame" }, el("caption", { text: "Every channel's value at the frame chosen" }),
        el("thead", {}, el("tr", {}, el("th", { scope: "col", text: "node" }), el("th", { scope: "col", text: "channel" }), el("th", { scope: "col", text: "value" }))),
        body)));
  panel.update = update;
  return panel;
}

function verticesOf(doc) {
  return new Map(doc.actions.filter((a) => a.kind === "parameter_curve").map((a) => [a.name, a.vertices]));
}

// The whole model of a file whose plots were made from its first model (no vertices): its
// current plots get their vertex marks.
export function markVertices(entry, whole) {
  entry.plotting?.withVertices(whole);
}

// Samples the file over `range` (checked by range.js) and fills entry.plots; `parts` are the
// multipart parts of the file with its includes, `signal` the check's.
export async function plot(entry, range, parts, signal) {
  const doc = entry.doc;
  entry.observer?.disconnect();
  for (const old of entry.plots.querySelectorAll("figure.plot")) old.chart?.resizer?.disconnect();
  const asked = sampling(doc, range);
  if (asked.error) {
    entry.plots.replaceChildren(el("p", { class: "problem", role: "alert", text: asked.error }));
    return;
  }
  const channels = channelsOf(doc);
  const curves = doc.actions.filter((a) => a.kind === "parameter_curve");
  const withActions = curves.length <= MAX_ACTION_PLOTS;
  // The vertices as the document has them (time and value are what merged() reads): copying
  // them would make a million objects for a big file before its first plot. A first model
  // comes without them (app.js): withVertices() below marks them when the whole one comes.
  let vertices = verticesOf(doc);
  const groups = batches(channels);
  // This plotting's own state: answers of an older plotting of the file (a range asked before)
  // find themselves superseded and change nothing.
  const token = {
    // The whole model's vertices: the plots already filled are filled again with their marks
    // (and drawn again if drawn); those not made yet are made with them.
    withVertices: (whole) => {
      vertices = verticesOf(whole);
      const filled = [...byKey].map(([key, box]) => [box, answered.get(key)])
        .concat([...actionBoxes].map(([name, box]) => [box, answered.get(`action:${name}`)]));
      for (const [box, known] of filled) {
        if (!known || !known[1].values || !vertices.get(box.marks)?.length) continue;
        box.querySelector(".summary")?.remove();
        if (box.chart) { box.chart.resizer?.disconnect(); box.chart.destroy(); box.chart = null; }
        show(box, known[0], known[1].values, known[1].errors);
        if (box.near) draw(box);
      }
    },
  };
  entry.plotting = token;
  const values = new Map();
  const byKey = new Map();
  const actionBoxes = new Map();
  // What each answer said, kept for the plots not made yet when it came (see the slices below).
  const answered = new Map();
  // The first batch is asked for before the plots are laid out: the server starts on it while
  // the page builds them.
  const loading = new Map();
  let frames = null;
  const load = (index) => {
    if (!loading.has(index)) loading.set(index, sample(index));
    return loading.get(index);
  };
  const show = (box, times, values, errors) => fill(box, values ? merged(times, values, vertices.get(box.marks), asked.start, asked.end) : null, errors);
  const sample = async (index) => {
    const group = groups[index] ?? { nodes: [], channels: [] };
    const samples = await json(await post("/v1/evaluate", parts, { ...asked, node: group.nodes, actions: index === 0 && withActions ? "true" : "" }, signal));
    if (entry.plotting !== token) return;
    for (const c of samples.channels) {
      const key = `${c.node}/${c.channel}`;
      values.set(key, c.values);
      answered.set(key, [samples.times, c]);
      const box = byKey.get(key);
      if (box) show(box, samples.times, c.values, c.errors);
    }
    for (const a of samples.actions ?? []) {
      answered.set(`action:${a.name}`, [samples.times, a]);
      const box = actionBoxes.get(a.name);
      if (box) show(box, samples.times, a.values, a.errors);
    }
    for (const box of group.channels.map((c) => byKey.get(c.key)).concat(index === 0 ? [...actionBoxes.values()] : [])) {
      if (box?.near) draw(box);
    }
    // The scrubber's table (a row per channel: thousands for a big file) waits for the next
    // task, so that the plots just drawn are painted first.
    await new Promise((resolve) => setTimeout(resolve, 0));
    if (entry.plotting !== token) return;
    if (!frames && channels.length) {
      frames = scrubber(entry, values, samples.times, channels.map((c) => ({ key: c.key, node: c.node, name: c.name, label: c.channel })));
      entry.plots.append(frames);
    }
    frames?.update();
  };
  const first = channels.length || (withActions && curves.length) ? load(0) : null;
  const channelBox = (c) => {
    const title = `${shortLabel(c.node, c.name)} · ${c.channel}`;
    const box = figure(entry, "channel", c.key, title, `${c.node}${c.name && c.name !== c.node ? ` ${c.name}` : ""} · ${c.channel}`, `← ${describe(c.action)}`, `Plot of ${c.channel} of node ${c.node}`, unitOf(c.channel));
    box.dataset.node = c.node;
    box.dataset.channel = c.channel;
    // A warped channel's times are not its curve's: its curve's vertices are not marked.
    box.marks = !c.action.warps.length ? c.action.name : undefined;
    box.batch = batchOf.get(c.key);
    byKey.set(c.key, box);
    const known = answered.get(c.key);
    if (known) show(box, known[0], known[1].values, known[1].errors);
    return box;
  };
  const actionBox = (a) => {
    const box = figure(entry, "action", null, a.name, a.name, "parameter curve", `Plot of the parameter curve ${a.name}`, "value");
    box.batch = 0;
    box.marks = a.name;
    actionBoxes.set(a.name, box);
    const known = answered.get(`action:${a.name}`);
    if (known) show(box, known[0], known[1].values, known[1].errors);
    return box;
  };
  const batchOf = new Map();
  groups.forEach((group, index) => { for (const c of group.channels) batchOf.set(c.key, index); });
  const total = channels.length + (withActions ? curves.length : 0);
  const notes = [];
  if (!withActions) notes.push(el("p", { class: "hint", text: `${plural(curves.length, "parameter curve")}: past ${MAX_ACTION_PLOTS} they are not plotted on their own; each channel's plot shows the curves it uses.` }));
  if (groups.length > 1) notes.push(el("p", { class: "hint", text: `${plural(channels.length, "channel")}: sampled in ${groups.length} batches of nodes, as their plots come into view.` }));
  if (!total) {
    entry.plots.replaceChildren(el("p", { class: "empty", text: "Nothing to plot: no channel and no parameter curve." }));
    return;
  }
  // Many plots scroll in a box of their own: the page keeps its height, whatever the file.
  const grid = total > MANY_PLOTS
    ? el("div", { class: "plots-grid many", tabindex: "0", role: "region", "aria-label": `${plural(total, "plot")} of ${entry.path}` })
    : el("div", { class: "plots-grid" });
  entry.plots.replaceChildren(...notes, grid);

  const failed = (error) => {
    if (signal?.aborted) return;
    entry.plots.prepend(el("p", { class: "problem", role: "alert", text: error.message }));
  };
  const near = (box) => {
    box.near = true;
    if (box.data) draw(box);
    else load(box.batch ?? 0).catch(failed);
  };
  let watch = near;
  if ("IntersectionObserver" in window) {
    entry.observer = new IntersectionObserver((seen) => {
      for (const item of seen) if (item.isIntersecting) { entry.observer.unobserve(item.target); near(item.target); }
    }, { rootMargin: "400px" });
    watch = (box) => entry.observer.observe(box);
  }
  // The plots are made a slice at a time, a task each: the first slice (the first batch's, in
  // sight first) is laid out and drawn without waiting for thousands of others to be made.
  let made = 0;
  const slice = () => {
    const boxes = [];
    for (const stop = Math.min(total, made + SLICE); made < stop; made += 1) {
      boxes.push(made < channels.length ? channelBox(channels[made]) : actionBox(curves[made - channels.length]));
    }
    grid.append(...boxes);
    for (const box of boxes) watch(box);
  };
  slice();
  const rest = async () => {
    while (made < total) {
      await new Promise((resolve) => setTimeout(resolve, 0));
      if (entry.plotting !== token || signal?.aborted) return;
      slice();
    }
  };
  await Promise.all([first?.catch(failed), rest()]);
}
