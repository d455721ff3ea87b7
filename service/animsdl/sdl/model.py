"""The core's document model: what a file declares and how its hierarchy uses it.

Compact on purpose: bulky data (a curve's vertices, a NURBS curve's knots and CVs) is held in
numpy arrays that the evaluator uses as they are, and every element keeps the character offsets
it was read from so that a check can point at it. The JSON documents of the service are built
from this model by ``documents``; nothing here knows about JSON.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any, TypeAlias, TypeVar, overload

import numpy as np
import numpy.typing as npt

from .codes import NO_ERRORS
from .offsets import Span, make_span
from .skipped import Skipped, SkippedList
from .slopes import slopes
from .tree import Tree

__all__ = [
    "EXTRAPOLATION_WORDS",
    "NO_CVS",
    "NO_NUMBERS",
    "NO_PAIRS",
    "NO_VERTEX_NUMBERS",
    "NO_VERTEX_WORDS",
    "NO_WORDS",
    "TANGENT_WORDS",
    "Action",
    "ActionRef",
    "Body",
    "Channel",
    "Curve",
    "Declaration",
    "Directive",
    "Document",
    "Extrapolation",
    "Hierarchy",
    "IKHandle",
    "Item",
    "MotionCurve",
    "Node",
    "ParameterCurve",
    "Reference",
    "Scalar",
    "Tangent",
    "Triple",
    "location",
]

FloatArray: TypeAlias = npt.NDArray[np.float64]
IntArray: TypeAlias = npt.NDArray[np.int8]


@dataclass(frozen=True, slots=True)
class Directive:
    """A preprocessor line: ``#include`` targets are resolved by the caller (SDL106)."""

    name: str
    start: int
    end: int
    target: str | None


class Extrapolation(IntEnum):
    CONSTANT = 0
    LINEAR = 1
    CYCLE = 2
    OSCILLATE = 3
    IDENTITY = 4


class Tangent(IntEnum):
    SMOOTH = 0
    LINEAR = 1
    FLAT = 2
    STEP = 3
    SLOW = 4
    INOUT = 5
    FAST = 6
    FIXED = 7


#: Keyword → tangent type; ``TAN_IN_OUT`` is accepted and reported as ``TAN_INOUT``.
TANGENT_WORDS: dict[str, Tangent] = {f"TAN_{t.name}": t for t in Tangent} | {"TAN_IN_OUT": Tangent.INOUT}
#: Keyword → (prefix, type) for ``PRE_CONSTANT`` ... ``POST_IDENTITY``.
EXTRAPOLATION_WORDS: dict[str, tuple[str, Extrapolation]] = {
    f"{prefix}_{e.name}": (prefix, e) for prefix in ("PRE", "POST") for e in Extrapolation
}


@dataclass(frozen=True, slots=True)
class Reference:
    """An item of a ``cvs`` list written as the name of a vertex or CV declared on its own
    (reference §3.5): the list holds a row of NaN for it until ``checks.items`` resolves it."""

    index: int
    name: str
    span: Span


def _empty(*shape: int, dtype: type = np.float64) -> npt.NDArray[Any]:
    """An empty array that nothing can write in, shared by every declaration that has no rows:
    a new one a field cost a call and an object each (six a parameter curve), and most are
    replaced once the file is read."""
    empty: npt.NDArray[Any] = np.zeros(shape, dtype)
    empty.flags.writeable = False
    return empty


_Array = TypeVar("_Array", bound=npt.NDArray[Any])

#: The shared empty arrays: a parameter curve's, an item's or a curve's before (or without) rows.
NO_NUMBERS: FloatArray = _empty(0)
NO_WORDS: IntArray = _empty(0, dtype=np.int8)
NO_PAIRS: FloatArray = _empty(0, 2)
NO_CVS: FloatArray = _empty(0, 4)
NO_VERTEX_NUMBERS: FloatArray = _empty(0, 6)
NO_VERTEX_WORDS: IntArray = _empty(0, 2, dtype=np.int8)


def _shared(array: _Array) -> Callable[[], _Array]:
    """A field's default of ``array`` itself (a dataclass takes no array as a default: it has no
    hash), made without a Python call (``repeat``'s ``__next__`` is C)."""
    return itertools.repeat(array).__next__


@dataclass(slots=True, eq=False, repr=False)
class Item:
    """A ``parameter_vertex``/``pv`` or ``cv`` declared with a name, for ``cvs`` lists to use by
    name (reference §3.5): its one row, read as the same item in a list would be."""

    #: ``"parameter_vertex"`` or ``"cv"`` (whichever keyword spelling was written).
    kind: str
    name: str
    span: Span
    name_span: Span
    #: From the keyword to the literal's ``)``: the checks point inside it as inside a list item.
    literal_span: Span
    #: The item's numbers and words (``numbers``, ``words``), or with ``_row`` the arrays of
    #: the file's named items of its kind, its row the ``_row``-th: a view of its own was 112
    #: bytes, a fifth of what a file of named CVs holds.
    _numbers: FloatArray = field(default_factory=_shared(NO_NUMBERS), repr=False)
    _words: IntArray = field(default_factory=_shared(NO_WORDS), repr=False)
    _row: int = field(default=-1, repr=False)
    errors: frozenset[str] = NO_ERRORS

    def __repr__(self) -> str:
        return (
            f"Item(kind={self.kind!r}, name={self.name!r}, span={self.span!r}, name_span={self.name_span!r}, "
            f"literal_span={self.literal_span!r}, numbers={self.numbers!r}, words={self.words!r}, "
            f"errors={self.errors!r})"
        )

    @property
    def numbers(self) -> FloatArray:
        """Its numbers as a list item's row holds them (a vertex's six, a CV's four)."""
        return self._numbers if self._row < 0 else self._numbers[self._row]

    @property
    def words(self) -> IntArray:
        """Its keywords (a vertex's tangent types; none for a CV)."""
        return self._words if self._row < 0 else self._words[self._row]

    def hold(self, numbers: FloatArray, words: IntArray, row: int = -1) -> None:
        """Give the item its numbers and words, or (``row``) its row of arrays of such rows."""
        self._numbers, self._words, self._row = numbers, words, row


@dataclass(slots=True, eq=False)
class Curve:
    """A NURBS curve as written: ``knots`` in the Alias convention (or textbook, SDL315)."""

    name: str
    span: Span
    name_span: Span
    degree: int | None = None
    knots: FloatArray = field(default_factory=_shared(NO_NUMBERS))
    #: One row ``(x, y, z, w)`` per CV, Cartesian coordinates and weight.
    cvs: FloatArray = field(default_factory=_shared(NO_CVS))
    #: The list spans, for diagnostics about a knot or a CV (items found by re-reading).
    knots_span: Span | None = None
    cvs_span: Span | None = None
    #: CVs of the list written by name, in list order.
    references: tuple[Reference, ...] = ()
    #: Codes of the errors that make the curve unusable; empty when it can be evaluated. Sets
    #: of codes are frozen and shared (a file of a million broken declarations holds a few).
    errors: frozenset[str] = NO_ERRORS

    kind = "curve"

    def alias_knots(self) -> FloatArray:
        """The knots in the Alias convention (n + degree - 1), dropping a textbook vector's ends."""
        if self.degree is not None and len(self.knots) == len(self.cvs) + self.degree + 1:
            return self.knots[1:-1]
        return self.knots

    def domain(self) -> tuple[float, float] | None:
        """The parameter domain ``[k[degree-1], k[n-1]]`` of the Alias knots, once the degree and
        the knot count are sound; ``None`` before."""
        knots = self.alias_knots()
        if self.degree is None or self.degree < 1 or len(knots) != len(self.cvs) + self.degree - 1:
            return None
        return float(knots[self.degree - 1]), float(knots[len(self.cvs) - 1])


@dataclass(slots=True, eq=False)
class ParameterCurve:
    """An animation curve: its vertices as rows in file order, their columns as views.

    ``numbers`` holds a row per vertex, ``time, value, in_x, in_y, out_x, out_y``, and ``words``
    its tangent types, ``in, out`` (the layout of a vertex in a list, and of a named ``Item``).
    ``times``, ``values``, the tangent pairs and types are views of them, made when asked for:
    six views kept a curve were 640 bytes, the most of what a file of small curves holds. A
    write into a view writes the curve's rows. ``from_columns`` makes a curve from the columns.
    """

    name: str
    span: Span
    name_span: Span
    pre: Extrapolation = Extrapolation.CONSTANT
    post: Extrapolation = Extrapolation.CONSTANT
    numbers: FloatArray = field(default_factory=_shared(NO_VERTEX_NUMBERS))
    words: IntArray = field(default_factory=_shared(NO_VERTEX_WORDS))
    cvs_span: Span | None = None
    #: Vertices of the list written by name, in list order.
    references: tuple[Reference, ...] = ()
    errors: frozenset[str] = NO_ERRORS
    _slopes: tuple[FloatArray, FloatArray] | None = field(default=None, repr=False)

    kind = "parameter_curve"

    @classmethod
    def from_columns(
        cls,
        name: str,
        span: Span,
        name_span: Span,
        pre: Extrapolation,
        post: Extrapolation,
        times: npt.ArrayLike,
        values: npt.ArrayLike,
        in_types: npt.ArrayLike,
        out_types: npt.ArrayLike,
        in_tangents: npt.ArrayLike,
        out_tangents: npt.ArrayLike,
    ) -> ParameterCurve:
        """A curve of the vertices whose columns are given (copied into its rows)."""
        numbers = np.column_stack(
            (
                np.asarray(times, dtype=np.float64),
                np.asarray(values, dtype=np.float64),
                np.asarray(in_tangents, dtype=np.float64).reshape(-1, 2),
                np.asarray(out_tangents, dtype=np.float64).reshape(-1, 2),
            )
        )
        words = np.column_stack((np.asarray(in_types, dtype=np.int8), np.asarray(out_types, dtype=np.int8)))
        return cls(name, span, name_span, pre, post, numbers.reshape(-1, 6), words.reshape(-1, 2))

    @property
    def times(self) -> FloatArray:
        return self.numbers[:, 0]

    @property
    def values(self) -> FloatArray:
        return self.numbers[:, 1]

    @property
    def in_tangents(self) -> FloatArray:
        """``(x, y)`` in-tangent pairs as written, one row per vertex."""
        return self.numbers[:, 2:4]

    @property
    def out_tangents(self) -> FloatArray:
        return self.numbers[:, 4:6]

    @property
    def in_types(self) -> IntArray:
        return self.words[:, 0]

    @property
    def out_types(self) -> IntArray:
        return self.words[:, 1]

    def standing(self) -> npt.NDArray[np.bool_]:
        """Which vertices the curve is made of: of two at the same time (SDL321) the later stands,
        as in Alias, where a key set at a time that has one replaces it."""
        keep = np.ones(len(self.times), dtype=bool)
        keep[:-1] = self.times[:-1] != self.times[1:]
        return keep

    def tangent_slopes(self, keep: bool = True) -> tuple[FloatArray, FloatArray]:
        """In- and out-slopes of every vertex (computed once, after the vertices are read).

        ``keep=False`` for a caller that needs them once (the JSON of a document): two arrays
        a curve kept for nothing were a tenth of the memory of a file of small curves."""
        found = self._slopes
        if found is None:
            found = (slopes(self.in_tangents), slopes(self.out_tangents))
            if keep:
                self._slopes = found
        return found


@dataclass(slots=True, eq=False)
class MotionCurve:
    name: str
    span: Span
    name_span: Span
    curve: str | None = None
    curve_span: Span | None = None
    pre: Extrapolation = Extrapolation.CONSTANT
    post: Extrapolation = Extrapolation.CONSTANT
    errors: frozenset[str] = NO_ERRORS

    kind = "motion_curve"


@dataclass(slots=True, eq=False)
class Scalar:
    name: str
    span: Span
    name_span: Span
    value: float | None = None
    errors: frozenset[str] = NO_ERRORS

    kind = "scalar"


@dataclass(slots=True, eq=False)
class Triple:
    name: str
    span: Span
    name_span: Span
    value: tuple[float, float, float] | None = None
    errors: frozenset[str] = NO_ERRORS

    kind = "triple"


Action: TypeAlias = ParameterCurve | MotionCurve | Scalar
Declaration: TypeAlias = Curve | ParameterCurve | MotionCurve | Scalar | Triple | Item | Skipped


def location(declaration: Declaration) -> str:
    """A declaration's logical location in diagnostics (``where``, service §1): ``curve:c``,
    ``action:a`` for actions and other declarations, ``parameter_vertex:k1`` or ``cv:u0``."""
    if isinstance(declaration, Item):
        return f"{declaration.kind}:{declaration.name}"
    return f"{'curve' if isinstance(declaration, Curve) else 'action'}:{declaration.name}"


@dataclass(slots=True, eq=False)
class ActionRef:
    """``NAME [AXIS] ( warp, ... )`` as written in a channel statement."""

    name: str
    span: Span
    axis: str | None = None
    axis_span: Span | None = None
    #: A tuple, shared when empty: most channels have no warp, and a list each would cost more
    #: than the reference itself.
    warps: tuple[ActionRef, ...] = ()

    def chain(self) -> list[ActionRef]:
        """Base first, then every warp in document order (pre-order), flattening nesting.

        ``A(W1(W2), W3)`` and ``A(W1, W2, W3)`` both give ``[A, W1, W2, W3]``: the channel's value
        is ``A(W1(W2(W3(t))))``, the last warp applied first.
        """
        if not self.warps:
            return [self]
        result: list[ActionRef] = []
        stack = [self]
        while stack:
            ref = stack.pop()
            result.append(ref)
            stack.extend(reversed(ref.warps))
        return result


@dataclass(slots=True, eq=False)
class Channel:
    #: The canonical channel name when the item type knows it, else as written.
    name: str
    written: str
    span: Span
    name_span: Span
    action: ActionRef
    #: Codes explaining why the channel cannot be evaluated (set by the checks); empty if sound.
    errors: frozenset[str] = NO_ERRORS


@dataclass(slots=True, eq=False)
class Body:
    """What one brace block of HIERARCHY says: kept only for a block that holds a statement.

    ``item_type`` is None until a type statement gives one; ``id`` is the block's node id.
    """

    id: str
    item_type: str | None = None
    item_type_written: str | None = None
    type_span: Span | None = None
    arguments: list[str | float] = field(default_factory=list)
    argument_spans: list[Span] = field(default_factory=list)
    arguments_span: Span | None = None
    name: str | None = None
    channels: list[Channel] = field(default_factory=list)


#: What a placeholder block says: nothing (never changed; a block that says something has its own).
_NOTHING = Body("")


class Node:
    """One brace block of HIERARCHY, made when asked for: a view of a row of the ``Hierarchy``."""

    __slots__ = ("_tree", "row")

    def __init__(self, tree: Tree[Body], row: int) -> None:
        self._tree = tree
        self.row = row

    @property
    def body(self) -> Body | None:
        return self._tree.bodies.get(self.row)

    @property
    def id(self) -> str:
        return self._tree.node_id(self.row)

    @property
    def span(self) -> Span:
        return make_span(self._tree.starts[self.row], self._tree.ends[self.row])

    @property
    def depth(self) -> int:
        return self._tree.depth(self.row)

    @property
    def children(self) -> list[Node]:
        return [Node(self._tree, row) for row in self._tree.children(self.row)]

    def _says(self) -> Body:
        return self._tree.bodies.get(self.row, _NOTHING)

    @property
    def item_type(self) -> str | None:
        return self._says().item_type

    @property
    def item_type_written(self) -> str | None:
        return self._says().item_type_written

    @property
    def type_span(self) -> Span | None:
        return self._says().type_span

    @property
    def arguments(self) -> list[str | float]:
        return list(self._says().arguments)

    @property
    def argument_spans(self) -> list[Span]:
        return list(self._says().argument_spans)

    @property
    def arguments_span(self) -> Span | None:
        return self._says().arguments_span

    @property
    def name(self) -> str | None:
        return self._says().name

    @property
    def channels(self) -> list[Channel]:
        return list(self._says().channels)

    def __repr__(self) -> str:
        return f"Node({self.id!r}, item_type={self.item_type!r})"


class Hierarchy(Tree[Body], Sequence[Node]):
    """The blocks of HIERARCHY (``tree``); as a sequence, the top-level nodes."""

    __slots__ = ()

    def __len__(self) -> int:
        return self.root_count

    @overload
    def __getitem__(self, index: int) -> Node: ...

    @overload
    def __getitem__(self, index: slice) -> list[Node]: ...

    def __getitem__(self, index: int | slice) -> Node | list[Node]:
        if isinstance(index, slice):
            return [Node(self, row) for row in list(self.children(-1))[index]]
        if index == 0 and len(self):
            return Node(self, 0)
        return Node(self, list(self.children(-1))[index])

    def __iter__(self) -> Iterator[Node]:
        return (Node(self, row) for row in self.children(-1))

    def nodes(self) -> list[Node]:
        """Every node, depth-first in document order (one object each: for small files)."""
        return [Node(self, row) for row in range(self.node_count)]


@dataclass(slots=True, eq=False)
class IKHandle:
    id: str
    span: Span
    solver: str | None = None
    type_span: Span | None = None
    arguments: list[str | float] = field(default_factory=list)
    arguments_span: Span | None = None
    handle: str | None = None
    root: str | None = None
    end_effector: str | None = None
    channels: list[Channel] = field(default_factory=list)


@dataclass(slots=True, eq=False)
class Document:
    """Everything read from one file."""

    text: str
    declarations: dict[str, Declaration] = field(default_factory=dict)
    skipped: SkippedList = field(default_factory=SkippedList)
    ik: list[IKHandle] = field(default_factory=list)
    hierarchy: Hierarchy = field(default_factory=Hierarchy)
    directives: list[Directive] = field(default_factory=list)
    #: Section titles in the order they appear, with the offset of each.
    sections: list[tuple[str, int]] = field(default_factory=list)
    #: Names counted as used (no SDL420): declared actions a channel names (added by the checks),
    #: names a broken channel statement mentioned, names a list uses for an item.
    mentioned: set[str] = field(default_factory=set)
    #: Declarations brought in by resolved ``#include`` lines (declared in other files): a
    #: read-only view shared with the files included (``scope.Visible``), never a copy.
    included: Mapping[str, Declaration] = field(default_factory=dict)

    def find(self, name: str) -> Declaration | None:
        """A declaration of this file or of a file it includes."""
        found = self.declarations.get(name)
        return found if found is not None else self.included.get(name)

    def has_section(self, title: str) -> bool:
        return any(name == title for name, _ in self.sections)

    def nodes(self) -> list[Node]:
        """Every hierarchy node, depth-first in document order."""
        return self.hierarchy.nodes()

    def bodies(self) -> list[Body]:
        """What the hierarchy's blocks say, in document order, placeholders left out."""
        return self.hierarchy.ordered_bodies()
