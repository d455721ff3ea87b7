// Download buttons, each fetching its file from the API when clicked: the batch's JSON report
// and SARIF (all its files together, so includes resolve as they did for the verdict), and a
// file's CSV samples (with the other files of the batch as its includes). The status line is
// handed in; what to ask is read at click time.

import { RequestFailed, explain, post, query } from "./api.js";
import { el, setStatus } from "./dom.js";

// `kinds` are [label, path, parts(), parameters(), filename]; parameters() may return
// { error } (a range the form refuses), said in the status line.
function buttons(what, kinds, status) {
  return el("div", { class: "downloads" }, ...kinds.map(([label, path, parts, parameters, filename]) =>
    el("button", {
      type: "button", class: "download", "data-kind": label,
      onclick: async (event) => {
        const button = event.currentTarget;
        const asked = parameters();
        if (asked.error) { setStatus(status, asked.error); return; }
        button.dataset.request = `${path}?${query(asked)}`;
        setStatus(status, `Preparing ${label} of ${what}…`, true);
        try {
          const response = await post(path, parts(), asked);
          if (!response.ok) throw new RequestFailed(await explain(response));
          const url = URL.createObjectURL(await response.blob());
          const link = el("a", { href: url, download: filename });
          document.body.append(link);
          link.click();
          link.remove();
          setTimeout(() => URL.revokeObjectURL(url), 60000);
          setStatus(status, `${label} of ${what} downloaded.`);
        } catch (error) {
          setStatus(status, error.message);
        }
      },
    }, `Download ${label}`)));
}

function stem(path) {
  return path.split("/").pop().replace(/\.sdl$/i, "");
}

export function batchDownloads(batch, status) {
  const what = batch.length === 1 ? batch[0].path : `the ${batch.length} files`;
  const name = batch.length === 1 ? stem(batch[0].path) : "animsdl";
  const parts = () => batch.map((entry) => ["file", entry]);
  return buttons(what, [
    ["JSON report", "/v1/validate", parts, () => ({ format: "json" }), `${name}.report.json`],
    ["SARIF", "/v1/validate", parts, () => ({ format: "sarif" }), `${name}.sarif`],
  ], status);
}

// `parameters()` gives the sampling of the range in the form (api.sampling).
export function sampleDownload(entry, parts, parameters, status) {
  return buttons(entry.path, [
    ["CSV samples", "/v1/evaluate", () => parts, () => {
      const asked = parameters();
      return asked.error ? asked : { ...asked, format: "csv" };
    }, `${stem(entry.path)}.samples.csv`],
  ], status);
}
