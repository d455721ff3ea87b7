"""Syntax of the IK and HIERARCHY sections (language reference §4 to §6).

The hierarchy is read with an explicit stack of open blocks and channel actions with an explicit
stack of open warp lists, so nesting costs no Python recursion; beyond ``max_depth`` levels a block
is skipped whole with SDL208. Which item types and channels are valid is checked later, once the
whole file is known (``checks``); this module only records what is written and where.
"""

from __future__ import annotations

import functools
import re
import sys
from dataclasses import dataclass

from ..diagnostics import Related
from ..model import ActionRef, Body, Channel, Hierarchy, IKHandle
from ..offsets import Span, make_span, span_end, span_start
from ..suggest import did_you_mean
from .braces import MIN_RUN, early_problem, read_braces
from .lexer import BAD, EOF, NAME, NUMBER, PUNCT, SKIP, STRING, Token, source_text
from .reader import SECTION_TITLES, Reader, Syntax

__all__ = ["read_hierarchy", "read_ik"]

_STATEMENTS = ("type", "channel")


@dataclass(slots=True)
class _TypeStatement:
    written: str
    span: Span
    arguments: list[str | float]
    argument_spans: list[Span]
    arguments_span: Span


def read_ik(r: Reader) -> None:
    """IK: a sequence of flat blocks, one per handle, with ids ``ik.0``, ``ik.1`` ..."""
    lex = r.lex
    while True:
        token = lex.token
        if _section_ends(r, token):
            return
        if lex.is_punct("{"):
            lex.advance()
            handle = IKHandle(f"ik.{len(r.doc.ik)}", make_span(token.start, token.end))
            r.doc.ik.append(handle)
            _read_ik_block(r, handle)
        else:
            _stray(r, token, "IK")


def _read_ik_block(r: Reader, handle: IKHandle) -> None:
    lex = r.lex
    while True:
        token = lex.token
        if lex.is_punct("}"):
            lex.advance()
            handle.span = make_span(span_start(handle.span), token.end)
            return
        if _section_ends(r, token):
            r.report("SDL202", span_start(handle.span), span_end(handle.span), open="{", where=handle.id)
            return
        if lex.is_punct("{"):
            r.report("SDL203", token.start, token.end, variant="block", section="IK", where=handle.id)
            r.skip_block()
            continue
        _statement(r, handle, handle.id)


def read_hierarchy(r: Reader) -> None:
    """HIERARCHY: nested blocks; node ids are dotted paths of child indices (``0.2.0``).

    The blocks go into the document's columns (``tree``); a block gets a ``Body`` only when a
    statement in it says something. Braces and statements written plainly go the fast way, a
    match a step (``_plain_steps``), and long runs of braces and white space with numpy
    (``braces``); both stop where a brace would be a problem and leave it to this loop.
    """
    lex = r.lex
    doc = r.doc
    tree = doc.hierarchy
    stack = tree.stack
    blocks = tree.node_count
    while True:
        token = lex.token
        if _section_ends(r, token):
            break
        if r.fast_paths and _plain_steps(r, tree):
            continue
        if token.kind == PUNCT and token.value in ("{", "}"):
            if r.fast_paths and _brace_run(r, tree):
                continue
            stack = tree.stack
            if token.value == "{":
                if len(stack) >= r.max_depth:
                    r.report("SDL208", token.start, token.end, limit=r.max_depth)
                    r.skip_block()
                    continue
                lex.advance()
                tree.open(token.start)
            elif stack:
                lex.advance()
                tree.close(token.end)
            elif r.fast_paths:
                r.stray_run()  # this '}' and the stray ones after it, in one match
            else:
                lex.advance()
                r.extra_brace(token.start)
        elif tree.stack:
            row = tree.stack[-1]
            body = tree.bodies.get(row)
            if body is not None:
                _statement(r, body, body.id)
            elif lex.is_punct(";"):
                lex.advance()
            else:
                body = Body(tree.open_id())
                _statement(r, body, body.id)
                if body.type_span is not None or body.channels:
                    tree.bodies[row] = body
        else:
            _stray(r, token, "HIERARCHY")
    stack = tree.stack
    if stack:
        innermost = stack[-1]
        where = tree.open_id()
        starts = tree.starts
        related = [Related("enclosing block opened here", starts[n], starts[n] + 1) for n in stack[-4:-1]]
        r.report("SDL202", starts[innermost], starts[innermost] + 1, open="{", where=where, related=related)
        while tree.stack:
            tree.close()
    if tree.node_count == blocks:
        title = doc.sections[-1][1]
        r.report("SDL402", title, title + len("HIERARCHY"), line=r.source.position(title).line)


def _brace_run(r: Reader, tree: Hierarchy) -> bool:
    """Read the run of braces at the current token at once; False when it is not worth it."""
    lex = r.lex
    run = read_braces(tree, r.src, lex.token.start, r.max_depth, r.extra_braces)
    if run is None:
        return False
    last, stop = run
    lex.jump(stop, last)
    return True


def _section_ends(r: Reader, token: Token) -> bool:
    return token.kind == EOF or (token.kind == NAME and r.at_boundary(token))


def _stray(r: Reader, token: Token, section: str) -> None:
    """Something other than a block at the top level of IK or HIERARCHY."""
    lex = r.lex
    if lex.is_punct(";"):
        lex.advance()
        return
    if lex.is_punct("}"):
        r.extra_brace(token.start)
        lex.advance()
        return
    if token.kind == BAD:
        r.bad(lex.advance())
        return
    if token.kind == NAME and token.value in _STATEMENTS:
        hint = "statements belong inside a brace block"
    else:
        hint = None
    r.report(
        "SDL203",
        token.start,
        token.end,
        variant="unknown",
        found=source_text(token, lex.src),
        section=section,
        hint=hint,
    )
    if token.kind == PUNCT and not token.punct_in("(["):
        lex.advance()
        return
    r.resync(lex.depth, _starts_statement, r.doc.mentioned)


def _starts_statement(token: Token) -> bool:
    return token.kind == NAME and token.value in _STATEMENTS


def _statement(r: Reader, target: Body | IKHandle, where: str) -> None:
    lex = r.lex
    token = lex.token
    base = lex.depth
    r.where = where
    try:
        if lex.is_name("type"):
            statement = _plain_type(r) or _type_statement(r)
            _apply_type(r, target, statement, where)
        elif lex.is_name("channel"):
            channel = _plain_channel(r) or _channel_statement(r)
            if isinstance(target, Body) and target.type_span is None:
                r.report("SDL403", token.start, token.end, channel=channel.written, where=where)
            target.channels.append(channel)
        elif lex.is_punct(";"):
            lex.advance()
        else:
            hint = (
                functools.partial(did_you_mean, str(token.value), _STATEMENTS) if token.kind == NAME else None
            )
            section = "IK" if isinstance(target, IKHandle) else "HIERARCHY"
            if token.kind == NAME or token.kind == STRING:
                r.report(
                    "SDL203",
                    token.start,
                    token.end,
                    variant="unknown",
                    found=source_text(token, lex.src),
                    section=section,
                    hint=hint,
                    where=where,
                )
            else:
                r.unexpected("statement")
            if token.punct_in(")]"):
                lex.advance()
                return
            raise Syntax
    except Syntax:
        r.resync(base, _starts_statement, r.doc.mentioned)
    finally:
        r.where = None


_WS = r"[ \t\n\r\f\v]*+"
_NAME = r"[A-Za-z_][A-Za-z0-9_#.]*"
_STRING = r'"([^"\\\r\n]*)"'
#: An index as Alias writes it; at most 200 digits, so it is always finite (a longer one is read
#: precisely and reported, SDL104).
_INDEX = r"[0-9]{1,200}+"
#: Type and channel statements as Alias writes them, each read in one match (the fast path).
_TYPE = rf"type{_WS}({_STRING}){_WS}(\({_WS}(?:({_NAME})|({_INDEX})(?:{_WS},{_WS}({_INDEX}))?)?{_WS}\)){_WS};"
_CHANNEL = (
    rf"channel{_WS}({_STRING}){_WS}\({_WS}({_NAME})(?:{_WS}\[{_WS}([XYZ]){_WS}\])?"
    rf"(?:{_WS}\({_WS}({_NAME}){_WS}\))?{_WS}(\)){_WS};"
)
_PLAIN_TYPE = re.compile(_TYPE)
_PLAIN_CHANNEL = re.compile(_CHANNEL)
#: What the lexer skips, then a run of braces, a plain type statement or a plain channel
#: statement: the hierarchy as Alias writes it is read a match a step (``_plain_steps``), not a
#: token at a time. The groups of each statement follow its own group (``_TYPE_AT``, ...). What
#: is skipped is an atomic group, as long as the lexer's skip: where nothing follows it, backing
#: into its runs of blanks would try every way of cutting them (exponential in their length).
#: A run of braces and empty statements (``;``, which say nothing, in a block or not) stops at
#: ``MIN_RUN`` of them, so that no step looks further than that: a longer run is
#: ``read_braces``' anyway, and matching the whole of it at each step of a file of stray ``}``
#: lines (one step a brace) was quadratic.
_STEP = re.compile(rf"(?>{SKIP})(?:([{{}};](?:{_WS}[{{}};]){{0,{MIN_RUN - 1}}}+)|({_TYPE})|({_CHANNEL}))")
_TYPE_AT, _CHANNEL_AT = 2, 2 + 1 + _PLAIN_TYPE.groups


def _plain_type(r: Reader) -> _TypeStatement | None:
    match = _PLAIN_TYPE.match(r.src, r.lex.token.start) if r.fast_paths else None
    statement = _type_of(match, 0) if match is not None else None
    if statement is not None:
        _skip_to(r, match.end())  # type: ignore[union-attr]
    return statement


def _type_of(match: re.Match[str], at: int) -> _TypeStatement | None:
    """The type statement ``_TYPE``'s groups from ``at`` on hold (None for a section title as its
    name: the precise parser reads that)."""
    name = match.group(at + 4)
    if name in SECTION_TITLES:
        return None
    arguments: list[str | float] = []
    spans: list[Span] = []
    if name is not None:
        arguments.append(name)
        spans.append(make_span(*match.span(at + 4)))
    for group in (at + 5, at + 6):
        index = match.group(group)
        if index is not None:
            arguments.append(float(index))
            spans.append(make_span(*match.span(group)))
    return _TypeStatement(
        match.group(at + 2), make_span(*match.span(at + 1)), arguments, spans, make_span(*match.span(at + 3))
    )


def _plain_channel(r: Reader) -> Channel | None:
    match = _PLAIN_CHANNEL.match(r.src, r.lex.token.start) if r.fast_paths else None
    channel = _channel_of(match, 0) if match is not None else None
    if channel is not None:
        _skip_to(r, match.end())  # type: ignore[union-attr]
    return channel


def _channel_of(match: re.Match[str], at: int) -> Channel | None:
    """The channel statement ``_CHANNEL``'s groups from ``at`` on hold (None for a section title
    as a name: the precise parser reads that)."""
    written, name, axis, warp = match.group(at + 2, at + 3, at + 4, at + 5)
    if name in SECTION_TITLES or warp in SECTION_TITLES:
        return None
    action = ActionRef(name, make_span(*match.span(at + 3)))
    if axis is not None:
        action.axis, action.axis_span = axis, make_span(*match.span(at + 4))
    if warp is not None:
        action.warps = (ActionRef(warp, make_span(*match.span(at + 5))),)
    # Interned: a file names a handful of channels thousands of times each.
    written = sys.intern(written)
    span = make_span(match.start(at), match.end(at + 6))
    return Channel(written, written, span, make_span(*match.span(at + 1)), action)


def _plain_steps(r: Reader, tree: Hierarchy) -> bool:
    """Read braces and plain statements a match at a time from the cursor, as the loop of
    ``read_hierarchy`` reads them, until something else (or a brace that is a problem, a
    statement outside a block, a run of braces worth ``read_braces``): False when nothing was
    read. The lexer is set after what was read; one match a statement, no token at all."""
    lex, src, bodies, stack, sink = r.lex, r.src, tree.bodies, tree.stack, r.sink
    pos = done = lex.token.start
    step = _STEP.match
    while (match := step(src, pos)) is not None:
        which = match.lastindex
        if which == 1:
            start, end = match.span(1)
            if (
                end - start >= MIN_RUN
                and src.find(";", start, end) < 0
                and not early_problem(src, start, len(stack), r.max_depth)
            ):
                break  # a long run of braces: read_braces'
            counted = 0  # braces that close nothing past the diagnostic limit, counted at once
            too_deep = False
            for at in range(start, end):
                char = src[at]
                if char == "{":
                    too_deep = len(stack) >= r.max_depth
                    if too_deep:
                        break
                    tree.open(at)
                elif char == "}":
                    if stack:
                        tree.close(at + 1)
                    elif sink.full:
                        counted += 1
                    else:
                        r.extra_brace(at)
                elif char != ";":  # an empty statement says nothing, in a block or not
                    continue
                done = at + 1
            if counted:
                sink.count("SDL202", times=counted)
            if too_deep:
                break  # SDL208: the loop of read_hierarchy says it
            pos = end
            continue
        if not stack:
            break
        row = stack[-1]
        body = bodies.get(row)
        if body is None:
            body = Body(tree.open_id())
        if which == _TYPE_AT:
            statement = _type_of(match, _TYPE_AT)
            if statement is None:
                break
            _apply_type(r, body, statement, body.id)
        else:
            channel = _channel_of(match, _CHANNEL_AT)
            if channel is None:
                break
            if body.type_span is None:
                keyword = match.start(_CHANNEL_AT)
                r.report("SDL403", keyword, keyword + 7, channel=channel.written, where=body.id)
            body.channels.append(channel)
        bodies[row] = body
        pos = done = match.end()
    if done == lex.token.start:
        return False
    lex.jump(done)
    return True


def _skip_to(r: Reader, end: int) -> None:
    r.lex.prev_end = end
    r.lex.reset(end)


def _type_statement(r: Reader) -> _TypeStatement:
    lex = r.lex
    lex.advance()
    item = lex.token
    if item.kind != STRING:
        r.fail("item_type")
    lex.advance()
    opened = r.open_paren("open_type", {"type": str(item.value)})
    arguments: list[str | float] = []
    spans: list[Span] = []
    if not lex.is_punct(")"):
        while True:
            start = lex.token.start
            following = lex.peek()
            if lex.kind in (NAME, STRING) and following.punct_in(",)"):
                arguments.append(str(lex.advance().value))
            else:
                value = r.number("type_argument")
                arguments.append(float("nan") if value is None else value)
            spans.append(make_span(start, lex.prev_end))
            if lex.is_punct(","):
                lex.advance()
                continue
            break
    r.expect(")", "close_type")
    arguments_span = make_span(opened.start, lex.prev_end)
    r.terminator("end_type")
    return _TypeStatement(str(item.value), make_span(item.start, item.end), arguments, spans, arguments_span)


def _apply_type(r: Reader, target: Body | IKHandle, statement: _TypeStatement, where: str) -> None:
    if target.type_span is not None:
        line = r.source.position(span_start(target.type_span)).line
        related = [Related("first type statement", span_start(target.type_span), span_end(target.type_span))]
        span = statement.span
        r.report("SDL404", span_start(span), span_end(span), line=line, related=related, where=where)
        return
    target.type_span = statement.span
    if isinstance(target, IKHandle):
        target.solver = statement.written
        target.arguments_span = statement.arguments_span
        names = [a for a in statement.arguments if isinstance(a, str)]
        target.arguments = statement.arguments
        if len(names) == 3 == len(statement.arguments):
            target.handle, target.root, target.end_effector = names
    else:
        target.item_type = target.item_type_written = sys.intern(statement.written)
        target.arguments = statement.arguments
        target.argument_spans = statement.argument_spans
        target.arguments_span = statement.arguments_span


def _channel_statement(r: Reader) -> Channel:
    lex = r.lex
    keyword = lex.advance()
    name = lex.token
    if name.kind != STRING:
        r.fail("channel_name")
    lex.advance()
    r.open_paren("open_channel", {"channel": str(name.value)})
    named: list[str] = []
    try:
        action = _action(r, named)
        r.expect(")", "close_action", {"name": _last_name(action)})
    except Syntax:
        # The actions a broken statement names count as used (no SDL420 cascade); those of a
        # sound one are marked used by the checks, which look each one up anyway.
        r.doc.mentioned.update(named)
        raise
    end = lex.prev_end
    r.terminator("end_channel")
    written = sys.intern(str(name.value))
    return Channel(written, written, make_span(keyword.start, end), make_span(name.start, name.end), action)


def _last_name(action: ActionRef) -> str:
    return action.chain()[-1].name


def _action(r: Reader, named: list[str]) -> ActionRef:
    """``NAME [AXIS] ( action, ... )``, read with a stack of the warp lists still open (each
    given to its action when it closes); every name read is added to ``named``."""
    lex = r.lex
    first = _action_head(r, named)
    open_lists: list[tuple[ActionRef, list[ActionRef]]] = []
    current = first
    after_head = True
    while True:
        if after_head and lex.is_punct("("):
            r.open_paren("paren")
            warps = [_action_head(r, named)]
            open_lists.append((current, warps))
            current = warps[0]
            continue
        after_head = False
        if not open_lists:
            return first
        if lex.is_punct(","):
            lex.advance()
            current = _action_head(r, named)
            open_lists[-1][1].append(current)
            after_head = True
        elif lex.is_punct(")"):
            lex.advance()
            current, warps = open_lists.pop()
            current.warps = tuple(warps)
        else:
            r.fail("after_warp", {"name": open_lists[-1][0].name})


def _action_head(r: Reader, named: list[str]) -> ActionRef:
    lex = r.lex
    token = r.name("action_name")
    name = str(token.value)
    named.append(name)
    ref = ActionRef(name, make_span(token.start, token.end))
    if lex.is_punct("["):
        lex.advance()
        axis = lex.token
        if axis.kind == PUNCT:
            r.fail("axis")
        lex.advance()
        ref.axis = r.src[axis.start : axis.end] if axis.kind in (NUMBER, STRING) else str(axis.value)
        ref.axis_span = make_span(axis.start, axis.end)
        r.expect("]", "close_axis")
    return ref
