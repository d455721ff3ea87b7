"""animsdl: reads, checks and evaluates Alias|Wavefront Animation SDL files.

As a library::

    import animsdl

    result = animsdl.read(open("scene.sdl", "rb").read(), "scene.sdl")
    for diagnostic in result.diagnostics:
        print(diagnostic.code, diagnostic.message)

``read`` and ``read_batch`` are the core's (``animsdl.sdl``); the documents, renderers and
operations the command line and the HTTP API use are in ``animsdl.documents``,
``animsdl.render`` and ``animsdl.operations``.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from .sdl import RULES, Diagnostic, Limits, Result, Rule, Severity, Source, read, read_batch

__all__ = [
    "RULES",
    "Diagnostic",
    "Limits",
    "Result",
    "Rule",
    "Severity",
    "Source",
    "__version__",
    "read",
    "read_batch",
]

try:
    #: The version, from the installed distribution: pyproject.toml is the one place it is written.
    __version__ = version("animsdl")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"
