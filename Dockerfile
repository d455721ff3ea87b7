# animsdl: the HTTP API and the browser page.
#   docker build -t animsdl .
#   docker run --rm -p 8000:8000 -e WEB_CONCURRENCY=4 animsdl
# The webhook's spent delivery ids are kept in ANIMSDL_STATE_DIR, shared by this container's
# workers only. With several hosts (containers) behind one address, give each the same Redis so
# that a delivery replayed to another host is refused too:
#   docker run --rm -p 8000:8000 -e ANIMSDL_REDIS_URL=redis://redis.internal:6379/0 animsdl
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    WEB_CONCURRENCY=2 \
    PROMETHEUS_MULTIPROC_DIR=/tmp/animsdl-metrics \
    ANIMSDL_STATE_DIR=/tmp/animsdl-state \
    NUMBA_CACHE_DIR=/app/numba-cache

WORKDIR /app

# Dependencies in their own layer: it is rebuilt only when pyproject.toml or the constraints
# change. A stub package stands in for the code so that pip resolves them from pyproject.toml.
COPY pyproject.toml constraints.txt ./
RUN mkdir -p service/animsdl && touch service/animsdl/__init__.py README.md \
    && pip install --no-cache-dir --constraint constraints.txt . \
    && pip uninstall --yes animsdl \
    && rm -rf service README.md

COPY README.md ./
COPY service ./service
RUN pip install --no-cache-dir --no-deps . \
    && useradd --create-home --uid 10001 animsdl \
    && mkdir -p /tmp/animsdl-metrics /tmp/animsdl-state /app/numba-cache \
    && chown animsdl /tmp/animsdl-metrics /tmp/animsdl-state /app/numba-cache

USER 10001
# The curve loops compiled into numba's cache now, so that each worker loads them at start
# instead of compiling them (ANIMSDL_KERNELS=numpy skips them altogether).
RUN python -c "import animsdl.operations as o; assert o.warm_up()"
EXPOSE 8000

# Slim images have no curl: the health check asks the service with Python itself.
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=4).status != 200)"]

# uvicorn takes its worker count from WEB_CONCURRENCY; a worker has 60 s to answer its health
# check, as with `animsdl serve` (5 s killed workers still importing on a loaded host).
CMD ["uvicorn", "animsdl.app:create_app", "--factory", "--host", "0.0.0.0", "--port", "8000", "--http", "h11", "--loop", "uvloop", "--timeout-worker-healthcheck", "60", "--log-config", "/app/service/animsdl/api/logging.json"]
