"""The ``animsdl`` command (service contract §2).

Exit status: 0 when nothing reaches the ``--fail-on`` level, 1 when something does, 2 for a usage
error or a file that cannot be read; never dependent on the output format. Machine formats print
the document alone on standard output; notes about unreadable files go to standard error.
"""

from __future__ import annotations

import argparse
import dataclasses
import difflib
import glob
import os
import re
import sys
from collections.abc import Callable, Iterable, Sequence
from typing import NoReturn

from . import operations
from .documents import json_chunks, to_json
from .operations import Limits, Reading, SampleRequest, SamplingError, Source
from .render import REPORT_FORMATS, RenderContext
from .render.bake import render_bake_text
from .render.export import render_export_text
from .settings import get_settings

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


class _Unreadable(Exception):
    pass


#: From this many bytes read at once the compiled loops pay for their start: numba's import and
#: the load of their cached compilation take about 0.6 s, and reading with them saves about
#: 0.05 s per MB (bench/parse.py), so a short command on small files never pays it.
_WARM_UP_BYTES = 16_000_000

#: Adds the options every file command takes (``--stdin-name``, ``--max-depth``).
_Common = Callable[[argparse.ArgumentParser], None]


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="animsdl", description="Check and evaluate Alias Animation SDL files."
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def common(sub: argparse.ArgumentParser) -> None:
        sub.add_argument("--stdin-name", default="-", metavar="NAME", help="name of '-' in reports")
        sub.add_argument(
            "--max-depth", type=int, default=None, metavar="N", help="nesting limit (default 1000)"
        )

    validate = commands.add_parser("validate", help="check files and report their problems")
    validate.add_argument(
        "files",
        nargs="+",
        metavar="FILE",
        help="files, folders (every *.sdl below) or glob patterns; '-' reads standard input",
    )
    validate.add_argument("--format", choices=sorted(REPORT_FORMATS), default="text")
    validate.add_argument("--fail-on", choices=("error", "warning", "never"), default="error")
    validate.add_argument(
        "--jobs",
        type=_positive,
        default=None,
        metavar="N",
        help="processes reading the files (default: the number of cores); the output is the same",
    )
    common(validate)

    parse = commands.add_parser("parse", help="print the document model of a file as JSON")
    parse.add_argument("file", metavar="FILE")
    parse.add_argument("--pretty", action="store_true", help="indent the JSON")
    common(parse)

    evaluate = commands.add_parser("eval", help="sample the channels of a file over time")
    evaluate.add_argument("file", metavar="FILE")
    evaluate.add_argument("--start", type=float, metavar="S", help="first time (default: the file's range)")
    evaluate.add_argument("--end", type=float, metavar="E", help="last time (default: the file's range)")
    spacing = evaluate.add_mutually_exclusive_group()
    spacing.add_argument("--step", type=float, metavar="D", help="time between samples (default 1)")
    spacing.add_argument("--count", type=int, metavar="N", help="number of samples from start to end")
    evaluate.add_argument("--times", type=_time_list, metavar="LIST", help="explicit times: 1,2.5,7")
    evaluate.add_argument(
        "--node", action="append", default=[], metavar="ID", help="only this node (repeatable)"
    )
    evaluate.add_argument(
        "--channel", action="append", default=[], metavar="NAME", help="only this channel (repeatable)"
    )
    evaluate.add_argument("--actions", action="store_true", help="also each parameter curve on its own")
    evaluate.add_argument("--format", choices=("json", "csv"), default="json")
    common(evaluate)

    _fmt_parser(commands, common)
    _diff_parser(commands, common)
    _bake_parser(commands, common)
    _export_parser(commands, common)

    rules = commands.add_parser("rules", help="list the diagnostic catalogue")
    rules.add_argument("--format", choices=("text", "json"), default="text")

    serve = commands.add_parser("serve", help="serve the HTTP API and the browser page")
    serve.add_argument("--host", default="127.0.0.1")
    serve.add_argument("--port", type=int, default=8000)
    serve.add_argument("--workers", type=int, default=1)
    return parser


def _diff_parser(
    commands: argparse._SubParsersAction[argparse.ArgumentParser],
    common: Callable[[argparse.ArgumentParser], None],
) -> None:
    diff = commands.add_parser("diff", help="compare two versions of a file (or two folders)")
    diff.add_argument("old", metavar="OLD", help="the old file, or a folder ('-' reads standard input)")
    diff.add_argument("new", metavar="NEW", help="the new file, or a folder matched by relative path")
    diff.add_argument("--format", choices=sorted(operations.DIFF_FORMATS), default="text")
    diff.add_argument(
        "--tolerance",
        type=float,
        default=operations.DEFAULT_TOLERANCE,
        metavar="T",
        help="differences up to T are none (default 1e-9)",
    )
    diff.add_argument("--start", type=float, metavar="S", help="first time (default: both files' ranges)")
    diff.add_argument("--end", type=float, metavar="E", help="last time (default: both files' ranges)")
    diff.add_argument("--step", type=float, metavar="D", help="time between samples (default 1)")
    common(diff)


def _time_list(text: str) -> tuple[float, ...]:
    try:
        return operations.parse_times(text)
    except SamplingError as error:
        raise argparse.ArgumentTypeError(str(error)) from error


def _limits(args: argparse.Namespace) -> Limits:
    limits = get_settings().limits
    if args.max_depth is not None:
        if args.max_depth < 1:
            _usage("--max-depth must be at least 1")
        limits = dataclasses.replace(limits, max_depth=args.max_depth)
    return limits


def _usage(message: str) -> NoReturn:
    print(f"animsdl: {message}", file=sys.stderr)
    raise SystemExit(EXIT_USAGE)


def _load(path: str, stdin_name: str) -> tuple[str, bytes]:
    if path == "-":
        return stdin_name, sys.stdin.buffer.read()
    try:
        with open(path, "rb") as handle:
            return path, handle.read()
    except OSError as error:
        print(f"animsdl: cannot read {path}: {error.strerror or error}", file=sys.stderr)
        raise _Unreadable(path) from error


def _expand(paths: Sequence[str]) -> list[str]:
    """Files, folders (every ``*.sdl`` below, sorted) and glob patterns, each file once."""
    found: list[str] = []
    for path in paths:
        if path != "-" and os.path.isdir(path):
            below = glob.glob(os.path.join(glob.escape(path), "**", "*"), recursive=True)
            found.extend(sorted(p for p in below if p.lower().endswith(".sdl") and os.path.isfile(p)))
        elif path != "-" and glob.has_magic(path) and not os.path.exists(path):
            matches = sorted(glob.glob(path, recursive=True))
            if not matches:
                _usage(f"no file matches {path}")
            found.extend(matches)
        else:
            found.append(path)
    return list(dict.fromkeys(found))


def _sources(
    paths: Sequence[str], args: argparse.Namespace, *, evaluates: bool = True
) -> tuple[list[Source], bool]:
    """The files named (folders and globs expanded), and whether any could not be read.
    ``evaluates``: whether the command evaluates curves (the compiled loops it warms up)."""
    sources: list[Source] = []
    unreadable = False
    for path in _expand(paths):
        try:
            name, data = _load(path, args.stdin_name)
        except _Unreadable:
            unreadable = True
            continue
        sources.append(Source(name, data))
    if sum(len(s.data) for s in sources) >= _WARM_UP_BYTES and get_settings().kernels == "compiled":
        # Before any --jobs worker is forked: they inherit the loops.
        operations.warm_up(evaluation=evaluates)
    return sources, unreadable


def _reading(args: argparse.Namespace) -> Reading:
    """Files on the command line resolve their ``#include`` lines on disk."""
    return Reading(_limits(args), on_disk=True)


def _write(text: str) -> None:
    """The document, ending with a line break; nothing at all for an empty one."""
    _write_chunks((text,))


def _write_chunks(chunks: Iterable[str]) -> None:
    """A document given in pieces, each written as it comes (never joined), ending with a line
    break; nothing at all for an empty one."""
    last = ""
    for chunk in chunks:
        if chunk:
            sys.stdout.write(chunk)
            last = chunk
    if last and not last.endswith("\n"):
        sys.stdout.write("\n")


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of at least 1, not {text!r}")
    return value


def _cores() -> int:
    """The cores this process may run on."""
    affinity = getattr(os, "sched_getaffinity", None)
    return len(affinity(0)) if affinity is not None else os.cpu_count() or 1


def _validate(args: argparse.Namespace) -> int:
    sources, unreadable = _sources(args.files, args, evaluates=False)
    jobs = args.jobs if args.jobs is not None else _cores()
    reading = _reading(args)
    if jobs > 1:
        report = operations.validate_in_jobs(sources, reading, jobs)
    else:
        report = operations.validate(sources, reading)
    public_url = get_settings().public_url
    # Only SARIF names the checkout: its root and revision are read once, and only for it.
    context = (
        operations.local_render_context(public_url) if args.format == "sarif" else RenderContext(public_url)
    )
    _write_chunks(operations.render_report_chunks(report, args.format, context))
    if unreadable:
        return EXIT_USAGE
    return EXIT_FAILED if report.fails(args.fail_on) else EXIT_OK


def _parse(args: argparse.Namespace) -> int:
    sources, unreadable = _sources([args.file], args)
    if unreadable:
        return EXIT_USAGE
    try:
        model = operations.parse(sources[0], _reading(args))
    except operations.ModelTooLarge as error:
        print(f"animsdl: {error}", file=sys.stderr)
        return EXIT_USAGE
    for chunk in json_chunks(model, indent=2 if args.pretty else None):
        sys.stdout.write(chunk)
    sys.stdout.write("\n")
    return EXIT_OK if model.valid else EXIT_FAILED


def _eval(args: argparse.Namespace) -> int:
    sources, unreadable = _sources([args.file], args)
    if unreadable:
        return EXIT_USAGE
    request = SampleRequest(
        times=args.times,
        start=args.start,
        end=args.end,
        step=args.step,
        count=args.count,
        nodes=tuple(args.node),
        channels=tuple(args.channel),
        actions=args.actions,
    )
    try:
        sampling = operations.evaluate(sources[0], _reading(args), request)
    except SamplingError as error:
        print(f"animsdl: {error}", file=sys.stderr)
        return EXIT_USAGE
    for chunk in sampling.csv_chunks() if args.format == "csv" else sampling.json_chunks():
        sys.stdout.write(chunk)
    if args.format == "json":
        sys.stdout.write("\n")
    return EXIT_OK if sampling.valid else EXIT_FAILED


# -- fmt --------------------------------------------------------------------------------------


def _fmt_parser(commands: argparse._SubParsersAction[argparse.ArgumentParser], common: _Common) -> None:
    fmt = commands.add_parser("fmt", help="rewrite files in the canonical layout, comments kept")
    fmt.add_argument(
        "files",
        nargs="+",
        metavar="FILE",
        help="files, folders (every *.sdl below) or glob patterns; '-' reads standard input, writes standard output",
    )
    mode = fmt.add_mutually_exclusive_group()
    mode.add_argument(
        "--check", action="store_true", help="change nothing; name the files that would change, exit 1 if any"
    )
    mode.add_argument("--diff", action="store_true", help="change nothing; print a unified diff")
    common(fmt)


def _fmt(args: argparse.Namespace) -> int:
    """Each file formatted on its own (its ``#include`` lines resolved on disk). A file with
    errors is left alone and its diagnostics go to standard error."""
    status = EXIT_OK
    reading = _reading(args)
    context = RenderContext(get_settings().public_url)
    for path in _expand(args.files):
        try:
            name, data = _load(path, args.stdin_name)
        except _Unreadable:
            status = EXIT_USAGE
            continue
        text, report = operations.format_source(Source(name, data), reading)
        if text is None:
            sys.stderr.write(operations.render_report(report, "text", context))
            status = max(status, EXIT_FAILED)
            continue
        formatted = text.encode("utf-8")
        if args.check:
            if formatted != data:
                print(name)
                status = max(status, EXIT_FAILED)
        elif args.diff:
            before = data.decode("utf-8", errors="replace").splitlines(keepends=True)
            sys.stdout.writelines(difflib.unified_diff(before, text.splitlines(keepends=True), name, name))
        elif path == "-":
            sys.stdout.buffer.write(formatted)
        elif formatted != data:
            with open(path, "wb") as handle:
                handle.write(formatted)
            print(f"animsdl: reformatted {name}", file=sys.stderr)
    return status


def _diff_side(path: str, args: argparse.Namespace) -> tuple[operations.DiffSide, bool]:
    folder = path != "-" and os.path.isdir(path)
    sources, unreadable = _sources([path], args)
    return operations.DiffSide(path, sources, folder=folder), unreadable


def _diff(args: argparse.Namespace) -> int:
    """Exit 0 when nothing differs beyond the tolerance, 1 when something does, 2 for a usage
    error, an unreadable file or a file with errors (its diagnostics on standard error)."""
    (old, old_unreadable), (new, new_unreadable) = _diff_side(args.old, args), _diff_side(args.new, args)
    if old.folder != new.folder:
        _usage("diff compares two files or two folders, not a file with a folder")
    if old_unreadable or new_unreadable:
        return EXIT_USAGE
    request = operations.CompareRequest(operations.TimeRange(args.start, args.end, args.step), args.tolerance)
    try:
        outcome = operations.diff(old, new, _reading(args), request)
    except SamplingError as error:
        _usage(str(error))
    if outcome.document is None:
        sys.stderr.write(outcome.rejection_text(RenderContext(get_settings().public_url)))
        return EXIT_USAGE
    _write(outcome.render(args.format))
    return EXIT_OK if outcome.document.same else EXIT_FAILED


# -- bake -------------------------------------------------------------------------------------


def _bake_parser(commands: argparse._SubParsersAction[argparse.ArgumentParser], common: _Common) -> None:
    bake = commands.add_parser("bake", help="every channel as one plain parameter curve (Data Per Frame)")
    bake.add_argument("file", metavar="FILE", help="the file to bake ('-' reads standard input)")
    bake.add_argument(
        "-o", "--output", metavar="OUT", help="write the baked file here (default: standard output)"
    )
    bake.add_argument("--start", type=float, metavar="S", help="first time (default: the file's range)")
    bake.add_argument("--end", type=float, metavar="E", help="last time (default: the file's range)")
    bake.add_argument(
        "--step", type=float, default=1.0, metavar="D", help="frame step; checked ten times per step"
    )
    bake.add_argument(
        "--tolerance",
        type=float,
        metavar="T",
        help="largest error allowed (default: 1e-6 of each channel's range)",
    )
    common(bake)


def _bake(args: argparse.Namespace) -> int:
    """The baked file on standard output (or ``--output``), the report on standard error. A file
    with errors is not baked (exit 1, its diagnostics); a range that cannot be baked is exit 2."""
    sources, unreadable = _sources([args.file], args)
    if unreadable:
        return EXIT_USAGE
    try:
        baking = operations.bake_source(
            sources[0],
            _reading(args),
            start=args.start,
            end=args.end,
            step=args.step,
            tolerance=args.tolerance,
        )
    except SamplingError as error:
        _usage(str(error))
    if not baking.valid:
        sys.stderr.write(
            operations.render_report(baking.validation, "text", RenderContext(get_settings().public_url))
        )
        return EXIT_FAILED
    document = baking.document()
    if args.output:
        with open(args.output, "w", encoding="utf-8", newline="") as handle:
            handle.write(document.sdl)
    else:
        sys.stdout.write(document.sdl)
    sys.stderr.write(render_bake_text(document))
    return EXIT_OK


# -- export -----------------------------------------------------------------------------------


def _export_parser(commands: argparse._SubParsersAction[argparse.ArgumentParser], common: _Common) -> None:
    export = commands.add_parser(
        "export", help="the animation as glTF 2.0 or USD, alone or onto a glTF model"
    )
    export.add_argument("file", metavar="FILE", help="the file to export ('-' reads standard input)")
    export.add_argument("--to", choices=operations.EXPORT_TARGETS, required=True, help="the format")
    export.add_argument(
        "-o", "--output", metavar="OUT", help="write the file here (default: standard output)"
    )
    export.add_argument(
        "--onto", metavar="MODEL", help="apply the animation to this glTF model (.glb or .gltf)"
    )
    export.add_argument(
        "--match", choices=("structure", "names"), default="structure", help="how blocks find model nodes"
    )
    export.add_argument("--root", metavar="NAME", help="the model node the first block goes to (structure)")
    export.add_argument("--fps", type=float, default=24.0, metavar="F", help="frames per second (default 24)")
    export.add_argument("--start", type=float, metavar="S", help="first frame (default: the file's range)")
    export.add_argument("--end", type=float, metavar="E", help="last frame (default: the file's range)")
    export.add_argument(
        "--step", type=float, default=1.0, metavar="D", help="frame step; checked ten times per step"
    )
    export.add_argument(
        "--tolerance",
        type=float,
        metavar="T",
        help="for fitted channels (default: 1e-6 of each channel's range)",
    )
    export.add_argument(
        "--rotation-tolerance",
        type=float,
        default=1e-3,
        metavar="DEG",
        help="for glTF rotations sampled as quaternions, in degrees (default 1e-3)",
    )
    export.add_argument("--report", metavar="FILE", help="write the JSON report here")
    common(export)


def _export(args: argparse.Namespace) -> int:
    """The file on standard output (or ``--output``), the report's summary on standard error
    (and the JSON report in ``--report``). A file with errors is not exported (exit 1, its
    diagnostics); options or a model that cannot be used are exit 2."""
    sources, unreadable = _sources([args.file], args)
    if unreadable:
        return EXIT_USAGE
    model = None
    if args.onto:
        try:
            with open(args.onto, "rb") as handle:
                model = handle.read()
        except OSError as error:
            _usage(f"cannot read the model {args.onto}: {error.strerror or error}")
    options = operations.ExportOptions(
        to=args.to,
        start=args.start,
        end=args.end,
        step=args.step,
        tolerance=args.tolerance,
        fps=args.fps,
        rotation_tolerance=args.rotation_tolerance,
        match=args.match,
        root=args.root,
    )
    try:
        exporting = operations.export_source(sources[0], _reading(args), options, model=model)
    except SamplingError as error:
        _usage(str(error))
    if exporting.content is None or exporting.document is None:
        sys.stderr.write(
            operations.render_report(exporting.validation, "text", RenderContext(get_settings().public_url))
        )
        return EXIT_FAILED
    if args.output:
        with open(args.output, "wb") as handle:
            handle.write(exporting.content)
    else:
        sys.stdout.flush()
        sys.stdout.buffer.write(exporting.content)
        sys.stdout.buffer.flush()
    if args.report:
        with open(args.report, "w", encoding="utf-8") as handle:
            handle.write(to_json(exporting.document))
    sys.stderr.write(render_export_text(exporting.document))
    return EXIT_OK


def _rules(args: argparse.Namespace) -> int:
    catalogue = operations.rules()
    if args.format == "json":
        _write(to_json(catalogue))
        return EXIT_OK
    for rule in catalogue.rules:
        _write(f"{rule.code}  {'/'.join(rule.severities):<13}  {rule.title}")
    return EXIT_OK


def _serve(args: argparse.Namespace) -> int:
    if args.workers < 1:
        _usage("--workers must be at least 1")
    from .serving import serve  # uvicorn and the API only for this command

    serve(args.host, args.port, args.workers)
    return EXIT_OK


_COMMANDS = {
    "validate": _validate,
    "parse": _parse,
    "eval": _eval,
    "fmt": _fmt,
    "diff": _diff,
    "bake": _bake,
    "export": _export,
    "rules": _rules,
    "serve": _serve,
}


#: Options whose value is a number or a list of numbers, which may start with a minus sign.
_NUMERIC_OPTIONS = frozenset({"--times", "--start", "--end", "--step", "--count", "--tolerance", "--fps"})
#: A value, not an option: no option starts with a minus sign and then a digit or a dot.
_NEGATIVE_VALUE = re.compile(r"-\.?[0-9]")


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--times -72,-70.5`` as ``--times=-72,-70.5``.

    argparse takes an argument that starts with ``-`` for an option unless it is one plain
    negative number, so a list of negative times (or ``-1e3``) would need the ``=`` form.
    Everything after ``--`` is left alone.
    """
    joined: list[str] = []
    index = 0
    while index < len(argv):
        argument = argv[index]
        if argument == "--":
            joined.extend(argv[index:])
            break
        following = argv[index + 1] if index + 1 < len(argv) else None
        if argument in _NUMERIC_OPTIONS and following is not None and _NEGATIVE_VALUE.match(following):
            joined.append(f"{argument}={following}")
            index += 2
            continue
        joined.append(argument)
        index += 1
    return joined


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
    try:
        return _COMMANDS[args.command](args)
    except BrokenPipeError:
        return EXIT_OK
    except operations.DuplicatePath as error:
        print(f"animsdl: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
