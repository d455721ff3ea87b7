// Talking to this server's API (/v1/validate, /v1/parse, /v1/evaluate, /v1/diff): query strings,
// posting files as multipart parts named by their paths, and turning a problem+json answer into a
// sentence. Decisions are made on the status and the problem's machine-readable members, never on
// its human text. Every request takes the AbortSignal of the check it belongs to, so a newer
// check cancels it.

export class RequestFailed extends Error {}

// A query string; an array value repeats the key (`node=0&node=1`).
export function query(parameters) {
  const search = new URLSearchParams();
  for (const [key, value] of Object.entries(parameters)) {
    for (const one of Array.isArray(value) ? value : [value]) {
      if (one !== undefined && one !== null && one !== "") search.append(key, String(one));
    }
  }
  return search.toString();
}

// `parts` are [field, file] pairs, a file being { path, blob }: the part is named by the path
// relative to what was picked, so `#include "lib/walk.sdl"` resolves as on disk.
export async function post(path, parts, parameters = {}, signal = undefined) {
  const form = new FormData();
  for (const [field, file] of parts) form.append(field, file.blob, file.path);
  const search = query(parameters);
  return fetch(search ? `${path}?${search}` : path, { method: "POST", body: form, signal });
}

// The parts that read one file of a batch: the file, and the others as `include` parts.
export function withIncludes(entry, batch) {
  return [["file", entry], ...batch.filter((other) => other !== entry).map((other) => ["include", other])];
}

function mebibytes(bytes) {
  // As the server words it (Python's "{:g}"): six significant digits, no trailing zeros.
  return `${Number((bytes / 1048576).toPrecision(6))} MiB`;
}

export async function explain(response) {
  let problem = null;
  try {
    problem = await response.json();
  } catch {
    return `The server answered ${response.status} ${response.statusText}.`;
  }
  if (response.status === 413) {
    const limit = Number.isFinite(problem?.max_bytes) ? mebibytes(problem.max_bytes) : "its configured limit";
    return `This is too large: the server accepts bodies of at most ${limit}.`;
  }
  if (Number.isFinite(problem?.max_files)) {
    return `Too many files at once: the server checks at most ${problem.max_files} in one batch.`;
  }
  if (Number.isFinite(problem?.max_samples)) {
    return `Too many samples: the server computes at most ${problem.max_samples.toLocaleString("en")} values (samples × channels) at once. Ask for fewer samples.`;
  }
  const id = problem.request_id ? ` (request ${problem.request_id})` : "";
  return `${problem.title || response.status}: ${problem.detail || ""}${id}`;
}

export async function json(response) {
  if (!response.ok) throw new RequestFailed(await explain(response));
  return response.json();
}

// What /v1/evaluate is asked for: the range checked by the form (range.js: numbers, or null
// for a bound left empty), else the file's default range. A range the file makes reversed (a
// From past the file's last frame) is an error said in words, not a silent swap.
export function sampling(doc, range) {
  const [first, last] = doc.default_range ?? [0, 100];
  const start = range.start ?? first;
  const end = range.end ?? last;
  if (end < start) {
    return { error: `From ${start} is after To ${end} (${range.end === null ? "the file's last frame" : "the frame typed"}): nothing to plot.` };
  }
  return { start, end, count: end > start ? range.count : 1 };
}
