// Building the page's elements: el() makes an element from attributes and children, plural()
// words a count, setStatus() writes the status line it is given, plotId() names the plot of a
// channel (the tree links to it). No state, no lookups by id.

export function el(tag, attributes = {}, ...children) {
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

export function setStatus(status, text, busy = false) {
  status.textContent = text;
  status.classList.toggle("busy", busy);
}

export function plural(count, word) {
  return `${count.toLocaleString("en")} ${word}${count === 1 ? "" : "s"}`;
}

// A node's short label: its name, else the last part of its id (ids of deep nodes run to
// hundreds of characters; the whole id goes in a tooltip).
export function shortLabel(id, name) {
  return name || id.split(".").pop();
}

export function plotId(entry, key) {
  return `f${entry.index}-plot-${entry.plotIndex.get(key)}`;
}
