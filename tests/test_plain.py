"""Declarations and hierarchy statements written plainly, read a match at a time
(``syntax.plain``, ``blocks._plain_steps``), and the compiled loop's rows sized by the text.

The fast paths must give exactly the model and diagnostics of the precise parser, with the
compiled loop and without it, on plain text and on every near miss that they leave to it; and a
file written plainly must actually go the fast way (a handful of tokens, not hundreds).
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.documents import document_model, to_json
from animsdl.sdl.reading import Limits, Result, read
from animsdl.sdl.syntax import bulk
from animsdl.sdl.syntax.buffers import Buffers
from animsdl.sdl.syntax.lists import CVS, KNOTS, VERTICES

from .conftest import FIXTURES, counted_scans
from .fuzzing import compiled_lists

_CVS = "cv((0.0, 0.0, 0.0), 1.0), cv((3.0, 3.0, 3.0), 1.0), cv((-4, 2, -6), 1), cv((-3, 2, 3), 1)"
_DEFINITIONS = [
    f"curve c ( degree = 3, knots = (0.0, 0.0, 0.0, 1.0, 1.0, 1.0), cvs = ( {_CVS} ) );\n",
    f"curve d (degree=1,knots=(0,1,2,3),cvs=({_CVS}));\n",
    f"curve e ( degree = 0, knots = (0, 1), cvs = ( {_CVS} ) );\n",
    f"curve e ( degree = 34, knots = (0, 1), cvs = ( {_CVS} ) );\n",
    f"curve e ( degree = 3.0, knots = (0, 0, 0, 1, 1, 1), cvs = ( {_CVS} ) );\n",
    f"curve e ( degree = 1 + 2, knots = (0, 0, 0, 1, 1, 1), cvs = ( {_CVS} ) );\n",
    f"curve e ( degree = 3, knots = (), cvs = ( {_CVS} ) );\n",
    f"curve e ( degree = 3, knots = (0, 0, 1 + 1, 2, 2, 2), cvs = ( {_CVS} ) );\n",
    f"curve e ( degree = 3, knots = (0, 0, 0, 1e999, 1, 1), cvs = ( {_CVS} ) );\n",
    f"curve e ( degree = 3, knots = (0, 0, 0, 1, 1, 1), cvs = ( {_CVS}, k1 ) );\n",
    f"curve e ( degree = 3, knots = (0, 0, 0, 1, /* c */ 1, 1), cvs = ( {_CVS} ) );\n",
    f"curve e ( degree = 3, cvs = ( {_CVS} ), knots = (0, 0, 0, 1, 1, 1) );\n",
    f"curve e ( degree = 3, knots = (0, 0, 0, 1, 1, 1), cvs = ( {_CVS} ) )\n",
    f"curve e ( degree = 3, knots = (0, 0, 0, 1, 1, 1), cvs = ( {_CVS} ), );\n",
    f"curve HIERARCHY ( degree = 3, knots = (0, 0, 0, 1, 1, 1), cvs = ( {_CVS} ) );\n",
    "cv k1 ((1, 2, 3), 1);\n",
    "motion_curve m ( c, in = PRE_CONSTANT, out = POST_CONSTANT );\n",
    "motion_curve n(c,in=PRE_CYCLE,out=POST_OSCILLATE);\n",
    "motion_curve n ( c, in = PRE_IDENTITY, out = POST_CONSTANT );\n",
    "motion_curve n ( c, out = POST_LINEAR, in = PRE_LINEAR );\n",
    "motion_curve n ( c, in = POST_LINEAR, out = POST_LINEAR );\n",
    "motion_curve n ( c, in = PRE_LINEAR );\n",
    "motion_curve n ( DEFINITION, in = PRE_LINEAR, out = POST_LINEAR );\n",
    "motion_curve n ( c, in = PRE_LINEARX, out = POST_LINEAR );\n",
    "motion_curve n ( c, in = PRE_LINEAR, out = POST_LINEAR )\n",
    "parameter_curve p ( in = PRE_LINEAR, out = POST_CYCLE, cvs = ( "
    "pv(1, 2, TAN_FLAT, (1, 0), TAN_FLAT, (1, 0)), pv(3, 4, TAN_STEP, (1, 0), TAN_SMOOTH, (1, 0)) ) );\n",
    "scalar s = 1;\n",
    "// a comment\n",
]
_STATEMENTS = [
    "{",
    "}",
    "{ }\n",
    "{" * 30 + "}" * 30,
    'type "Dag Node" ( cylinder );\n',
    'type "Surface CV" ( 2, 4 );\n',
    'type "Surface CV" ( 2, ' + "9" * 201 + " );\n",
    'type "Dag Node" ( HIERARCHY );\n',
    'channel "X Translate" ( m [X] ( p ));\n',
    'channel "X Scale" ( p );\n',
    'channel "Z Rotate" ( p ( p, p ) );\n',
    'channel "Y Translate" ( DEFINITION );\n',
    'channel "Y Translate" ( m [W] );\n',
    ";",
    "/* a } comment { */\n",
    '#include "other.sdl"\n',
    "x",
]


def _agree(text: str, max_depth: int = 1000) -> Result:
    """Reads ``text`` fast (with the compiled loop and without) and precisely: the same results."""
    results = [read(text, limits=Limits(max_depth=max_depth))]
    for on in (True, False):
        with compiled_lists(on):
            results.append(read(text, limits=Limits(max_depth=max_depth)))
    results.append(read(text, limits=Limits(max_depth=max_depth, fast_paths=False)))
    first, *others = results
    for other in others:
        assert [repr(d) for d in other.diagnostics] == [repr(d) for d in first.diagnostics]
        assert to_json(document_model(other)) == to_json(document_model(first))
    return first


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.sampled_from(_DEFINITIONS), max_size=6),
    st.lists(st.sampled_from(_STATEMENTS), max_size=14),
    st.sampled_from([8, 9, 1000]),
)
def test_plain_declarations_and_statements_read_as_the_precise_parser_reads_them(
    definitions: list[str], statements: list[str], max_depth: int
) -> None:
    _agree("DEFINITION\n" + "".join(definitions) + "HIERARCHY\n" + "".join(statements), max_depth)


def test_every_near_miss_on_its_own_reads_as_the_precise_parser_reads_it() -> None:
    for definition in _DEFINITIONS:
        _agree(f"DEFINITION\n{_DEFINITIONS[0]}{definition}HIERARCHY\n{{ }}\n")
    for statement in _STATEMENTS:
        for before in ("", 'type "Dag Node" ( n );\n'):
            _agree(f"DEFINITION\n{_DEFINITIONS[0]}HIERARCHY\n{{ {before}{statement} }}\n")


def test_a_statement_in_a_comment_before_something_else_is_never_read() -> None:
    """What the lexer skips is skipped whole: a fast step that fails after it never backs into
    a comment (to find a statement written in it) or into a run of blanks (trying every way of
    cutting it, exponential in its length)."""
    for comment in ('// channel "X Translate" ( a );\n', '/* channel "X Translate" ( a ); */'):
        result = _agree(f'DEFINITION\nHIERARCHY\n{{ type "Dag Node" ( n ); {comment} x }}\n')
        assert result.document is not None
        assert [b.channels for b in result.document.hierarchy.ordered_bodies()] == [[]]
    _agree('DEFINITION\nHIERARCHY\n{ type "Dag Node" ( n );' + " \n" * 200 + "x }\n")


def test_a_plainly_written_file_goes_a_statement_a_match(monkeypatch: pytest.MonkeyPatch) -> None:
    """cylinder.sdl: every declaration and statement read whole; the lexer only resumes after
    each run of them (the precise parser scans some 660 tokens)."""
    text = (FIXTURES / "valid" / "cylinder.sdl").read_text()
    assert _agree(text).valid
    scanned = counted_scans(monkeypatch)
    for on in (False, True):
        scanned.clear()
        with compiled_lists(on):
            assert read(text).valid
        assert len(scanned) <= 15, on


def test_the_most_items_a_text_holds_bounds_the_densest_run_exactly() -> None:
    """``bulk.most``: items written as short as they can be fill the bound and never pass it."""
    shortest = {
        VERTICES: "pv(0,0,TAN_FLAT,(0,0),TAN_FLAT,(0,0))",
        CVS: "cv((0,0,0),0)",
        KNOTS: "0",
    }
    for spec, item in shortest.items():
        step = len(item) + 1
        for count in (1, 2, 7, 100):
            text = ",".join([item] * count) + ")"
            found = spec.fast.match(text)
            assert found is not None and spec.count(text, 0, found.end()) == count
            with compiled_lists(True):
                assert Buffers(text).match(spec, 0) == (len(text) - 1, count)
            for extra in range(step):
                assert bulk.most(spec.kind, len(text) - 1 + extra) == count
            assert bulk.most(spec.kind, len(text) - 1 + step) == count + 1
    assert bulk.most(bulk.KNOT, 10**9) == bulk.CHUNK


def test_a_small_file_gets_rows_for_what_it_can_hold_not_a_large_files_chunk() -> None:
    text = "knots = (" + ", ".join(["1.5"] * 40) + ")"
    with compiled_lists(True):
        buffers = Buffers(text)
        end, count = buffers.match(KNOTS, text.index("(") + 1)
    assert count == 40 and end == len(text) - 1
    rows = buffers.runs(KNOTS).rows
    assert rows is not None and len(rows) <= len(text)
    for spec in (VERTICES, CVS):
        assert buffers.runs(spec).rows is None
