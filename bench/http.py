"""HTTP throughput and latency of a real uvicorn, against /healthz measured in the same run.

    python bench/http.py [--seconds 5] [--clients 16]

Starts ``animsdl serve`` on a free loopback port with 1 and then 2 workers and runs concurrent
clients for each case: ``GET /healthz`` (the baseline: the cheapest request the stack can
answer), ``POST /v1/validate`` of ``cylinder.sdl`` and ``POST /v1/evaluate`` of ``cylinder.sdl``
on 100 frames. The clients are wrk when it is installed (``apt-get install wrk``; C, cheap on the
CPU it shares with the server) and httpx with asyncio otherwise (``--client httpx`` forces it).
Prints requests per second, p50 and p99 latency, each case's rate as a fraction of healthz's,
and the CPU the server's processes spent per request (from ``/proc``: a figure that a busy
machine disturbs far less than the rates and latencies). The clients share the machine with the
server, so the rates are a floor of what the server alone would do.
"""

from __future__ import annotations

import sys
from pathlib import Path

# This file is named like the standard library's ``http``: its folder must not shadow it.
ROOT = Path(__file__).resolve().parent.parent
sys.path[0] = str(ROOT)

import argparse  # noqa: E402
import asyncio  # noqa: E402
import os  # noqa: E402
import re  # noqa: E402
import shutil  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import httpx  # noqa: E402

from tests.server import running_server  # noqa: E402

CYLINDER = (ROOT / "tests" / "fixtures" / "valid" / "cylinder.sdl").read_bytes()
TEXT = {"content-type": "text/plain"}
#: label → (method, path, body, vary): a varied body gets a unique comment per request, so
#: that the service's cache of recently read files never answers it.
CASES = {
    "GET /healthz": ("GET", "/healthz", None, False),
    "POST /v1/validate cylinder.sdl (same file)": ("POST", "/v1/validate", CYLINDER, False),
    "POST /v1/validate cylinder.sdl (every body new)": ("POST", "/v1/validate", CYLINDER, True),
    "POST /v1/evaluate 100 frames (same file)": (
        "POST",
        "/v1/evaluate?start=1&end=100&step=1",
        CYLINDER,
        False,
    ),
    "POST /v1/evaluate 100 frames (every body new)": (
        "POST",
        "/v1/evaluate?start=1&end=100&step=1",
        CYLINDER,
        True,
    ),
}


async def _load(
    base: str, method: str, path: str, body: bytes | None, vary: bool, clients: int, seconds: float
) -> tuple[float, list[float]]:
    latencies: list[float] = []
    limits = httpx.Limits(max_connections=clients, max_keepalive_connections=clients)
    async with httpx.AsyncClient(base_url=base, limits=limits, timeout=30) as client:
        for _ in range(clients):  # warm the connections and the server
            await client.request(method, path, content=body, headers=TEXT)
        stop = time.perf_counter() + seconds

        counter = iter(range(1 << 62))

        async def worker() -> None:
            while time.perf_counter() < stop:
                content = body + f"\n// {next(counter)}\n".encode() if vary and body else body
                started = time.perf_counter()
                response = await client.request(method, path, content=content, headers=TEXT)
                latencies.append(time.perf_counter() - started)
                assert response.status_code == 200, response.text

        began = time.perf_counter()
        await asyncio.gather(*(worker() for _ in range(clients)))
        elapsed = time.perf_counter() - began
    return len(latencies) / elapsed, latencies


_UNITS = {"us": 1e-6, "ms": 1e-3, "s": 1.0}


def _wrk(
    base: str, method: str, path: str, body: bytes | None, vary: bool, clients: int, seconds: float
) -> tuple[float, float, float]:
    """Requests/s, p50 and p99 (seconds) measured by wrk."""
    with tempfile.TemporaryDirectory() as folder:
        script = Path(folder) / "request.lua"
        lines = [f'wrk.method = "{method}"', 'wrk.headers["Content-Type"] = "text/plain"']
        if body is not None:
            (Path(folder) / "body").write_bytes(body)
            lines.append(
                f'local f = io.open("{Path(folder) / "body"}", "rb"); wrk.body = f:read("*a"); f:close()'
            )
        if vary:
            lines += [
                "local counter = 0",
                "function init(args) math.randomseed(os.time() + tonumber(tostring({}):sub(8), 16)); counter = math.random(1, 1e9) end",
                "function request() counter = counter + 1",
                f'  return wrk.format("{method}", nil, nil, wrk.body .. "\\n// " .. counter .. "\\n") end',
            ]
        script.write_text("\n".join(lines) + "\n")
        output = subprocess.run(
            ["wrk", "-t2", f"-c{clients}", f"-d{seconds:g}s", "--latency", "-s", str(script), base + path],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    if "Non-2xx" in output:
        raise RuntimeError(output)
    rate = float(re.search(r"Requests/sec:\s+([\d.]+)", output).group(1))

    def latency(percent: str) -> float:
        value, unit = re.search(rf"^\s+{percent}%\s+([\d.]+)(us|ms|s)$", output, re.M).groups()
        return float(value) * _UNITS[unit]

    return rate, latency("50"), latency("99")


def _server_processes(base: str) -> tuple[set[int], dict[int, float]]:
    """The ``animsdl serve`` listening at ``base`` and all its descendants (uvicorn's workers),
    and the user and system CPU time of every process, from ``/proc`` (Linux; nothing elsewhere)."""
    port = f"--port\0{base.rsplit(':', 1)[1]}\0".encode()
    tick = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
    parents: dict[int, int] = {}
    cpu: dict[int, float] = {}
    roots = set()
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            stat = (entry / "stat").read_text()
            command = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        pid = int(entry.name)
        parents[pid] = int(fields[1])
        cpu[pid] = (int(fields[11]) + int(fields[12])) / tick
        if b"serve\0" in command and port in command:
            roots.add(pid)
    tree, grew = set(roots), True
    while grew:
        grew = False
        for pid, parent in parents.items():
            if parent in tree and pid not in tree:
                tree.add(pid)
                grew = True
    return tree, cpu


def server_cpu_seconds(base: str) -> float:
    """User and system CPU time of the server's processes (``_server_processes``)."""
    tree, cpu = _server_processes(base)
    return sum(cpu[pid] for pid in tree)


def connections_per_worker(base: str) -> list[int]:
    """The established connections to the server's port that each of its processes holds, most
    first, those holding none left out (Linux; empty elsewhere). uvicorn's workers share one
    listening socket, and the first awake accepts every connection pending: wrk's connections,
    opened at once and kept alive for the whole run, may all land on one worker."""
    tree, _ = _server_processes(base)
    port = f"{int(base.rsplit(':', 1)[1]):04X}"
    established: set[str] = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            rows = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            fields = row.split()
            if fields[1].rsplit(":", 1)[1] == port and fields[3] == "01":
                established.add(fields[9])
    held = [sum(inode in established for inode in _socket_inodes(pid)) for pid in tree]
    return sorted((count for count in held if count), reverse=True)


def _socket_inodes(pid: int) -> list[str]:
    inodes = []
    try:
        descriptors = list(Path(f"/proc/{pid}/fd").iterdir())
    except OSError:
        return []
    for descriptor in descriptors:
        try:
            link = os.readlink(descriptor)
        except OSError:  # closed since
            continue
        if link.startswith("socket:["):
            inodes.append(link[8:-1])
    return inodes


def _percentile(values: list[float], fraction: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))]


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--clients", type=int, default=16)
    parser.add_argument(
        "--client", choices=("wrk", "httpx"), default="wrk" if shutil.which("wrk") else "httpx"
    )
    args = parser.parse_args()
    print(f"{args.clients} concurrent clients ({args.client}), {args.seconds:g} s per case, loopback\n")
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores\n")
    print(
        f"| {'workers':>7} | {'case':<44} | {'req/s':>8} | {'p50 ms':>7} | {'p99 ms':>7} | {'x healthz':>9} "
        f"| {'cpu ms/req':>10} |"
    )
    print(f"|{'-' * 9}|{'-' * 46}|{'-' * 10}|{'-' * 9}|{'-' * 9}|{'-' * 11}|{'-' * 12}|")
    for workers in (1, 2):
        with running_server(workers=workers) as base:
            baseline = None
            for label, (method, path, body, vary) in CASES.items():
                cpu = server_cpu_seconds(base)
                if args.client == "wrk":
                    rate, p50, p99 = _wrk(base, method, path, body, vary, args.clients, args.seconds)
                else:
                    rate, latencies = asyncio.run(
                        _load(base, method, path, body, vary, args.clients, args.seconds)
                    )
                    p50, p99 = statistics.median(latencies), _percentile(latencies, 0.99)
                per_request = (server_cpu_seconds(base) - cpu) / (rate * args.seconds) * 1000
                baseline = baseline or rate
                p50, p99 = p50 * 1000, p99 * 1000
                print(
                    f"| {workers:>7} | {label:<44} | {rate:8.0f} | {p50:7.2f} | {p99:7.2f} | {rate / baseline:9.2f} "
                    f"| {per_request:10.2f} |"
                )
    print(f"\nload average at the end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
