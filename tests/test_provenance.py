"""Where the files come from: the git work tree read from ``.git``, the webhook's repository."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from animsdl.operations import provenance
from animsdl.operations.provenance import local_render_context, repository_uri, webhook_provenance
from animsdl.render import Provenance

COMMIT = "4f2c9e1" + "0" * 33
OTHER = "a" * 40


def fake_git(
    top: Path, head: str, *, config: str = "", refs: dict[str, str] | None = None, packed: str = ""
) -> Path:
    git = top / ".git"
    git.mkdir(parents=True)
    (git / "HEAD").write_text(head + "\n")
    (git / "config").write_text(config)
    for name, value in (refs or {}).items():
        (git / name).parent.mkdir(parents=True, exist_ok=True)
        (git / name).write_text(value + "\n")
    if packed:
        (git / "packed-refs").write_text(packed)
    return git


ORIGIN = '[core]\n\tbare = false\n[remote "origin"]\n\turl = https://token@git.example.org/studio/shots.git\n'


def test_a_branch_its_loose_ref_and_the_origin_without_credentials(tmp_path: Path) -> None:
    fake_git(tmp_path, "ref: refs/heads/main", config=ORIGIN, refs={"refs/heads/main": COMMIT})
    (tmp_path / "scenes").mkdir()
    context = local_render_context("https://animsdl.example.org", str(tmp_path / "scenes"))
    assert context.source_root == str(tmp_path) and context.public_url == "https://animsdl.example.org"
    assert context.provenance == Provenance("https://git.example.org/studio/shots.git", COMMIT, "main")


def test_a_packed_ref_and_a_detached_head(tmp_path: Path) -> None:
    packed = f"# pack-refs with: peeled\n{OTHER} refs/heads/dev\n^{COMMIT}\n"
    fake_git(tmp_path / "a", "ref: refs/heads/dev", packed=packed)
    assert local_render_context(None, str(tmp_path / "a")).provenance == Provenance(
        (tmp_path / "a").as_uri() + "/", OTHER, "dev"
    )
    fake_git(tmp_path / "b", COMMIT, config=ORIGIN)
    found = local_render_context(None, str(tmp_path / "b")).provenance
    assert found is not None and (found.revision_id, found.branch) == (COMMIT, None)


def test_a_branch_without_commits_has_no_revision(tmp_path: Path) -> None:
    fake_git(tmp_path, "ref: refs/heads/main", config=ORIGIN)
    found = local_render_context(None, str(tmp_path)).provenance
    assert found is not None and (found.revision_id, found.branch) == (None, "main")


def test_a_linked_work_tree_reads_its_head_and_the_common_folder(tmp_path: Path) -> None:
    """``git worktree add`` leaves a ``.git`` file; refs and config live in the main repository."""
    main = fake_git(
        tmp_path / "main", "ref: refs/heads/main", config=ORIGIN, refs={"refs/heads/topic": OTHER}
    )
    linked = main / "worktrees" / "topic"
    linked.mkdir(parents=True)
    (linked / "HEAD").write_text("ref: refs/heads/topic\n")
    (linked / "commondir").write_text("../..\n")
    (tmp_path / "topic").mkdir()
    (tmp_path / "topic" / ".git").write_text(f"gitdir: {linked}\n")
    context = local_render_context(None, str(tmp_path / "topic"))
    assert context.source_root == str(tmp_path / "topic")
    assert context.provenance == Provenance("https://git.example.org/studio/shots.git", OTHER, "topic")


def test_outside_any_work_tree_the_root_is_the_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(provenance, "_MAX_DEPTH", 1)
    context = local_render_context(None, str(tmp_path))
    assert (context.source_root, context.provenance) == (str(tmp_path), None)


def test_an_unreadable_git_folder_gives_no_provenance(tmp_path: Path) -> None:
    git = fake_git(tmp_path, "ref: refs/heads/main", config=ORIGIN)
    (git / "config").write_bytes(b"\xff\xfe not utf-8")
    context = local_render_context(None, str(tmp_path))
    assert (context.source_root, context.provenance) == (str(tmp_path), None)


@pytest.mark.parametrize(
    ("remote", "uri"),
    [
        ("https://user:secret@git.example.org/a/b.git", "https://git.example.org/a/b.git"),
        ("git@github.com:owner/name.git", "ssh://github.com/owner/name.git"),
        ("ssh://git@host.example:2222/x", "ssh://host.example:2222/x"),
        ("../shared.git", None),
        ("ftp://host/x", None),
        ("studio/shots", None),
        ("https://host/a\nb", None),
    ],
)
def test_remote_urls_become_absolute_uris_without_credentials(remote: str, uri: str | None) -> None:
    assert repository_uri(remote, None) == uri


def test_a_remote_that_is_a_path_is_a_file_uri_from_the_work_tree(tmp_path: Path) -> None:
    assert repository_uri("../shared.git", str(tmp_path / "top")) == (tmp_path / "shared.git").as_uri()


def test_the_webhook_repository_counts_when_it_is_a_url() -> None:
    assert webhook_provenance("https://git.example.org/studio/shots", "4f2c9e1") == Provenance(
        "https://git.example.org/studio/shots", "4f2c9e1"
    )
    assert webhook_provenance("studio/shots", "4f2c9e1") is None


def test_a_real_git_checkout_reads_as_git_says(tmp_path: Path) -> None:
    env = {**os.environ, "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.invalid"}
    env |= {"GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@example.invalid"}

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], cwd=tmp_path, env=env, capture_output=True, text=True, check=True
        ).stdout

    git("init", "-q", "-b", "work")
    git("remote", "add", "origin", "git@git.example.org:studio/shots.git")
    (tmp_path / "a.sdl").write_text("DEFINITION\n")
    git("add", "-A")
    git("commit", "-q", "-m", "one")
    git("pack-refs", "--all")
    head = git("rev-parse", "HEAD").strip()
    found = local_render_context(None, str(tmp_path)).provenance
    assert found == Provenance("ssh://git.example.org/studio/shots.git", head, "work")
