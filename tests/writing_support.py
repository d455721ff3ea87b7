"""What the writing tests compare: document models without positions, samples, comments; and
the generated files they run on (hypothesis strategies)."""

from __future__ import annotations

import json
import re
from typing import Any

from hypothesis import strategies as st

from animsdl.documents import document_model, to_json
from animsdl.render.samples import samples_json
from animsdl.sdl.reading import Result
from animsdl.sdl.sampling import SampleRequest, prepare
from animsdl.sdl.syntax.lexer import EOF, scan

from .conftest import FIXTURES

_POSITIONS = frozenset({"range", "related"})
_COMMENT = re.compile(r"//[^\r\n]*|/\*.*?\*/", re.DOTALL)


def _strip(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _strip(v) for k, v in value.items() if k not in _POSITIONS}
    if isinstance(value, list):
        return [_strip(v) for v in value]
    return value


def model(result: Result, *, diagnostics: bool = True) -> dict[str, Any]:
    """The document model as JSON with positions and ranges left out (and messages, which may
    quote a line number); ``diagnostics=False`` leaves the diagnostics and their counts out."""
    data: dict[str, Any] = _strip(json.loads(to_json(document_model(result))))
    if diagnostics:
        data["diagnostics"] = [(d["code"], d["severity"]) for d in data["diagnostics"]]
    else:
        del data["diagnostics"], data["summary"]
    return data


def samples(result: Result) -> str:
    """Every channel and action sampled over the default range, as JSON text (bit for bit)."""
    run = prepare(result, SampleRequest(actions=True))
    data: dict[str, Any] = json.loads("".join(samples_json(run, result.source)))
    del data["diagnostics"]
    return json.dumps(data)


def comments(text: str) -> list[str]:
    """Every comment between tokens, in order (those inside preprocessor lines are their text)."""
    found: list[str] = []
    pos = 1 if text.startswith("\ufeff") else 0
    while True:
        token = scan(text, pos)
        found.extend(_COMMENT.findall(text, pos, token.start))
        if token.kind == EOF:
            return found
        pos = token.end


def valid_fixtures() -> list[str]:
    """Every valid fixture that reads on its own (those of the folders include each other)."""
    return sorted(p.name for p in (FIXTURES / "valid").glob("*.sdl"))


# -- generated files ------------------------------------------------------------------------

_NAMES = st.from_regex(r"[a-z][a-z0-9_#]{0,6}(\.[A-Z][a-z_]{0,5})?", fullmatch=True)
_TANGENTS = st.sampled_from(["TAN_SMOOTH", "TAN_FIXED", "TAN_SLOW", "TAN_FAST", "TAN_INOUT", "TAN_STEP"])
_FLOATS = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


@st.composite
def _number(draw: st.DrawFn) -> str:
    value = draw(_FLOATS)
    style = draw(st.sampled_from(["repr", "short", "exp", "int"]))
    if style == "short":
        return f"{value:.5f}"
    if style == "exp":
        return f"{value:.3e}"
    if style == "int":
        return str(int(value))
    return repr(value)


@st.composite
def _curve(draw: st.DrawFn, name: str) -> str:
    count = draw(st.integers(1, 6))
    times = sorted(draw(st.sets(st.integers(-50, 200), min_size=count, max_size=count)))
    keyword = draw(st.sampled_from(["parameter_curve", "pc"]))
    vertex = draw(st.sampled_from(["parameter_vertex", "pv"]))
    items = []
    for t in times:
        tangent = draw(_TANGENTS)
        slope_in, slope_out = draw(_number()), draw(_number())
        items.append(
            f"{vertex}({t}, {draw(_number())}, {tangent}, (-1, -{slope_in}), {tangent}, (1, {slope_out}))"
        )
    pre = draw(st.sampled_from(["PRE_CONSTANT", "PRE_LINEAR", "PRE_CYCLE", "PRE_OSCILLATE"]))
    post = draw(st.sampled_from(["POST_CONSTANT", "POST_LINEAR", "POST_CYCLE", "POST_OSCILLATE"]))
    return f"{keyword} {name} ( in = {pre}, out = {post}, cvs = ( {', '.join(items)} ) );"


@st.composite
def _block(draw: st.DrawFn, actions: list[str], depth: int) -> str:
    parts = ["{"]
    if draw(st.booleans()):
        parts.append(f'type "Dag Node" ( {draw(_NAMES)} );')
        used = draw(
            st.lists(st.sampled_from(["X Translate", "Y Rotate", "Z Scale", "Visibility"]), unique=True)
        )
        parts.extend(f'channel "{c}" ( {draw(st.sampled_from(actions))} );' for c in used)
    if depth < 4:
        parts.extend(draw(st.lists(_block(actions, depth + 1), max_size=3)))
    parts.append("}")
    return " ".join(parts)


@st.composite
def scenes(draw: st.DrawFn) -> str:
    """A valid scene: scalars, parameter curves (both keyword spellings), a skipped light, a
    hierarchy of nested blocks and placeholders whose channels use them."""
    names = draw(st.lists(_NAMES, min_size=1, max_size=4, unique=True))
    lines = ["DEFINITION", "light spot#1 ( intensity = 1.0 );", "scalar base = 2 * -1.5;"]
    lines.extend(draw(_curve(name)) for name in names)
    lines.append("HIERARCHY")
    lines.extend(draw(st.lists(_block([*names, "base"], 0), min_size=1, max_size=3)))
    return "\n".join(lines) + "\n"


#: What may stand between two tokens: white space, blank lines and comments of every kind.
_SEPARATORS = st.sampled_from(
    [
        " ",
        " ",
        "\n",
        "\t",
        "\n\n\n",
        " /* a */ ",
        "/*b*/",
        " // c\n",
        "\n/* d\n   e */\n",
        "\n// f\n\n",
        "\r\n",
    ]
)


@st.composite
def scrambled(draw: st.DrawFn, text: str) -> str:
    """``text``'s tokens with white space and comments drawn between them (preprocessor lines
    kept on their own lines)."""
    pieces: list[str] = []
    pos = 1 if text.startswith("\ufeff") else 0
    if pos:
        pieces.append("\ufeff")
    while True:
        token = scan(text, pos)
        if token.kind == EOF:
            break
        own = text[token.start : token.end]
        if own.startswith("#"):
            pieces.append(f"\n{own}\n")
        else:
            separator = draw(_SEPARATORS) if pieces else draw(st.sampled_from(["", "/* top */\n"]))
            # A comment right after a division sign would make "//": a line comment, not two tokens.
            if separator.startswith("/") and pieces and pieces[-1].endswith("/"):
                separator = " " + separator
            pieces.append(separator)
            pieces.append(own)
        pos = token.end
    pieces.append(draw(st.sampled_from(["\n", "", " // end"])))
    return "".join(pieces)
