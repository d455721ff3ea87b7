// The animsdl page. It talks to this server's API only (/v1/parse, /v1/evaluate, /v1/validate)
// and every asset it uses is served from here, so it works on a machine with no internet.

const results = document.getElementById("results");
const status = document.getElementById("status");
const inputs = {
  files: document.getElementById("files"),
  drop: document.getElementById("drop"),
  paste: document.getElementById("paste"),
  pasteName: document.getElementById("paste-name"),
  start: document.getElementById("start"),
  end: document.getElementById("end"),
  count: document.getElementById("count"),
};
let checked = [];
let runs = 0;

function el(tag, attributes = {}, ...children) {
  const element = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) {
    if (value === undefined || value === null || value === false) continue;
    if (key === "class") element.className = value;
    else if (key === "text") element.textContent = value;
    else if (key.startsWith("on")) element.addEventListener(key.slice(2), value);
    else element.setAttribute(key, value === true ? "" : String(value));
  }
  element.append(...children.filter((c) => c !== null && c !== undefined));
  return element;
}

function setStatus(text, busy = false) {
  status.textContent = text;
  status.classList.toggle("busy", busy);
}

function plural(count, word) {
  return `${count} ${word}${count === 1 ? "" : "s"}`;
}

// -- talking to the API ----------------------------------------------------------------

function query(parameters) {
  const search = new URLSearchParams();
  for (const [key, value] of Object.entries(parameters)) {
    if (value !== undefined && value !== null && value !== "") search.set(key, String(value));
  }
  return search.toString();
}

async function post(path, entry, parameters = {}) {
  const form = new FormData();
  form.append("file", entry.blob, entry.name);
  const search = query(parameters);
  return fetch(search ? `${path}?${search}` : path, { method: "POST", body: form });
}

async function explain(response) {
  let problem = null;
  try {
    problem = await response.json();
  } catch {
    return `The server answered ${response.status} ${response.statusText}.`;
  }
  if (response.status === 413) {
    const limit = /\(([\d.]+ MiB)\)/.exec(problem.detail || "");
    return `This file is too large: the server accepts bodies of at most ${limit ? limit[1] : "its configured limit"}.`;
  }
  const id = problem.request_id ? ` (request ${problem.request_id})` : "";
  return `${problem.title || response.status}: ${problem.detail || ""}${id}`;
}

class RequestFailed extends Error {}

async function json(response) {
  if (!response.ok) throw new RequestFailed(await explain(response));
  return response.json();
}

// -- checking files --------------------------------------------------------------------

async function check(files) {
  if (!files.length) return;
  runs += 1;
  const run = runs;
  results.replaceChildren();
  checked = [];
  setStatus(`Checking ${plural(files.length, "file")}…`, true);
  let failed = 0;
  for (const [index, file] of files.entries()) {
    if (run !== runs) return;
    const entry = { index, name: file.name, blob: file.blob, article: el("article", { class: "file", "aria-label": file.name }) };
    checked.push(entry);
    results.append(entry.article);
    entry.article.append(el("h2", {}, el("span", { text: file.name })));
    try {
      await show(entry);
    } catch (error) {
      failed += 1;
      const message = error instanceof RequestFailed ? error.message : `The check could not be done: ${error.message}`;
      entry.article.append(el("p", { class: "problem", role: "alert", text: message }));
    }
  }
  setStatus(failed ? `${plural(files.length, "file")}: ${failed} could not be checked.` : `${plural(files.length, "file")} checked.`);
}

async function show(entry) {
  entry.text = await entry.blob.text();
  entry.lines = entry.text.split(/\r\n|\r|\n/);
  entry.doc = await json(await post("/v1/parse", entry));
  const doc = entry.doc;
  const heading = entry.article.querySelector("h2");
  const summary = doc.summary;
  heading.append(
    el("span", { class: `verdict ${doc.valid ? "valid" : "invalid"}`, text: doc.valid ? "valid" : "invalid" }),
    el("span", { class: "counts", text: `${plural(summary.errors, "error")}, ${plural(summary.warnings, "warning")}, ${plural(summary.infos, "info")}` }),
  );
  entry.article.append(downloads(entry));
  entry.article.append(el("h3", { text: "Diagnostics" }), diagnostics(entry));
  entry.article.append(el("h3", { text: "Source" }), source(entry));
  entry.article.append(el("h3", { text: "Hierarchy" }), hierarchy(doc));
  entry.plots = el("div", { class: "plots" });
  entry.article.append(el("h3", { text: "Curves and channels" }), entry.plots);
  await plot(entry);
}

// -- downloads -------------------------------------------------------------------------

function downloads(entry) {
  const stem = entry.name.replace(/\.sdl$/i, "");
  const kinds = [
    ["JSON report", "/v1/validate", () => ({ format: "json" }), `${stem}.report.json`],
    ["SARIF", "/v1/validate", () => ({ format: "sarif" }), `${stem}.sarif`],
    ["CSV samples", "/v1/evaluate", () => ({ ...sampling(entry.doc), format: "csv" }), `${stem}.samples.csv`],
  ];
  return el("div", { class: "downloads" }, ...kinds.map(([label, path, parameters, filename]) =>
    el("button", {
      type: "button", class: "download", "data-kind": label,
      onclick: async (event) => {
        const button = event.currentTarget;
        const asked = parameters();
        button.dataset.request = `${path}?${query(asked)}`;
        setStatus(`Preparing ${label} of ${entry.name}…`, true);
        try {
          const response = await post(path, entry, asked);
          if (!response.ok && !(path === "/v1/validate" && response.status === 422)) throw new RequestFailed(await explain(response));
          const url = URL.createObjectURL(await response.blob());
          const link = el("a", { href: url, download: filename });
          document.body.append(link);
          link.click();
          link.remove();
          setTimeout(() => URL.revokeObjectURL(url), 60000);
          setStatus(`${label} of ${entry.name} downloaded.`);
        } catch (error) {
          setStatus(error.message);
        }
      },
    }, `Download ${label}`)));
}

// -- diagnostics and source ------------------------------------------------------------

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

function diagnostics(entry) {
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
        el("a", { href: `/rules/${d.code}`, text: d.code, title: "What this code means" }),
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

const MAX_SOURCE_LINES = 50000;

function source(entry) {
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

// -- hierarchy ---------------------------------------------------------------------------

function describe(action) {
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

function hierarchy(doc) {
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

// -- plots -------------------------------------------------------------------------------

function sampling(doc) {
  const [first, last] = doc.default_range ?? [0, 100];
  const start = inputs.start.value !== "" ? Number(inputs.start.value) : first;
  const end = inputs.end.value !== "" ? Number(inputs.end.value) : last;
  const count = Math.max(2, Math.min(20000, Number(inputs.count.value) || 600));
  return { start, end: Math.max(end, start), count: end > start ? count : 1 };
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
  const stack = [...doc.hierarchy];
  while (stack.length) {
    const node = stack.pop();
    for (const c of node.channels) found.set(`${node.id}/${c.channel}`, c);
    stack.push(...node.children);
  }
  return found;
}

async function plot(entry) {
  const doc = entry.doc;
  entry.plots.replaceChildren(el("p", { class: "empty", text: "Sampling…" }));
  const asked = { ...sampling(doc), actions: "true" };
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

// -- wiring --------------------------------------------------------------------------------

inputs.files.addEventListener("change", () => {
  check(Array.from(inputs.files.files, (file) => ({ name: file.name, blob: file })));
  inputs.files.value = "";
});
for (const type of ["dragenter", "dragover"]) {
  inputs.drop.addEventListener(type, (event) => { event.preventDefault(); inputs.drop.classList.add("over"); });
}
for (const type of ["dragleave", "drop"]) {
  inputs.drop.addEventListener(type, () => inputs.drop.classList.remove("over"));
}
inputs.drop.addEventListener("drop", (event) => {
  event.preventDefault();
  check(Array.from(event.dataTransfer.files, (file) => ({ name: file.name, blob: file })));
});
document.getElementById("check-paste").addEventListener("click", () => {
  const text = inputs.paste.value;
  if (!text.trim()) { setStatus("Paste some SDL text first."); return; }
  check([{ name: inputs.pasteName.value.trim() || "pasted.sdl", blob: new Blob([text], { type: "text/plain" }) }]);
});
document.getElementById("replot").addEventListener("click", async () => {
  if (!checked.length) { setStatus("Check a file first."); return; }
  setStatus("Plotting…", true);
  for (const entry of checked) if (entry.doc) await plot(entry);
  setStatus("Plotted again.");
});
