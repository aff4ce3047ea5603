"""Staging folders left by a run killed with SIGKILL are removed by the next run, safely.

A child process stages an output and stops before committing; it is then
killed outright (no clean-up code runs), or kept alive to show that a live
run's folder is never touched.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fixturing.core.atomic import LOCK_NAME, STALE_AGE_S, AtomicOutputs, clean_stale

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.skipif(not hasattr(os, "fork") or sys.platform == "win32",
                                reason="flock and SIGKILL are POSIX")

#: Stages ``argv[1]`` and waits, as a run would while it still computes.
_STAGER = """
import sys, time
from fixturing.core.atomic import AtomicOutputs
out = AtomicOutputs()
out.stage(sys.argv[1], lambda p: p.write_text("partial"))
print("staged", flush=True)
time.sleep(600)
"""


def _stager(target: Path) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", _STAGER, str(target)], cwd=ROOT,
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "staged"
    return proc


def _staging(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if ".fixturing-" in p.name)


def test_killed_run_leaves_a_folder_that_the_next_run_removes(tmp_path):
    target = tmp_path / "result.json"
    target.write_text("previous")
    proc = _stager(target)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    (left,) = _staging(tmp_path)
    assert (left / LOCK_NAME).is_file() and (left / "result.json").read_text() == "partial"
    assert target.read_text() == "previous"  # the killed run changed nothing

    with AtomicOutputs() as out:  # the next run, writing another file in that folder
        out.stage(tmp_path / "other.csv", lambda p: p.write_text("a,b\n"))
        out.commit()
    assert _staging(tmp_path) == []
    assert target.read_text() == "previous"
    assert (tmp_path / "other.csv").read_text() == "a,b\n"


def test_live_run_keeps_its_folder(tmp_path):
    target = tmp_path / "result.json"
    proc = _stager(target)
    try:
        (live,) = _staging(tmp_path)
        assert clean_stale(tmp_path) == []
        with AtomicOutputs() as out:
            out.stage(target, lambda p: p.write_text("{}"))
            out.commit()
        assert live.is_dir() and (live / "result.json").read_text() == "partial"
        assert target.read_text() == "{}"
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    assert clean_stale(tmp_path) == [live]
    assert not live.exists()


def test_folders_that_are_not_plainly_staging_are_kept(tmp_path):
    """A user's folder that only looks like one, or holds anything else, stays."""
    target = tmp_path / "result.json"
    proc = _stager(target)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    (left,) = _staging(tmp_path)
    (left / "notes.txt").write_text("mine")  # not a file a run writes
    odd = tmp_path / ".data.fixturing-notahex!"
    odd.mkdir()
    (odd / "data").write_text("x")
    sub = tmp_path / ".x.fixturing-0123abcd"
    (sub / "nested").mkdir(parents=True)
    assert clean_stale(tmp_path) == []
    assert (left / "notes.txt").exists() and odd.is_dir() and sub.is_dir()


def test_folder_without_lock_is_removed_only_when_old(tmp_path):
    """Staging folders of older versions have no lock: only their age tells."""
    old = tmp_path / ".r.json.fixturing-0123abcd"
    old.mkdir()
    (old / "r.json").write_text("{")
    assert clean_stale(tmp_path) == []  # it may be a run that is writing now
    past = time.time() - STALE_AGE_S - 60
    os.utime(old, (past, past))
    assert clean_stale(tmp_path) == [old]
