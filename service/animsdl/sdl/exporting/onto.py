"""Which node of an existing model each exported node animates (``--onto``), as Alias applies an
animation file to a picked object.

* **By structure** (the default): the first top-level block goes to the chosen root (the model
  node named by ``--root``, else the first node of the model's scene); its child blocks go to
  the root's children in order, and so on down, placeholders included (an empty block keeps the
  position of an object that is not animated). Further top-level blocks go to the root's next
  siblings in order. A block with no node in that position, and everything under it, is
  unmatched.
* **By names**: a block goes to the model node of the same name; a block without a name, or
  whose name no model node has, is unmatched; of several model nodes with one name the first in
  the model's order is taken (the report says so).

The model is described by its node names and children only (``ModelTree``); reading it is the
writer's business (``render.gltf``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .plan import SceneNode

__all__ = ["MATCH_MODES", "Matching", "ModelTree", "NoRoot", "match"]

MATCH_MODES = ("structure", "names")


class NoRoot(ValueError):
    """The root asked for is not in the model, or the model has no node at all."""


@dataclass(frozen=True, slots=True)
class ModelTree:
    """A model's node tree: names, children (indices, in order) and the scene's top nodes."""

    names: Sequence[str | None]
    children: Sequence[Sequence[int]]
    roots: Sequence[int]

    def parent_of(self) -> dict[int, int]:
        return {c: p for p, kids in enumerate(self.children) for c in kids}


@dataclass(frozen=True, slots=True)
class Matching:
    #: Plan node index → model node index.
    node_of: dict[int, int]
    #: Plan node indices without a model node, and why (one entry per unmatched block).
    unmatched: tuple[tuple[int, str], ...]
    #: Model nodes no block went to.
    untouched: tuple[int, ...]
    #: Notes (a name several model nodes share).
    notes: tuple[str, ...]
    #: The model node the first block went to (structure), or None.
    root: int | None


def match(nodes: Sequence[SceneNode], tree: ModelTree, mode: str, root: str | None = None) -> Matching:
    """The matching (see the module); ``NoRoot`` when ``root`` names no model node."""
    if mode == "names":
        found = _by_names(nodes, tree)
        start = None
    else:
        start = _root(tree, root)
        found = _by_structure(nodes, tree, start)
    node_of, unmatched, notes = found
    used = set(node_of.values())
    untouched = tuple(i for i in range(len(tree.names)) if i not in used)
    return Matching(node_of, tuple(unmatched), untouched, tuple(notes), start)


def _root(tree: ModelTree, name: str | None) -> int:
    if name is not None:
        for index, node_name in enumerate(tree.names):
            if node_name == name:
                return index
        raise NoRoot(f"the model has no node named {name!r}")
    if tree.roots:
        return tree.roots[0]
    if tree.names:
        return 0
    raise NoRoot("the model has no node to apply the animation to")


def _by_structure(
    nodes: Sequence[SceneNode], tree: ModelTree, start: int
) -> tuple[dict[int, int], list[tuple[int, str]], list[str]]:
    parent = tree.parent_of()
    siblings = list(tree.children[parent[start]]) if start in parent else list(tree.roots or [start])
    if start not in siblings:
        siblings = [start]
    after = siblings[siblings.index(start) :]
    node_of: dict[int, int] = {}
    unmatched: list[tuple[int, str]] = []
    tops = [i for i, n in enumerate(nodes) if n.parent is None]
    stack: list[tuple[int, int | None]] = [
        (block, after[k] if k < len(after) else None) for k, block in enumerate(tops)
    ][::-1]
    while stack:
        block, target = stack.pop()
        if target is None:
            unmatched.append((block, "no model node in its position"))
            stack.extend((child, None) for child in reversed(nodes[block].children))
            continue
        node_of[block] = target
        kids = tree.children[target]
        stack.extend(
            (child, kids[k] if k < len(kids) else None)
            for k, child in reversed(list(enumerate(nodes[block].children)))
        )
    return node_of, unmatched, []


def _by_names(
    nodes: Sequence[SceneNode], tree: ModelTree
) -> tuple[dict[int, int], list[tuple[int, str]], list[str]]:
    first: dict[str, int] = {}
    counts: dict[str, int] = {}
    for index, name in enumerate(tree.names):
        if name is not None:
            first.setdefault(name, index)
            counts[name] = counts.get(name, 0) + 1
    node_of: dict[int, int] = {}
    unmatched: list[tuple[int, str]] = []
    notes: list[str] = []
    for block, node in enumerate(nodes):
        if node.name is None:
            unmatched.append((block, "the block has no name to match"))
        elif node.name not in first:
            unmatched.append((block, f"no model node is named {node.name!r}"))
        else:
            node_of[block] = first[node.name]
            if counts[node.name] > 1:
                notes.append(
                    f"{counts[node.name]} model nodes are named {node.name!r}: the first is animated"
                )
    return node_of, unmatched, notes
