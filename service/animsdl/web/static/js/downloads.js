// The download buttons of a file: the JSON report, SARIF and CSV samples, each fetched from the
// API when clicked. The status line and the form's range are handed in, read at click time.

import { RequestFailed, explain, post, query, sampling } from "./api.js";
import { el, setStatus } from "./dom.js";

// `page.status` is the status element; `page.range()` returns the form's range (see api.sampling).
export function downloads(entry, page) {
  const stem = entry.name.replace(/\.sdl$/i, "");
  const kinds = [
    ["JSON report", "/v1/validate", () => ({ format: "json" }), `${stem}.report.json`],
    ["SARIF", "/v1/validate", () => ({ format: "sarif" }), `${stem}.sarif`],
    ["CSV samples", "/v1/evaluate", () => ({ ...sampling(entry.doc, page.range()), format: "csv" }), `${stem}.samples.csv`],
  ];
  return el("div", { class: "downloads" }, ...kinds.map(([label, path, parameters, filename]) =>
    el("button", {
      type: "button", class: "download", "data-kind": label,
      onclick: async (event) => {
        const button = event.currentTarget;
        const asked = parameters();
        button.dataset.request = `${path}?${query(asked)}`;
        setStatus(page.status, `Preparing ${label} of ${entry.name}…`, true);
        try {
          const response = await post(path, entry, asked);
          if (!response.ok && !(path === "/v1/validate" && response.status === 422)) throw new RequestFailed(await explain(response));
          const url = URL.createObjectURL(await response.blob());
          const link = el("a", { href: url, download: filename });
          document.body.append(link);
          link.click();
          link.remove();
          setTimeout(() => URL.revokeObjectURL(url), 60000);
          setStatus(page.status, `${label} of ${entry.name} downloaded.`);
        } catch (error) {
          setStatus(page.status, error.message);
        }
      },
    }, `Download ${label}`)));
}
