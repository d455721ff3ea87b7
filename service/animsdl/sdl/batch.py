"""Several files read together, their ``#include`` lines resolved against one another.

Every file's ``#include`` lines are found first, exactly as the parser finds them (not inside
comments or strings) but without parsing. The include graph is then walked without recursion: a
target that does not resolve is SDL106, an ``#include`` closing a cycle is SDL107, and each file
is read once, after the files it includes, with their declarations (and those they include)
visible. Those declarations are shared (``scope``), never copied, so a chain of files costs time
and memory in proportion to its length. Where targets are looked for is the caller's choice (``FindInclude``):
among the batch's own paths (the API and the CI webhook, where paths are labels only) or on disk
beside the including file (the command line).

A file is known by its path with ``./`` parts and separators normalised, so ``./a.sdl`` and
``a.sdl`` are one file whichever comes first; of two files sent under one such path the first
stands for every ``#include`` (the API refuses such a batch before it gets here).
"""

from __future__ import annotations

import posixpath
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

from .reading import DEFAULT_LIMITS, Include, Limits, Result, include_targets, label_problem, read
from .scope import Exports, Library, Visible

__all__ = ["BatchPlan", "FindInclude", "Source", "find_in_batch", "label_problem", "plan_batch", "read_batch"]


@dataclass(frozen=True, slots=True)
class Source:
    path: str
    data: bytes


#: ``(including path, target) -> (path of the target, problem)``: exactly one is not None;
#: the problem is ``"missing"`` or ``"unsafe: <why>"``, ``<why>`` an SDL106 variant
#: (``"absolute"``, or ``"climbs"`` out of the batch with ``..``).
FindInclude = Callable[[str, str], tuple[str | None, str | None]]
#: Reads a located path that is not in the batch (on disk), or None.
Load = Callable[[str], bytes | None]


def file_key(path: str) -> str:
    """The name a file is known by in a batch: ``./`` and repeated separators normalised."""
    return posixpath.normpath(path.replace("\\", "/"))


def find_in_batch(paths: Sequence[str]) -> FindInclude:
    """Targets relative to the including file's folder, then to the batch's root; never outside."""
    known: dict[str, str] = {}
    for path in paths:
        known.setdefault(file_key(path), path)

    def locate(including: str, target: str) -> tuple[str | None, str | None]:
        target = target.replace("\\", "/")
        if label_problem(target) == "default":
            return None, "unsafe: absolute"
        # An including path is a label too: an absolute one is taken from the batch's root.
        folder = posixpath.dirname(posixpath.normpath(including.replace("\\", "/").lstrip("/")))
        for base in (folder, ""):
            candidate = posixpath.normpath(posixpath.join(base, target))
            if candidate.startswith("../") or candidate == "..":
                continue
            if candidate in known:
                return known[candidate], None
        if posixpath.normpath(posixpath.join(folder, target)).startswith(".."):
            return None, "unsafe: climbs"
        return None, "missing"

    return locate


#: What one ``#include`` target of a file leads to: the file (by number) or why not.
_Edge = tuple[str, int | None, str | None]


@dataclass(slots=True)
class _File:
    path: str
    data: bytes
    edges: tuple[_Edge, ...] = ()


@dataclass(frozen=True, slots=True)
class BatchPlan:
    """A batch with its include graph found: the sources (``sources`` of them, numbered in
    order) then the files found on disk, each with the files its ``#include`` lines lead to.

    ``read`` reads any union of ``groups()`` on its own and gives each file there the result
    it has in the whole batch: a file's result depends on the files it reaches alone, and the
    walk visits them in the same order (so a process pool can read the groups apart).
    """

    files: tuple[_File, ...]
    sources: int
    labels: bool

    def groups(self) -> list[list[int]]:
        """The files that include one another, directly or not, as groups of numbers
        (ascending), ordered by their first number; every file is in exactly one."""
        parent = list(range(len(self.files)))

        def root(n: int) -> int:
            while parent[n] != n:
                parent[n] = parent[parent[n]]
                n = parent[n]
            return n

        for number, file in enumerate(self.files):
            for _, found, _ in file.edges:
                if found is not None:
                    a, b = root(number), root(found)
                    parent[max(a, b)] = min(a, b)
        members: dict[int, list[int]] = {}
        for number in range(len(self.files)):
            members.setdefault(root(number), []).append(number)
        return list(members.values())

    def part(self, numbers: Sequence[int]) -> BatchPlan:
        """The files ``numbers`` (whole groups) as a plan of their own, numbered in the same
        order (the sources among them first, as here): what one process of a pool reads."""
        chosen = sorted(numbers)
        local = {number: index for index, number in enumerate(chosen)}
        files = tuple(
            _File(
                self.files[n].path,
                self.files[n].data,
                tuple((t, None if f is None else local[f], p) for t, f, p in self.files[n].edges),
            )
            for n in chosen
        )
        return BatchPlan(files, sum(1 for n in chosen if n < self.sources), self.labels)

    def read(
        self,
        numbers: Sequence[int],
        limits: Limits,
        between: Callable[[], None] | None = None,
        *,
        report: bool = False,
    ) -> dict[int, Result]:
        """The results of the files ``numbers`` (whole groups), by number.

        A file found on disk is read listing no diagnostic: only its declarations are used (no
        report shows it). With ``report`` the sources are one report's files, so once the
        sources before one (all of them read) list ``max_report_diagnostics``, it is read
        listing none too, as the report will show it (``Result.listing_at_most(0)``): its
        diagnostics only counted, a tenth of the work of ten thousand listed. The counts and
        the document are those of a read listing every diagnostic.
        """
        walk = _Walk(list(self.files), self.sources, limits, self.labels, between or _nothing, report)
        return walk.resolve(sorted(numbers))


def plan_batch(
    sources: Sequence[Source],
    *,
    locate: FindInclude | None = None,
    load: Load | None = None,
    labels: bool = True,
) -> BatchPlan:
    """Every file's ``#include`` targets located (``load`` reads those not in the batch), without
    reading any file."""
    locate = locate or find_in_batch([s.path for s in sources])
    files = [_File(s.path, s.data) for s in sources]
    numbers: dict[str, int] = {}
    for number, file in enumerate(files):
        numbers.setdefault(file_key(file.path), number)
    pending = list(range(len(files)))
    while pending:
        file = files[pending.pop()]
        edges: list[_Edge] = []
        for target in dict.fromkeys(include_targets(file.data)):
            found, problem = locate(file.path, target)
            known = None if found is None else numbers.get(file_key(found))
            if found is not None and known is None:
                content = load(found) if load is not None else None
                if content is None:
                    problem = "missing"
                else:
                    known = numbers[file_key(found)] = len(files)
                    files.append(_File(found, content))
                    pending.append(known)
            edges.append((target, known, problem))
        file.edges = tuple(edges)
    return BatchPlan(tuple(files), len(sources), labels)


def read_batch(
    sources: Sequence[Source],
    limits: Limits = DEFAULT_LIMITS,
    *,
    locate: FindInclude | None = None,
    load: Load | None = None,
    labels: bool = True,
    between: Callable[[], None] | None = None,
    report: bool = False,
) -> list[Result]:
    """One result per source, in order. ``labels``: paths are labels (SDL108 for unsafe ones).

    ``between`` is called before each file is read: it may raise to stop a long batch there,
    which is how a caller's deadline stops it. ``report``: the sources are one report's files
    (``BatchPlan.read``).
    """
    plan = plan_batch(sources, locate=locate, load=load, labels=labels)
    final = plan.read(range(len(plan.files)), limits, between, report=report)
    return [final[number] for number in range(len(sources))]


def _nothing() -> None:
    return None


@dataclass(slots=True)
class _Walk:
    """One ``BatchPlan.read``: the files read so far and what the report has listed."""

    files: list[_File]
    sources: int
    limits: Limits
    labels: bool
    step: Callable[[], None]
    report: bool
    final: dict[int, Result] = field(default_factory=dict)
    #: The first source not read yet, and what the sources before it list.
    waiting: int = 0
    listed: int = 0

    def resolve(self, roots: list[int]) -> dict[int, Result]:
        """Read files with includes after what they include (an iterative depth-first walk
        from each of ``roots`` in turn, ascending; every file they reach is among them)."""
        files, final = self.files, self.final
        library = Library()
        exported: dict[int, Exports] = {}
        for root in roots:
            if root in final:
                continue
            stack = [root]  # the walk from the root to the file at hand, for cycles
            walking = {root}
            while stack:
                number = stack[-1]
                file = files[number]
                unvisited = next(
                    (n for _, n, _ in file.edges if n is not None and n not in final and n not in walking),
                    None,
                )
                if unvisited is not None:
                    stack.append(unvisited)
                    walking.add(unvisited)
                    continue
                stack.pop()
                walking.discard(number)
                includes: dict[str, Include] = {}
                for target, found, problem in file.edges:
                    if found is None:
                        kind, _, detail = (problem or "missing").partition(": ")
                        includes[target] = Include(problem=kind, detail=detail)
                    elif found in final:
                        includes[target] = Include(declarations=exported[found])
                    else:
                        cycle = [*stack[stack.index(found) :], number] if found in walking else [number]
                        chain = " -> ".join(files[n].path for n in [*cycle, found])
                        includes[target] = Include(problem="cycle", detail=chain)
                self.step()
                result = self._read(number, includes)
                self._done(number, result)
                doc = result.document
                seen = doc.included if doc is not None and isinstance(doc.included, Visible) else Visible()
                exported[number] = library.export(doc.declarations if doc is not None else {}, seen)
        return final

    def _read(self, number: int, includes: dict[str, Include]) -> Result:
        """File ``number``, listing none where nothing it lists would be shown."""
        file, limits = self.files[number], self.limits
        past_report = self.report and number == self.waiting and self.listed >= limits.max_report_diagnostics
        if number < self.sources and not past_report:
            return read(file.data, file.path, limits, includes, labels=self.labels)
        quiet = read(file.data, file.path, replace(limits, max_diagnostics=0), includes, labels=self.labels)
        return quiet.listing_at_most(0, limits.max_report_diagnostics) if past_report else quiet

    def _done(self, number: int, result: Result) -> None:
        self.final[number] = result
        while self.waiting < self.sources and self.waiting in self.final:
            diagnostics = self.final[self.waiting].diagnostics
            self.listed += sum(d.code != "SDL209" for d in diagnostics)
            self.waiting += 1
