"""``animsdl serve``: uvicorn serving the app, with the folders its workers share made fresh.

The command line's one door to the server; kept apart so that the other commands never import
uvicorn or the API.
"""

from __future__ import annotations

import os
import shutil
import tempfile

import uvicorn

__all__ = ["serve"]

#: How long a worker may take to answer the server's health check (at start, its imports).
_WORKER_HEALTHCHECK_SECONDS = 60


def serve(host: str, port: int, workers: int) -> None:
    """Serve ``animsdl.app`` on ``host:port`` with ``workers`` processes until interrupted."""
    # Every worker writes its metrics (and the webhook its delivery ids) in folders they share;
    # fresh ones per start, so nothing carries over from an earlier run.
    made = [
        variable
        for variable in ("PROMETHEUS_MULTIPROC_DIR", "ANIMSDL_STATE_DIR")
        if variable not in os.environ
    ]
    for variable in made:
        os.environ[variable] = tempfile.mkdtemp(prefix="animsdl-")
    # Only now: importing the API creates the metrics, which must see PROMETHEUS_MULTIPROC_DIR
    # (with one worker, uvicorn serves the app from this very process).
    from .api.logs import uvicorn_log_config

    try:
        uvicorn.run(
            "animsdl.app:create_app",
            factory=True,
            host=host,
            port=port,
            workers=workers,
            # uvloop's event loop (a dependency) costs less CPU a request than asyncio's. The
            # HTTP parser stays h11: httptools (llhttp) answers a request with Content-Length
            # and Transfer-Encoding itself, with a plain-text 400 rather than the problem
            # document, and takes `Transfer-Encoding: gzip, chunked` (tests/test_transport.py).
            http="h11",
            loop="uvloop",
            log_config=uvicorn_log_config(),
            proxy_headers=False,
            # A spawned worker answers uvicorn's health check only once it has imported the
            # command's module (its `__main__`) and the app: on a loaded machine that is past
            # uvicorn's 5 s, and uvicorn then killed and restarted it, again and again, never
            # serving. A worker that really hangs is still replaced, after this long.
            timeout_worker_healthcheck=_WORKER_HEALTHCHECK_SECONDS,
        )
    finally:
        for variable in made:
            shutil.rmtree(os.environ.pop(variable), ignore_errors=True)
