"""``python -m animsdl``: the same command as ``animsdl``."""

from __future__ import annotations

from .cli import main

raise SystemExit(main())
