"""Several files read together, their ``#include`` lines resolved against one another.

Every file is first read on its own, which finds its ``#include`` lines exactly (not inside
comments or strings). The include graph is then walked without recursion: a target that does
not resolve is SDL106, an ``#include`` closing a cycle is SDL107, and each file that includes
others is read again, after them, with their declarations (and those they include) visible.
Where targets are looked for is the caller's choice (``FindInclude``): among the batch's own paths
(the API and the CI webhook, where paths are labels only) or on disk beside the including file
(the command line).
"""

from __future__ import annotations

import posixpath
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from .catalogue import RULES
from .diagnostics import Diagnostic
from .model import Declaration
from .reading import DEFAULT_LIMITS, Include, Limits, Result, read

__all__ = ["FindInclude", "Source", "find_in_batch", "label_problem", "read_batch"]


@dataclass(frozen=True, slots=True)
class Source:
    path: str
    data: bytes


#: ``(including path, target) -> (path of the target, problem)``: exactly one is not None;
#: the problem is ``"missing"`` or ``"unsafe: <reason>"``.
FindInclude = Callable[[str, str], tuple[str | None, str | None]]
#: Reads a located path that is not in the batch (on disk), or None.
Load = Callable[[str], bytes | None]


def label_problem(path: str) -> str | None:
    """Why a path cannot be a relative label inside the batch (SDL108), or None."""
    if path.startswith(("/", "\\")) or (len(path) > 1 and path[1] == ":"):
        return "is absolute"
    if ".." in path.replace("\\", "/").split("/"):
        return "climbs out with '..'"
    return None


def find_in_batch(paths: Sequence[str]) -> FindInclude:
    """Targets relative to the including file's folder, then to the batch's root; never outside."""
    known = {posixpath.normpath(p.replace("\\", "/")): p for p in paths}

    def locate(including: str, target: str) -> tuple[str | None, str | None]:
        target = target.replace("\\", "/")
        if label_problem(target) == "is absolute":
            return None, "unsafe: an absolute path is never opened"
        # An including path is a label too: an absolute one is taken from the batch's root.
        folder = posixpath.dirname(posixpath.normpath(including.replace("\\", "/").lstrip("/")))
        for base in (folder, ""):
            candidate = posixpath.normpath(posixpath.join(base, target))
            if candidate.startswith("../") or candidate == "..":
                continue
            if candidate in known:
                return known[candidate], None
        if posixpath.normpath(posixpath.join(folder, target)).startswith(".."):
            return None, "unsafe: it climbs out of the batch with '..'"
        return None, "missing"

    return locate


def read_batch(
    sources: Sequence[Source],
    limits: Limits = DEFAULT_LIMITS,
    *,
    locate: FindInclude | None = None,
    load: Load | None = None,
    labels: bool = True,
    between: Callable[[], None] | None = None,
) -> list[Result]:
    """One result per source, in order. ``labels``: paths are labels (SDL108 for unsafe ones).

    ``between`` is called before each file is read (and read again with its includes): it may
    raise to stop a long batch there, which is how a caller's deadline stops it.
    """
    locate = locate or find_in_batch([s.path for s in sources])
    step = between or _nothing
    data = {s.path: s.data for s in sources}
    first: dict[str, Result] = {}
    for path in data:
        step()
        first[path] = read(data[path], path, limits)
    edges: dict[str, dict[str, tuple[str | None, str | None]]] = {}
    pending = list(first)
    while pending:
        path = pending.pop()
        result = first[path]
        targets = [d.target for d in (result.document.directives if result.document else []) if d.target]
        edges[path] = {}
        for target in targets:
            found, problem = locate(path, target)
            if found is not None and found not in data:
                content = load(found) if load is not None else None
                if content is None:
                    found, problem = None, "missing"
                else:
                    data[found] = content
                    step()
                    first[found] = read(content, found, limits)
                    pending.append(found)
            edges[path][target] = (found, problem)
    final = _resolve(first, edges, data, limits, step)
    results = [final[s.path] for s in sources]
    if labels:
        results = [_with_label_warning(r) for r in results]
    return results


def _resolve(
    first: dict[str, Result],
    edges: dict[str, dict[str, tuple[str | None, str | None]]],
    data: dict[str, bytes],
    limits: Limits,
    step: Callable[[], None],
) -> dict[str, Result]:
    """Re-read files with includes after what they include (an iterative depth-first walk)."""
    final: dict[str, Result] = {}
    exported: dict[str, dict[str, Declaration]] = {}
    for root in first:
        if root in final:
            continue
        stack = [root]  # the walk from the root to the file at hand, for cycles
        walking = {root}
        while stack:
            path = stack[-1]
            unvisited = next(
                (
                    found
                    for found, _ in edges.get(path, {}).values()
                    if found is not None and found not in final and found not in walking
                ),
                None,
            )
            if unvisited is not None:
                stack.append(unvisited)
                walking.add(unvisited)
                continue
            stack.pop()
            walking.discard(path)
            includes: dict[str, Include] = {}
            for target, (found, problem) in edges.get(path, {}).items():
                if found is None:
                    kind, _, detail = (problem or "missing").partition(": ")
                    includes[target] = Include(problem=kind, detail=detail)
                elif found in final:
                    includes[target] = Include(declarations=exported[found])
                else:
                    cycle = [*stack[stack.index(found) :], path] if found in walking else [path]
                    includes[target] = Include(problem="cycle", detail=" -> ".join([*cycle, found]))
            if includes:
                step()
            result = read(data[path], path, limits, includes) if includes else first[path]
            final[path] = result
            doc = result.document
            exported[path] = {**doc.included, **doc.declarations} if doc else {}
    return final


def _nothing() -> None:
    pass


def _with_label_warning(result: Result) -> Result:
    reason = label_problem(result.path)
    if reason is None:
        return result
    rule = RULES["SDL108"]
    warning = Diagnostic("SDL108", rule.severity, rule.message(path=result.path, reason=reason), 0, 0)
    return Result(result.path, result.text, result.document, [warning, *result.diagnostics])
