// Talking to this server's API (/v1/parse, /v1/evaluate, /v1/validate): query strings, posting a
// file, the sampling parameters, and turning a problem+json answer into a sentence. Decisions are
// made on the status and the problem's machine-readable members, never on its human text.

export class RequestFailed extends Error {}

export function query(parameters) {
  const search = new URLSearchParams();
  for (const [key, value] of Object.entries(parameters)) {
    if (value !== undefined && value !== null && value !== "") search.set(key, String(value));
  }
  return search.toString();
}

export async function post(path, entry, parameters = {}) {
  const form = new FormData();
  form.append("file", entry.blob, entry.name);
  const search = query(parameters);
  return fetch(search ? `${path}?${search}` : path, { method: "POST", body: form });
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
    return `This file is too large: the server accepts bodies of at most ${limit}.`;
  }
  const id = problem.request_id ? ` (request ${problem.request_id})` : "";
  return `${problem.title || response.status}: ${problem.detail || ""}${id}`;
}

export async function json(response) {
  if (!response.ok) throw new RequestFailed(await explain(response));
  return response.json();
}

// What /v1/evaluate is asked for: the range typed in the form (raw strings, "" when left empty),
// else the file's default range.
export function sampling(doc, range) {
  const [first, last] = doc.default_range ?? [0, 100];
  const start = range.start !== "" ? Number(range.start) : first;
  const end = range.end !== "" ? Number(range.end) : last;
  const count = Math.max(2, Math.min(20000, Number(range.count) || 600));
  return { start, end: Math.max(end, start), count: end > start ? count : 1 };
}
