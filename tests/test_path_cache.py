"""The paths kept between evaluations (``sdl.evaluate.path_cache``): a budget of bytes, the path
in use always kept, and the same values whether a path was kept or built again."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from animsdl.sdl.evaluate import channels, paths
from animsdl.sdl.evaluate.channels import PATHS, Evaluator, channels_in_order
from animsdl.sdl.evaluate.nurbs import Nurbs
from animsdl.sdl.evaluate.path_cache import PathCache, held_bytes
from animsdl.sdl.evaluate.paths import PathEvaluator
from animsdl.sdl.model import Extrapolation
from animsdl.sdl.reading import read

from .test_nurbs import CYLINDER, make_curve


def _path(shift: float = 0.0) -> PathEvaluator:
    cvs = CYLINDER + np.array([shift, 0, 0, 0])
    return PathEvaluator(
        Nurbs(make_curve(3, [0, 0, 0, 1, 1, 1], cvs)), Extrapolation.CONSTANT, Extrapolation.CONSTANT
    )


def test_held_bytes_counts_the_arrays_of_a_path_and_grows_with_its_tables() -> None:
    path = _path()
    before = held_bytes(path)
    assert before >= path.arc.series.speed_series.nbytes + path.arc.series.integral.nbytes
    path(np.linspace(0, 100, 5000))  # many percentages: the inverse table is built
    assert held_bytes(path) > before


def test_the_least_recently_used_paths_go_first_past_the_budget() -> None:
    size = held_bytes(_path())
    cache = PathCache(budget=3 * size)
    built: list[int] = []

    def get(key: int) -> PathEvaluator:
        def build() -> PathEvaluator:
            built.append(key)
            return _path(key)

        return cache.get(key, build)

    for key in (0, 1, 2):
        get(key)
    get(0)  # 0 is now the most recently used: 1 is the oldest
    get(3)
    assert len(cache) == 3 and cache.held <= 3 * size
    get(0), get(2), get(3)
    assert built == [0, 1, 2, 3]
    get(1)
    assert built == [0, 1, 2, 3, 1]


def test_the_path_in_use_is_kept_whatever_its_size() -> None:
    cache = PathCache(budget=1)
    first = cache.get("a", _path)
    assert cache.get("a", lambda: _path(1.0)) is first and len(cache) == 1
    cache.get("b", lambda: _path(2.0))
    assert len(cache) == 1 and cache.get("b", _path) is not first


#: A timing curve from frame 1 to 30 over the whole path, and a node's channels through it.
_TIMING = (
    "parameter_curve t ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( "
    "pv(1, 0, TAN_LINEAR, (1, 3.5), TAN_LINEAR, (1, 3.5)), "
    "pv(30, 100, TAN_LINEAR, (1, 3.5), TAN_LINEAR, (1, 3.5)) ) );\n"
)
_WARPED = 'channel "X Translate" ( m{p} [X] ( t ) ); channel "Y Translate" ( m{p} [Y] ( t ) ); channel "Z Translate" ( m{p} [Z] );'


def _many_paths(count: int, channels: str = 'channel "X Translate" ( m{p} [X] );') -> bytes:
    """``count`` cubic motion paths of 12 CVs (one CV apart each), each driving the channels
    ``channels`` of a node of its own (``{p}``: the path's number)."""
    parts = ["DEFINITION\n", _TIMING]
    hierarchy = ["HIERARCHY\n"]
    for p in range(count):
        points = ", ".join(f"cv(({i + p / 100!r}, {(i * 7) % 5}, {(i * 3) % 4}), 1)" for i in range(12))
        knots = ", ".join(map(repr, [0.0, 0.0, *map(float, range(10)), 9.0, 9.0]))
        parts.append(f"curve c{p} ( degree = 3, knots = ( {knots} ), cvs = ( {points} ) );\n")
        parts.append(f"motion_curve m{p} ( c{p} );\n")
        hierarchy.append(f'{{ type "Dag Node" ( n{p} ); {channels.format(p=p)} }}\n')
    return ("".join(parts) + "".join(hierarchy)).encode()


def test_a_file_of_many_paths_keeps_the_budget_and_the_same_values(monkeypatch: pytest.MonkeyPatch) -> None:
    """Paths beyond the budget are built again, never kept by the document: same values."""
    count = 40
    doc = read(_many_paths(count)).document
    assert doc is not None
    times = np.linspace(0.0, 100.0, 41)
    refs = channels_in_order(doc)
    PATHS.clear()
    kept = [Evaluator(doc).channel(r.channel, times) for r in refs]
    every_path = PATHS.held  # all forty, within the default budget
    assert len(PATHS) == count
    small = PathCache(budget=held_bytes(_path()))
    monkeypatch.setattr(channels, "PATHS", small)
    tracemalloc.start()
    try:
        evaluator = Evaluator(doc)
        rebuilt = [evaluator.channel(r.channel, times) for r in refs]
        held = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    # The evaluator (alive) holds the paths' keys, not the paths: about two paths' worth.
    assert len(small) <= 2 and held < every_path / 4
    for a, b in zip(kept, rebuilt, strict=True):
        assert a is not None and b is not None
        np.testing.assert_array_equal(a, b)


def test_the_paths_a_plan_follows_are_built_a_group_at_a_time(monkeypatch: pytest.MonkeyPatch) -> None:
    """An evaluator told the channels it is about to evaluate builds a path that is not kept
    with the next ones the plan follows (``GROUP_PATHS`` of them, ``GROUP_CVS`` CVs at most):
    100 paths of 12 CVs in groups of 42 (512 CVs); the values are those of each built alone."""
    doc = read(_many_paths(100)).document
    assert doc is not None
    refs = channels_in_order(doc)
    times = np.linspace(0.0, 100.0, 41)
    groups: list[int] = []
    real = paths.build_paths

    def counted(specs: list[tuple[Nurbs, Extrapolation, Extrapolation]]) -> list[PathEvaluator]:
        groups.append(len(specs))
        return real(specs)

    monkeypatch.setattr(channels, "build_paths", counted)
    PATHS.clear()
    planned = Evaluator(doc, [r.channel for r in refs])
    together = [planned.channel(r.channel, times) for r in refs]
    assert groups == [42, 42, 16]
    PATHS.clear()
    groups.clear()
    alone = [Evaluator(doc).channel(r.channel, times) for r in refs]
    assert groups == [1] * 100
    for a, b in zip(together, alone, strict=True):
        assert a is not None and b is not None and a.tobytes() == b.tobytes()


def test_a_path_built_ahead_is_kept_within_the_budget_and_never_displaces_the_one_in_use() -> None:
    size = held_bytes(_path())
    cache = PathCache(budget=2 * size)
    in_use = cache.get("in use", _path)
    for key in range(3):
        cache.add(key, _path(key + 1.0))
    assert "in use" in cache and 2 in cache and 0 not in cache
    assert cache.held <= 2 * size + size and cache.get("in use", lambda: _path(9.0)) is in_use
    cache.add(2, _path(5.0))  # already kept: the one kept stays
    assert cache.get(2, _path) is not None and len(cache) == 2


def test_a_plan_samples_the_paths_it_follows_a_group_at_a_time(monkeypatch: pytest.MonkeyPatch) -> None:
    """An evaluator told its plan works out the points of the next paths that channels follow
    through the same warps (so at the same inputs) with those of the channel asked
    (``path_points``): 100 paths in groups of 42, 42 and 16 per chain of warps, each group once
    although the channels alternate between warps and axes; the values are those of each
    channel evaluated alone."""
    doc = read(_many_paths(100, _WARPED)).document
    assert doc is not None
    refs = channels_in_order(doc)
    times = np.arange(0.0, 40.0)
    sizes: list[int] = []
    real = paths.path_points

    def counted(group: list[PathEvaluator], percent: np.ndarray) -> list[np.ndarray]:
        sizes.append(len(group))
        return real(group, percent)

    monkeypatch.setattr(channels, "path_points", counted)
    PATHS.clear()
    planned = Evaluator(doc, [r.channel for r in refs])
    together = [planned.channel(r.channel, times) for r in refs]
    assert sorted(sizes) == sorted([42, 42, 16] * 2)
    PATHS.clear()
    alone = [Evaluator(doc).channel(r.channel, times) for r in refs]
    assert sorted(sizes) == sorted([42, 42, 16] * 2)
    for a, b in zip(together, alone, strict=True):
        assert a is not None and b is not None and a.tobytes() == b.tobytes()


def test_a_document_keeps_paths_in_proportion_to_its_size(monkeypatch: pytest.MonkeyPatch) -> None:
    """What one document puts in the shared cache is at most ``_KEPT_PER_BYTE`` bytes of paths
    per byte of its text (and ``_KEPT_LEAST``, none here), overshot by a path or two: the other
    paths are built, used and let go; the values are those of a cache that keeps them all."""
    doc = read(_many_paths(100)).document
    assert doc is not None
    refs = channels_in_order(doc)
    times = np.linspace(0.0, 100.0, 41)
    PATHS.clear()
    every = [Evaluator(doc, [r.channel for r in refs]).channel(r.channel, times) for r in refs]
    assert len(PATHS) == 100
    one = PATHS.held / len(PATHS)  # the paths differ by one CV: about the same size each
    PATHS.clear()
    monkeypatch.setattr(channels, "_KEPT_LEAST", 0)
    evaluator = Evaluator(doc, [r.channel for r in refs])
    bounded = [evaluator.channel(r.channel, times) for r in refs]
    allowance = channels._KEPT_PER_BYTE * len(doc.text)
    assert 0 < PATHS.held <= allowance + 3 * one and len(PATHS) < 100
    for a, b in zip(every, bounded, strict=True):
        assert a is not None and b is not None and a.tobytes() == b.tobytes()


def test_a_path_evicted_while_the_last_is_measured_is_built_again() -> None:
    """The path in use grows (its inverse table) and is measured when another is asked for:
    past the budget, that may evict the very path asked for, which is then built again."""
    size = held_bytes(_path())
    cache = PathCache(budget=2 * size)
    first = cache.get("a", _path)
    cache.add("b", _path(1.0))
    first(np.linspace(0, 100, paths._FEW_SAMPLES + 1))  # its table is built: it grows
    built: list[str] = []

    def build() -> PathEvaluator:
        built.append("b")
        return _path(1.0)

    assert cache.get("b", build) is not None and built == ["b"]
    assert "b" in cache and cache.held <= 2 * size + held_bytes(first)
