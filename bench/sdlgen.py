"""Realistic Animation SDL, generated: what Alias writes for a large animated scene.

Thousands of parameter curves of 10 to 50 vertices (tangents consistent with their types, five
decimals as Alias writes them), NURBS motion paths with thousands of CVs, and a hierarchy that
is both wide and deep, every curve driving a channel. Deterministic for a given seed.
"""

from __future__ import annotations

import random

__all__ = ["generate"]

_CHANNELS = (
    "X Translate",
    "Y Translate",
    "Z Translate",
    "X Rotate",
    "Y Rotate",
    "Z Rotate",
    "X Scale",
    "Y Scale",
    "Z Scale",
)


def _f(value: float) -> str:
    return f"{value:.5f}".rstrip("0").rstrip(".") if "." in f"{value:.5f}" else f"{value:.5f}"


def _parameter_curve(name: str, rng: random.Random) -> str:
    count = rng.randint(10, 50)
    t = float(rng.randint(-20, 20))
    points = []
    value = rng.uniform(-10, 10)
    for _ in range(count):
        points.append((t, value))
        t += rng.choice((1.0, 2.0, 3.0, 5.0, 0.5))
        value += rng.uniform(-3, 3)
    lines = []
    for i, (t, v) in enumerate(points):
        kind = rng.choice(("TAN_SMOOTH", "TAN_SMOOTH", "TAN_FLAT", "TAN_LINEAR", "TAN_SLOW", "TAN_FAST"))
        if kind == "TAN_FLAT":
            slope_in = slope_out = 0.0
        elif kind == "TAN_LINEAR":
            back = points[max(i - 1, 0)]
            ahead = points[min(i + 1, count - 1)]
            slope_in = (v - back[1]) / (t - back[0]) if i else (ahead[1] - v) / (ahead[0] - t)
            slope_out = (ahead[1] - v) / (ahead[0] - t) if i + 1 < count else slope_in
        else:
            slope_in = slope_out = rng.uniform(-2, 2)
        lines.append(
            f"parameter_vertex({_f(t)}, {_f(v)}, {kind}, ({_f(-1.0)}, {_f(-slope_in)}), "
            f"{kind}, ({_f(1.0)}, {_f(slope_out)}))"
        )
    body = ",\n".join(lines)
    pre = rng.choice(("PRE_CONSTANT", "PRE_LINEAR", "PRE_CYCLE", "PRE_OSCILLATE"))
    post = rng.choice(("POST_CONSTANT", "POST_LINEAR", "POST_CYCLE", "POST_OSCILLATE"))
    return f"parameter_curve {name} ( in = {pre}, out = {post}, cvs = (\n{body}\n) );\n"


def _nurbs_curve(name: str, cvs: int, rng: random.Random) -> str:
    degree = 3
    knots = [0.0] * degree + [float(i) for i in range(1, cvs - degree)] + [float(cvs - degree)] * degree
    points = []
    x = y = z = 0.0
    for _ in range(cvs):
        x, y, z = x + rng.uniform(-1, 1), y + rng.uniform(-1, 1), z + rng.uniform(-1, 1)
        points.append(f"cv(({_f(x)}, {_f(y)}, {_f(z)}), {_f(rng.choice((1.0, 1.0, 0.5, 2.0)))})")
    return (
        f"curve {name} ( degree = {degree}, knots = ({', '.join(_f(k) for k in knots)}),\n"
        f"cvs = ( {', '.join(points)} ) );\n"
    )


def generate(target_bytes: int, *, seed: int = 1, depth: int = 200) -> str:
    """About ``target_bytes`` of valid Animation SDL."""
    rng = random.Random(seed)
    definition = ["DEFINITION\n"]
    size = 0
    paths = []
    for i in range(max(1, target_bytes // 2_500_000)):
        name = f"path#{i}"
        text = _nurbs_curve(name, rng.randint(2000, 5000), rng)
        definition.append(
            text + f"motion_curve {name}.motion ( {name}, in = PRE_CONSTANT, out = POST_LINEAR );\n"
        )
        paths.append(f"{name}.motion")
        size += len(text)
    curves = []
    while size < target_bytes:
        name = f"node#{len(curves) // len(_CHANNELS)}.{_CHANNELS[len(curves) % len(_CHANNELS)].replace(' ', '_')}"
        text = _parameter_curve(name, rng)
        definition.append(text)
        curves.append(name)
        size += len(text)
    hierarchy = ["HIERARCHY\n"]
    per_node = len(_CHANNELS)
    nodes = [curves[i : i + per_node] for i in range(0, len(curves), per_node)]
    chain = nodes[:depth]
    for index, group in enumerate(chain):
        hierarchy.append(_block(f"chain{index}", group))
    hierarchy.append("}" * len(chain) + "\n")
    for index, group in enumerate(nodes[depth:]):
        hierarchy.append(_block(f"leaf{index}", group) + "}\n")
    for index, path in enumerate(paths):
        timing = curves[index]
        lines = ["{", f'type "Dag Node" ( rider{index} );']
        lines += [f'channel "{axis} Translate" ( {path} [{axis}] ( {timing} ) );' for axis in "XYZ"]
        hierarchy.append("\n".join(lines) + "\n}\n")
    return "".join(definition) + "".join(hierarchy)


def _block(name: str, curves: list[str]) -> str:
    lines = ["{", f'type "Dag Node" ( {name} );']
    for curve in curves:
        channel = curve.split(".", 1)[1].replace("_", " ")
        lines.append(f'channel "{channel}" ( {curve} );')
    return "\n".join(lines) + "\n"
