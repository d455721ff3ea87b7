"""What the routes share, as typed dependencies (``ServicesDep``).

The app factory builds one ``Services`` per app (settings, the CPU thread pool, how files are
read, the webhook's delivery memory) and keeps it on ``app.state``; a handler names
``services: ServicesDep`` and gets it. Handlers stay thin: HTTP in, one operation, HTTP out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, Request

from ..operations import Deadline, ReadCache, Reading
from ..render import RenderContext
from ..settings import Settings
from .deliveries import Deliveries
from .metrics import count_files
from .params import Offload
from .uploads import Upload, read_uploads

__all__ = ["DeadlineDep", "Services", "ServicesDep", "UploadsDep", "count_files"]


@dataclass(frozen=True, slots=True)
class Services:
    settings: Settings
    #: Runs CPU-bound work off the event loop.
    off_loop: Offload
    #: The limits, and the cache of small files read alone.
    reading: Reading
    render_context: RenderContext
    deliveries: Deliveries

    @classmethod
    def from_settings(cls, settings: Settings) -> Services:
        return cls(
            settings=settings,
            off_loop=Offload(settings.cpu_threads, settings.inline_bytes),
            reading=Reading(settings.limits, cache=ReadCache(settings.cache_entries, settings.cache_bytes)),
            render_context=RenderContext(settings.public_url),
            deliveries=Deliveries.from_settings(settings),
        )


async def _services(request: Request) -> Services:
    services: Services = request.app.state.services
    return services


ServicesDep = Annotated[Services, Depends(_services)]


async def _uploads(request: Request) -> list[Upload]:
    # The services straight from the app, not as ``ServicesDep``: each dependency FastAPI solves
    # costs more CPU per request than reading the attribute (the graph stays one level deep).
    settings: Settings = request.app.state.services.settings
    return await read_uploads(request, settings.max_body_bytes, settings.max_files, "input.sdl")


#: The SDL files of a request: a raw body or multipart ``file`` parts, within the limits.
UploadsDep = Annotated[list[Upload], Depends(_uploads)]


async def _deadline(request: Request) -> Deadline | None:
    deadline: Deadline | None = getattr(request.state, "deadline", None)
    return deadline


#: The request's deadline (``timeouts.RequestTimeouts`` sets it), for the operations to check.
DeadlineDep = Annotated[Deadline | None, Depends(_deadline)]
