"""The export report for people: one line per channel, then what was left out and the totals
(the CLI's standard error)."""

from __future__ import annotations

from ..documents.export import ExportDocument

__all__ = ["render_export_text"]


def render_export_text(document: ExportDocument) -> str:
    """Per channel where it went, how (exact, fitted, sampled) and its largest error; each thing
    left out with its reason; with a model, the blocks that found no node; then the totals."""
    lines = []
    for c in document.channels:
        where = f"{document.path}: {c.node} {c.channel} -> {c.target}"
        unit = " degrees" if c.target == "rotation" else ""
        jumps = f", {c.jumps} jumps as steep segments" if c.jumps else ""
        within = f" (tolerance {c.tolerance:.3g}{unit})" if c.tolerance is not None else ""
        lines.append(
            f"{where}: {c.method}, {c.interpolation} {c.keys} keys{jumps}, "
            f"largest error {c.max_error:.3g}{unit} at {c.at_time:g}{within}"
        )
    for x in document.left_out:
        what = f"{x.node} {x.channel}" if x.channel else x.node
        lines.append(f"{document.path}: {what}: left out: {x.reason}")
    if document.onto is not None:
        for u in document.onto.unmatched:
            lines.append(
                f"{document.path}: block {u.node} ({u.name or 'no name'}): no model node: {u.reason}"
            )
        lines.extend(f"{document.path}: {note}" for note in document.onto.notes)
    s = document.summary
    lines.append(
        f"{document.path}: {document.to}: {s.exact} exact, {s.fitted} fitted, {s.sampled} sampled, "
        f"{s.left_out} left out; frames {document.start:g} to {document.end:g} at {document.fps:g} fps, "
        f"checked at {document.check_times} times"
    )
    return "\n".join(lines) + "\n"
