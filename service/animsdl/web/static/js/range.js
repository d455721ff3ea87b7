// The plot range fields (From, To, samples), checked before anything is asked of the server:
// a field that is not a number, a reversed range or a count outside 2 to 20,000 is said next to
// the fields (aria-invalid, aria-describedby) and nothing is plotted; nothing is silently
// changed. Enter in a field submits the form.

const MIN_COUNT = 2;
const MAX_COUNT = 20000;

function bound(input, name) {
  if (input.validity.badInput) return { error: `${name} is not a number.` };
  if (input.value.trim() === "") return { value: null };
  const value = Number(input.value);
  return Number.isFinite(value) ? { value } : { error: `${name} is not a number.` };
}

// Returns { start, end, count } (a bound null when left empty) or { error }.
function read(fields) {
  const start = bound(fields.start, "From");
  if (start.error) return { error: start.error, field: fields.start };
  const end = bound(fields.end, "To");
  if (end.error) return { error: end.error, field: fields.end };
  if (start.value !== null && end.value !== null && end.value < start.value) {
    return { error: `The range is reversed: From ${start.value} is after To ${end.value}.`, field: fields.end };
  }
  const count = Number(fields.count.value);
  if (fields.count.value.trim() === "" || !Number.isInteger(count) || count < MIN_COUNT || count > MAX_COUNT) {
    return { error: `Samples must be a whole number from ${MIN_COUNT} to ${MAX_COUNT.toLocaleString("en")}${fields.count.value.trim() ? ` (not ${fields.count.value})` : ""}.`, field: fields.count };
  }
  return { range: { start: start.value, end: end.value, count } };
}

// Checks the fields and shows the verdict in `message`; the range, or null when it is wrong.
export function checkedRange(fields, message) {
  const found = read(fields);
  for (const input of [fields.start, fields.end, fields.count]) {
    if (input === found.field) {
      input.setAttribute("aria-invalid", "true");
      input.setAttribute("aria-describedby", message.id);
    } else {
      input.removeAttribute("aria-invalid");
      input.removeAttribute("aria-describedby");
    }
  }
  message.textContent = found.error ?? "";
  message.hidden = !found.error;
  return found.range ?? null;
}
