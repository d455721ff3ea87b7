"""The signed CI webhook: signatures, timestamps, replays, batches and their limits."""

from __future__ import annotations

import base64
import dataclasses
import json
import time
from collections.abc import AsyncIterator
from pathlib import Path

import httpx
import pytest

from animsdl import operations
from animsdl.api.deliveries import Deliveries, MemoryIds, StoreUnavailable
from animsdl.api.problems import ProblemError
from animsdl.api.signing import parse_timestamp, sign
from animsdl.app import create_app
from animsdl.settings import Settings

from .signed import CYLINDER, IK_MANUAL, SECRET, Gate, batch, client, gate, post, race
from .signed import problem as _problem

pytestmark = pytest.mark.anyio


@pytest.fixture
async def api() -> AsyncIterator[httpx.AsyncClient]:
    async with client() as api:
        yield api


async def test_a_signed_batch_gets_one_report(api: httpx.AsyncClient) -> None:
    response = await post(api, batch(("scenes/cylinder.sdl", CYLINDER), ("scenes/ik.sdl", IK_MANUAL)))
    report = response.json()
    assert response.status_code == 200
    assert (report["repository"], report["commit"], report["valid"]) == ("studio/shots", "4f2c9e1", False)
    assert [(f["path"], f["valid"]) for f in report["files"]] == [
        ("scenes/cylinder.sdl", True),
        ("scenes/ik.sdl", False),
    ]


async def test_github_signature_header_is_accepted(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER))
    response = await api.post(
        "/v1/webhooks/ci",
        content=body,
        headers={"content-type": "application/json", "x-hub-signature-256": sign(SECRET, body)},
    )
    assert response.status_code == 200


async def test_unsigned_and_wrongly_signed_calls_are_401(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER))
    missing = await api.post("/v1/webhooks/ci", content=body, headers={"content-type": "application/json"})
    assert "missing" in _problem(missing, 401, "bad-signature")
    assert "does not match" in _problem(await post(api, body, secret="not-the-secret"), 401, "bad-signature")
    tampered = await api.post(
        "/v1/webhooks/ci",
        content=body + b" ",
        headers={"content-type": "application/json", "x-animsdl-signature-256": sign(SECRET, body)},
    )
    _problem(tampered, 401, "bad-signature")
    garbage = await api.post(
        "/v1/webhooks/ci",
        content=body,
        headers={"content-type": "application/json", "x-animsdl-signature-256": "md5=abc"},
    )
    _problem(garbage, 401, "bad-signature")


async def test_stale_and_future_timestamps_are_refused(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER))
    now = time.time()
    assert (await post(api, body, headers={"x-animsdl-timestamp": str(int(now - 60))})).status_code == 200
    assert "off" in _problem(
        await post(api, body, headers={"x-animsdl-timestamp": str(int(now - 301))}), 401, "bad-signature"
    )
    _problem(
        await post(api, body, headers={"x-animsdl-timestamp": str(int(now + 600))}), 401, "bad-signature"
    )
    _problem(await post(api, body, headers={"x-animsdl-timestamp": "yesterday"}), 401, "bad-signature")


async def test_a_delivery_is_accepted_once(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER))
    assert (await post(api, body, headers={"x-animsdl-delivery": "d-1"})).status_code == 200
    _problem(await post(api, body, headers={"x-animsdl-delivery": "d-1"}), 409, "replayed-delivery")
    _problem(await post(api, body, headers={"x-github-delivery": "d-1"}), 409, "replayed-delivery")
    assert (await post(api, body, headers={"x-github-delivery": "d-2"})).status_code == 200


async def test_no_secret_configured_is_503() -> None:
    app = create_app(Settings(webhook_secret=None))
    async with httpx.AsyncClient(transport=httpx.ASGITransport(app=app), base_url="http://t") as api:
        body = batch(("a.sdl", CYLINDER))
        _problem(await post(api, body), 503, "unavailable")


async def test_formats_and_fail_on(api: httpx.AsyncClient) -> None:
    body = batch(("scenes/ik.sdl", IK_MANUAL))
    sarif = await post(api, body, query="?format=sarif")
    assert sarif.headers["content-type"].startswith("application/sarif+json")
    assert json.loads(sarif.text)["runs"][0]["results"][0]["ruleId"] == "SDL201"
    junit = await post(api, body, query="?format=junit")
    assert junit.text.lstrip().startswith("<?xml")
    github = await post(api, body, query="?format=github&fail_on=error")
    assert github.status_code == 422 and github.text.startswith("::error file=scenes/ik.sdl,line=27,col=61")
    assert (await post(api, batch(("a.sdl", CYLINDER)), query="?fail_on=warning")).status_code == 200


async def test_includes_resolve_among_the_batch_only(api: httpx.AsyncClient) -> None:
    library = "DEFINITION\nscalar stride = 5;\n"
    scene = '#include "lib/constants.sdl"\nDEFINITION\nHIERARCHY\n{ type "Dag Node" (); channel "X Translate" ( stride ); }\n'
    report = (await post(api, batch(("shot/scene.sdl", scene), ("shot/lib/constants.sdl", library)))).json()
    assert [d["code"] for d in report["files"][0]["diagnostics"]] == []
    alone = (await post(api, batch(("shot/scene.sdl", scene)))).json()
    assert [d["code"] for d in alone["files"][0]["diagnostics"]] == ["SDL106", "SDL302"]


async def test_include_cycles_are_reported(api: httpx.AsyncClient) -> None:
    a = '#include "b.sdl"\nDEFINITION\nscalar a = 1;\n'
    b = '#include "a.sdl"\nDEFINITION\nscalar b = 1;\n'
    report = (await post(api, batch(("a.sdl", a), ("b.sdl", b)))).json()
    codes = {f["path"]: [d["code"] for d in f["diagnostics"]] for f in report["files"]}
    assert "SDL107" in codes["b.sdl"] and "SDL107" not in codes["a.sdl"]


async def test_paths_are_labels_never_followed(api: httpx.AsyncClient) -> None:
    escape = '#include "../../etc/passwd"\n#include "/etc/shadow"\nDEFINITION\nscalar s = 1;\nHIERARCHY\n{ type "Dag Node" (); channel "X Translate" ( s ); }\n'
    report = (await post(api, batch(("/abs/shot.sdl", escape), ("../up.sdl", CYLINDER)))).json()
    first, second = report["files"]
    assert [d["code"] for d in first["diagnostics"]] == ["SDL108", "SDL106", "SDL106"]
    assert "not followed" in first["diagnostics"][1]["message"]
    assert [d["code"] for d in second["diagnostics"]] == ["SDL108"]


async def test_raw_bytes_in_base64(api: httpx.AsyncClient) -> None:
    files = [{"path": "binary.sdl", "content_base64": base64.b64encode(b"\x00\x01binary").decode()}]
    report = (await post(api, json.dumps({"files": files}).encode())).json()
    assert report["files"][0]["diagnostics"][0]["code"] == "SDL001"
    both = json.dumps({"files": [{"path": "x.sdl", "content": "a", "content_base64": "YQ=="}]}).encode()
    _problem(await post(api, both), 400, "malformed-request")
    wrong = json.dumps({"files": [{"path": "x.sdl", "content_base64": "***"}]}).encode()
    _problem(await post(api, wrong), 400, "malformed-request")


async def test_malformed_bodies_and_media_types(api: httpx.AsyncClient) -> None:
    _problem(await post(api, b"{not json"), 400, "malformed-request")
    _problem(await post(api, b'{"files": "none"}'), 400, "malformed-request")
    body = batch(("a.sdl", CYLINDER))
    _problem(await post(api, body, headers={"content-type": "text/plain"}), 415, "unsupported-media-type")


async def test_a_batch_at_and_over_the_limits() -> None:
    async with client(max_files=3) as api:
        at = await post(api, batch(*[(f"f{i}.sdl", CYLINDER) for i in range(3)]))
        assert at.status_code == 200 and len(at.json()["files"]) == 3
        assert "limit is 3" in _problem(
            await post(api, batch(*[(f"f{i}.sdl", CYLINDER) for i in range(4)])), 422, "unprocessable"
        )
    body = batch(("a.sdl", CYLINDER))
    async with client(max_body_bytes=len(body)) as api:
        assert (await post(api, body)).status_code == 200
        _problem(await post(api, batch(("a.sdl", CYLINDER + " "))), 413, "body-too-large")


# Timestamps: whole Unix seconds only. Before, float() took nan (which passed the window, every
# comparison with it being false), 1_797…, 1.5 and +5.

NOW = int(time.time())


@pytest.mark.parametrize(
    ("stamp", "why"),
    [
        ("nan", "ASCII digits"),
        ("NaN", "ASCII digits"),
        ("inf", "ASCII digits"),
        ("-inf", "ASCII digits"),
        (f"{NOW:_}", "ASCII digits"),
        (f"{NOW}.5", "ASCII digits"),
        (f"{NOW}.0", "ASCII digits"),
        (f"+{NOW}", "ASCII digits"),
        (f"-{NOW}", "ASCII digits"),
        (f"{NOW // 1000} {NOW % 1000:03d}", "ASCII digits"),
        (f"{NOW:e}", "ASCII digits"),
        (hex(NOW), "ASCII digits"),
        ("", "ASCII digits"),
        ("0" * 13, "13 digits"),
        ("1" * 5000, "5000 digits"),
        ("x" * 5000, "ASCII digits"),
    ],
)
async def test_a_timestamp_must_be_whole_unix_seconds(api: httpx.AsyncClient, stamp: str, why: str) -> None:
    response = await post(api, batch(("a.sdl", CYLINDER)), headers={"x-animsdl-timestamp": stamp})
    detail = _problem(response, 401, "bad-signature")
    assert "X-Animsdl-Timestamp" in detail and why in detail
    assert len(detail) < 200  # a long value is not echoed back whole


def test_timestamp_digits_are_ascii_and_optional_white_space_is_allowed() -> None:
    assert parse_timestamp(f" {NOW}\t") == NOW
    assert parse_timestamp("001797000000") == 1_797_000_000  # twelve digits, leading zeros
    for value in ("١٧٩٧٠٠٠٠٠٠", "1797000000²", "１７９７"):  # digits beyond ASCII
        with pytest.raises(ProblemError, match="ASCII digits"):
            parse_timestamp(value)


async def test_a_timestamp_at_the_window_s_edges(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER))
    for stamp in (str(int(time.time()) - 250), str(int(time.time()) + 250), f"  {int(time.time())}"):
        assert (await post(api, body, headers={"x-animsdl-timestamp": stamp})).status_code == 200


# Delivery ids: spent only by a 2xx answer. Before, the id was spent before the body was read,
# so a rejected delivery could not be sent again for five minutes.


async def _server_error(
    api: httpx.AsyncClient, headers: dict[str, str], monkeypatch: pytest.MonkeyPatch
) -> httpx.Response:
    def broken(*_: object) -> None:
        raise RuntimeError("a bug")

    with monkeypatch.context() as patch:
        patch.setattr(operations, "validate", broken)
        return await post(api, batch(("a.sdl", CYLINDER)), headers=headers)


REJECTIONS: dict[str, tuple[int, bytes, str]] = {
    "400 not json": (400, b"{not json", ""),
    "400 not a batch": (400, b'{"files": 3}', ""),
    "400 duplicate path": (400, batch(("a.sdl", CYLINDER), ("./a.sdl", CYLINDER)), ""),
    "413 body too large": (413, batch(("a.sdl", CYLINDER * 3)), ""),
    "422 fail_on": (422, batch(("ik.sdl", IK_MANUAL)), "?fail_on=error"),
    "422 too many files": (422, batch(*[(f"f{i}.sdl", "DEFINITION\n") for i in range(3)]), ""),
    "422 bad query": (422, batch(("a.sdl", CYLINDER)), "?format=pdf"),
}


@pytest.mark.parametrize("rejection", sorted(REJECTIONS))
async def test_a_rejected_delivery_can_be_sent_again(rejection: str) -> None:
    status, body, query = REJECTIONS[rejection]
    headers = {"x-github-delivery": f"redeliver-{rejection}"}
    async with client(max_files=2, max_body_bytes=3 * len(CYLINDER)) as api:
        assert (await post(api, body, query=query, headers=headers)).status_code == status
        fixed = await post(api, batch(("a.sdl", CYLINDER)), query="?fail_on=error", headers=headers)
        assert fixed.status_code == 200, fixed.text
        _problem(await post(api, batch(("a.sdl", CYLINDER)), headers=headers), 409, "replayed-delivery")


async def test_rejections_before_the_body_is_read_spend_nothing(api: httpx.AsyncClient) -> None:
    body, headers = batch(("a.sdl", CYLINDER)), {"x-animsdl-delivery": "early"}
    _problem(await post(api, body, headers=headers, secret="wrong"), 401, "bad-signature")
    stale = {**headers, "x-animsdl-timestamp": "nan"}
    _problem(await post(api, body, headers=stale), 401, "bad-signature")
    plain = {**headers, "content-type": "text/plain"}
    _problem(await post(api, body, headers=plain), 415, "unsupported-media-type")
    assert (await post(api, body, headers=headers)).status_code == 200


async def test_a_server_error_spends_nothing(api: httpx.AsyncClient, monkeypatch: pytest.MonkeyPatch) -> None:
    headers = {"x-animsdl-delivery": "crash"}
    _problem(await _server_error(api, headers, monkeypatch), 500, "internal-error")
    assert (await post(api, batch(("a.sdl", CYLINDER)), headers=headers)).status_code == 200


async def test_a_replay_is_refused_before_any_work(
    api: httpx.AsyncClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    headers = {"x-animsdl-delivery": "once"}
    assert (await post(api, batch(("a.sdl", CYLINDER)), headers=headers)).status_code == 200
    # A replay whose body would be a 400, or whose work would fail, is still the 409: its body
    # is never read and nothing is validated.
    _problem(await post(api, b"{not json", headers=headers), 409, "replayed-delivery")
    _problem(await _server_error(api, headers, monkeypatch), 409, "replayed-delivery")


async def test_without_a_delivery_id_nothing_is_remembered(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER))
    assert [(await post(api, body)).status_code for _ in range(3)] == [200, 200, 200]


async def test_of_concurrent_deliveries_of_one_id_exactly_one_succeeds() -> None:
    shared = Gate(3)
    app = gate(create_app(Settings(webhook_secret=SECRET)), shared)
    async with client(app) as api:
        statuses = await race([api, api, api], shared, "twice-at-once")
    assert shared.arrived == 3  # all three passed the replay check before any was spent
    assert sorted(statuses) == [200, 409, 409]


async def test_workers_sharing_a_folder_refuse_each_other_s_replays(tmp_path: Path) -> None:
    shared = Gate(2)
    first, second = (
        gate(create_app(Settings(webhook_secret=SECRET, state_dir=str(tmp_path))), shared) for _ in range(2)
    )
    async with client(first) as one, client(second) as two:
        assert sorted(await race([one, two], shared, "both-workers")) == [200, 409]
        assert shared.arrived == 2
        body, headers = batch(("a.sdl", CYLINDER)), {"x-animsdl-delivery": "sequential"}
        assert (await post(one, body, headers=headers)).status_code == 200
        _problem(await post(two, body, headers=headers), 409, "replayed-delivery")


class _Flaky(MemoryIds):
    """Spent ids that can stop answering, as an unreachable Redis does."""

    down = False

    def is_spent(self, delivery: str) -> bool:
        if self.down:
            raise StoreUnavailable("Redis cannot be reached (ConnectionError)")
        return super().is_spent(delivery)

    def spend(self, delivery: str) -> bool:
        if self.down:
            raise StoreUnavailable("Redis cannot be reached (ConnectionError)")
        return super().spend(delivery)


async def test_an_unavailable_store_is_a_503_never_an_accept() -> None:
    app = create_app(Settings(webhook_secret=SECRET))
    store = _Flaky()
    app.state.services = dataclasses.replace(app.state.services, deliveries=Deliveries(store))
    async with client(app) as api:
        body, headers = batch(("a.sdl", CYLINDER)), {"x-animsdl-delivery": "while-down"}
        store.down = True
        assert "cannot be consulted" in _problem(await post(api, body, headers=headers), 503, "unavailable")
        store.down = False
        assert (await post(api, body, headers=headers)).status_code == 200
        store.down = True
        _problem(await post(api, body, headers=headers), 503, "unavailable")
        assert (await post(api, body)).status_code == 200  # no id: nothing to look up


# Batches: two files with one path. Before, the last replaced the others and was reported for
# each, so an invalid file passed fail_on=error with 200.


@pytest.mark.parametrize(
    ("first", "second", "path"),
    [
        ("a.sdl", "a.sdl", "a.sdl"),
        ("a.sdl", "./a.sdl", "a.sdl"),
        ("shot/a.sdl", "shot//a.sdl", "shot/a.sdl"),
        ("shot/a.sdl", "shot\\a.sdl", "shot/a.sdl"),
        ("shot/a.sdl", ".\\shot\\.\\a.sdl", "shot/a.sdl"),
        ("shot/a.sdl", "shot/lib/../a.sdl", "shot/a.sdl"),
        ("/abs/a.sdl", "//abs/a.sdl", "/abs/a.sdl"),
    ],
)
async def test_two_files_with_one_path_are_a_400_naming_it(
    api: httpx.AsyncClient, first: str, second: str, path: str
) -> None:
    body = batch((first, IK_MANUAL), ("other.sdl", CYLINDER), (second, CYLINDER))
    response = await post(api, body, query="?fail_on=error")
    detail = _problem(response, 400, "malformed-request")
    assert response.json()["path"] == path
    assert repr(path) in detail and repr(first) in detail


async def test_paths_that_only_look_alike_are_distinct(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER), ("A.sdl", CYLINDER), ("shot/a.sdl", CYLINDER), ("a.sdl.sdl", CYLINDER))
    report = (await post(api, body)).json()
    assert [f["path"] for f in report["files"]] == ["a.sdl", "A.sdl", "shot/a.sdl", "a.sdl.sdl"]


async def test_sarif_names_the_repository_and_commit_when_the_repository_is_a_url(
    api: httpx.AsyncClient,
) -> None:
    body = batch(("scenes/ik.sdl", IK_MANUAL), repository="https://git.example.org/studio/shots")
    run = json.loads((await post(api, body, query="?format=sarif")).text)["runs"][0]
    assert run["versionControlProvenance"] == [
        {
            "repositoryUri": "https://git.example.org/studio/shots",
            "revisionId": "4f2c9e1",
            "mappedTo": {"uriBaseId": "%SRCROOT%"},
        }
    ]
    assert "originalUriBaseIds" not in run
    bare = json.loads((await post(api, batch(("scenes/ik.sdl", IK_MANUAL)), query="?format=sarif")).text)
    assert "versionControlProvenance" not in bare["runs"][0]
