// The animsdl page's entry module: it reads the form, starts a check and owns the one piece of
// state (the current check: its files, its AbortController), handing it to the modules in js/.
// It talks to this server's API only and every asset is served from here, so the page works
// with no internet.
//
// A check is a batch: every file picked, dropped or found in a folder, sent together to
// /v1/validate so that their `#include` lines resolve among them as in the CLI. The verdicts
// and diagnostics come from that one report, straight away; then, file after file, the model
// (/v1/parse: the tree) and the plots (/v1/evaluate), each with the batch's other files as its
// includes. A newer check aborts every request of the older one, whose answers are then ignored.

import { RequestFailed, json, post, sampling, withIncludes } from "./js/api.js";
import { channelsOf } from "./js/channels.js";
import { compare } from "./js/compare.js";
import { diagnostics } from "./js/diagnostics.js";
import { el, plural, setStatus } from "./js/dom.js";
import { batchDownloads, sampleDownload } from "./js/downloads.js";
import { fromDropped, fromPicked, textOf } from "./js/files.js";
import { markVertices, plot } from "./js/plots.js";
import { preview } from "./js/preview.js";
import { checkedRange } from "./js/range.js";
import { sourceView } from "./js/source.js";
import { hierarchy } from "./js/tree.js";

// Codes after which there is no text to show: binary content (SDL001), an empty file (SDL002).
const NOT_TEXT = { SDL001: "This file is not text (it holds control bytes, as binary files do): its source is not shown.", SDL002: "This file is empty." };

function counts(summary) {
  return `${plural(summary.errors, "error")}, ${plural(summary.warnings, "warning")}, ${plural(summary.infos, "info")}`;
}

function verdictBadge(valid) {
  return el("span", { class: `verdict ${valid ? "valid" : "invalid"}`, text: valid ? "valid" : "invalid" });
}

function section(title, ...content) {
  return el("section", { class: "part" }, el("h3", { text: title }), ...content);
}

// The verdict, diagnostics and source of one file, from its entry of the batch's report.
function showReport(entry, report) {
  entry.report = report;
  entry.heading.append(verdictBadge(report.valid), el("span", { class: "counts", text: counts(report.summary) }));
  entry.summaryItem.querySelector(".verdict").replaceWith(verdictBadge(report.valid));
  entry.summaryItem.append(el("span", { class: "counts", text: counts(report.summary) }));
  const notText = report.diagnostics.map((d) => NOT_TEXT[d.code]).find(Boolean);
  entry.readable = !notText;
  if (notText) entry.lines = [];
  const view = notText ? null : sourceView(entry, report.diagnostics);
  const show = (line, column) => view.show(line, column);
  show.enabled = Boolean(view);
  entry.body.append(section("Diagnostics", diagnostics(entry, report, show)));
  entry.body.append(section("Source", view ?? el("p", { class: "empty", text: notText })));
  if (!notText) {
    entry.tree = el("p", { class: "empty", text: "Reading the model…" });
    entry.plots = el("div", { class: "plots" }, el("p", { class: "empty", text: "The plots follow the model." }));
    entry.body.append(section("Hierarchy", entry.tree), section("Curves and channels", entry.plots));
  }
}

// The model and the plots of one file, its batch's other files as includes. The model is asked
// for first without the parameter curves' vertices (a big file's model is mostly them, many
// megabytes to send and to read): the first plots are asked for at once, and the whole model,
// for the vertex marks, once they are under way.
async function showModel(entry, check, page) {
  const parts = withIncludes(entry, check.batch);
  const doc = await json(await post("/v1/parse", parts, { vertices: "false" }, check.signal));
  if (check.signal.aborted) return;
  entry.doc = doc;
  entry.plotIndex = new Map(channelsOf(doc).map((c, i) => [c.key, i]));
  // The plots are started first (their first samples are asked for at once), then the tree.
  const plotting = replot(entry, check, page);
  const tree = hierarchy(entry, doc, entry.report.valid);
  entry.tree.replaceWith(tree);
  entry.tree = tree;
  const animated = doc.hierarchy.some((n) => n.channels.length) || doc.ik.length || doc.actions.some((a) => a.kind === "parameter_curve");
  if (animated && entry.report.valid && doc.hierarchy.length) {
    entry.body.append(section("3D preview", preview(entry, check)));
  }
  if (animated) {
    entry.article.querySelector(".downloads")?.remove();
    entry.heading.after(sampleDownload(entry, parts, () => {
      const range = page.range();
      return range ? sampling(doc, range) : { error: "Fix the plot range first." };
    }, page.status));
  }
  await plotting;
  if (check.signal.aborted || !doc.actions.some((a) => a.kind === "parameter_curve")) return;
  const whole = await json(await post("/v1/parse", parts, {}, check.signal));
  if (check.signal.aborted) return;
  entry.doc = whole;
  markVertices(entry, whole);
}

async function replot(entry, check, page) {
  const range = page.range();
  if (!range) {
    entry.plots.replaceChildren(el("p", { class: "problem", text: "The plot range above is not usable: fix it, then Plot again." }));
    return;
  }
  await plot(entry, range, withIncludes(entry, check.batch), check.signal);
}

function cancel(session) {
  session.current?.controller.abort();
}

async function check(picked, page, session) {
  const { batch: files, skipped } = picked;
  if (!files.length) {
    setStatus(page.status, skipped ? `No .sdl file in what was dropped (${plural(skipped, "other file")} left out).` : "No file to check.");
    return;
  }
  cancel(session);
  const controller = new AbortController();
  const current = { controller, signal: controller.signal, batch: [] };
  session.current = current;
  const batch = files.map((file, index) => ({ index, path: file.path, blob: file.blob }));
  current.batch = batch;
  const list = el("ol", { class: "batch-list", "aria-label": "Files of this check" });
  const articles = batch.map((entry) => {
    entry.summaryItem = el("li", {}, el("a", { href: `#file-${entry.index}`, text: entry.path }), " ", el("span", { class: "verdict pending", text: "checking…" }));
    list.append(entry.summaryItem);
    entry.heading = el("h2", {}, el("span", { class: "path", text: entry.path }));
    entry.body = el("div", { class: "file-body" });
    entry.article = el("article", { class: "file", id: `file-${entry.index}`, "aria-label": entry.path }, entry.heading, entry.body);
    return entry.article;
  });
  const summary = el("section", { class: "batch", "aria-label": "Summary of the check" }, el("h2", { text: "Summary" }), list);
  page.results.replaceChildren(summary, ...articles);
  const left = skipped ? ` (${plural(skipped, "file")} of the folders left out: not .sdl)` : "";
  setStatus(page.status, `Checking ${plural(batch.length, "file")}${left}…`, true);
  let report;
  try {
    const texts = Promise.all(batch.map(async (entry) => {
      entry.text = await textOf(entry.blob);
      entry.lines = entry.text.split(/\r\n|\r|\n/);
    }));
    report = await json(await post("/v1/validate", batch.map((entry) => ["file", entry]), {}, current.signal));
    await texts;
  } catch (error) {
    if (current.signal.aborted) return;
    const message = error instanceof RequestFailed ? error.message : `The check could not be done: ${error.message}`;
    summary.append(el("p", { class: "problem", role: "alert", text: message }));
    for (const entry of batch) entry.summaryItem.querySelector(".verdict").textContent = "not checked";
    setStatus(page.status, `${plural(batch.length, "file")}: the check could not be done.`);
    return;
  }
  if (current.signal.aborted) return;
  const invalid = report.files.filter((f) => !f.valid).length;
  summary.querySelector("h2").after(el("p", { class: "batch-verdict" }, verdictBadge(report.valid), ` ${plural(batch.length, "file")} checked, ${invalid} invalid${left}.`));
  list.after(batchDownloads(batch, page.status));
  batch.forEach((entry, i) => showReport(entry, report.files[i]));
  const verdict = `${plural(batch.length, "file")} checked, ${invalid} invalid.`;
  setStatus(page.status, `${verdict} Reading the models and plots…`, true);
  let failed = 0;
  for (const entry of batch) {
    if (!entry.readable) continue;
    try {
      await showModel(entry, current, page);
    } catch (error) {
      if (current.signal.aborted) return;
      failed += 1;
      (entry.plots ?? entry.body).replaceChildren(el("p", { class: "problem", role: "alert", text: error.message }));
    }
    if (current.signal.aborted) return;
  }
  setStatus(page.status, failed ? `${verdict} ${failed} could not be read for their model.` : verdict);
}

function start() {
  const byId = (id) => document.getElementById(id);
  const inputs = {
    files: byId("files"), folder: byId("folder"), drop: byId("drop"), paste: byId("paste"), pasteName: byId("paste-name"),
    start: byId("start"), end: byId("end"), count: byId("count"), message: byId("range-message"),
  };
  const page = {
    results: byId("results"),
    status: byId("status"),
    range: () => checkedRange(inputs, inputs.message),
  };
  const session = { current: null };

  for (const picker of [inputs.files, inputs.folder]) {
    picker.addEventListener("change", () => {
      check(fromPicked(picker.files), page, session);
      picker.value = "";
    });
  }
  // Files dropped anywhere on the page are checked (the browser would otherwise open them and
  // the results would be lost); the dashed zone shows where.
  const carriesFiles = (event) => Array.from(event.dataTransfer?.types ?? []).includes("Files");
  for (const type of ["dragenter", "dragover"]) {
    document.addEventListener(type, (event) => {
      if (!carriesFiles(event)) return;
      event.preventDefault();
      inputs.drop.classList.add("over");
    });
  }
  document.addEventListener("dragleave", (event) => { if (!event.relatedTarget) inputs.drop.classList.remove("over"); });
  document.addEventListener("drop", (event) => {
    inputs.drop.classList.remove("over");
    if (!carriesFiles(event)) return;
    event.preventDefault();
    fromDropped(event.dataTransfer).then((picked) => check(picked, page, session));
  });
  byId("check-paste").addEventListener("click", () => {
    const text = inputs.paste.value;
    if (!text.trim()) { setStatus(page.status, "Paste some SDL text first."); return; }
    check({ batch: [{ path: inputs.pasteName.value.trim() || "pasted.sdl", blob: new Blob([text], { type: "text/plain" }) }], skipped: 0 }, page, session);
  });
  byId("range").addEventListener("submit", async (event) => {
    event.preventDefault();
    const current = session.current;
    const range = page.range();
    if (!range) { setStatus(page.status, "The plot range is not usable: see the message under it."); return; }
    const plotted = current?.batch.filter((entry) => entry.doc) ?? [];
    if (!plotted.length) { setStatus(page.status, "Check a file first: the range applies to its plots."); return; }
    setStatus(page.status, "Plotting…", true);
    for (const entry of plotted) await replot(entry, current, page);
    if (current === session.current && !current.signal.aborted) setStatus(page.status, `Plotted again over ${range.start ?? "the first frame"} to ${range.end ?? "the last frame"}, ${range.count} samples.`);
  });
  for (const field of [inputs.start, inputs.end, inputs.count]) field.addEventListener("input", () => page.range());
  compare(byId("compare"), byId("compare-results"));
}

start();
