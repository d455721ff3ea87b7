// What a person hands the page, as a batch of { path, blob }: files picked or dropped, and
// folders picked or dropped with the paths inside them kept ("scenes/lib/walk.sdl"), so the
// batch's `#include` lines resolve among its files as the CLI resolves them on disk. From a
// folder only `.sdl` files are taken (a folder holds other things); a file picked or dropped by
// itself is always checked, whatever its name. The file's text is read as the server reads it.

const SDL = /\.sdl$/i;

// `skipped` counts the files of folders that are not `.sdl`.
export function fromPicked(fileList) {
  const batch = [];
  let skipped = 0;
  for (const file of fileList) {
    const inFolder = Boolean(file.webkitRelativePath);
    if (inFolder && !SDL.test(file.name)) { skipped += 1; continue; }
    batch.push({ path: file.webkitRelativePath || file.name, blob: file });
  }
  return { batch, skipped };
}

function entries(reader) {
  return new Promise((resolve, reject) => reader.readEntries(resolve, reject));
}

async function walk(entry, batch, counts) {
  if (entry.isFile) {
    const file = await new Promise((resolve, reject) => entry.file(resolve, reject));
    const path = entry.fullPath.replace(/^\/+/, "");
    if (counts.depth > 0 && !SDL.test(file.name)) counts.skipped += 1;
    else batch.push({ path, blob: file });
    return;
  }
  const reader = entry.createReader();
  counts.depth += 1;
  // readEntries answers in pieces (100 at a time in Chromium) until it answers nothing.
  for (let piece = await entries(reader); piece.length; piece = await entries(reader)) {
    for (const child of piece) await walk(child, batch, counts);
  }
  counts.depth -= 1;
}

// The entries must be taken from the DataTransfer before the first await: it is emptied once
// the drop event's handler returns.
export async function fromDropped(transfer) {
  const roots = Array.from(transfer.items ?? [], (item) => item.kind === "file" && item.webkitGetAsEntry?.()).filter(Boolean);
  if (!roots.length) return fromPicked(transfer.files);
  const batch = [];
  const counts = { skipped: 0, depth: 0 };
  for (const root of roots) await walk(root, batch, counts);
  return { batch, skipped: counts.skipped };
}

// UTF-8, else Windows-1252 (SDL003), whose five undefined bytes the WHATWG decoder reads as
// Latin-1, as the server does.
export async function textOf(blob) {
  const bytes = await blob.arrayBuffer();
  try {
    return new TextDecoder("utf-8", { fatal: true }).decode(bytes);
  } catch {
    return new TextDecoder("windows-1252").decode(bytes);
  }
}
