"""Outputs never lose or replace the user's files (CLI in a separate process)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest

from faultkit import (ROOT, assert_one_line_failure, cli, digests, fill, no_staging_left,
                      remount_read_only, tmpfs)

# ------------------------------------------------------------------ full disk


@pytest.mark.parametrize("flag,name", [("--save", "old.FCStd"), ("--json", "old.json"),
                                       ("--report", "old.html"), ("--csv", "old.csv")])
def test_full_disk_keeps_the_previous_output(block_file, flag, name):
    """A full disk: exit 2 naming the file, the previous output byte-identical."""
    before_in = digests(block_file)
    with tmpfs(2048) as mnt:
        old = mnt / name
        old.write_bytes(b"previous valid content\n")
        fill(mnt)
        before = digests(old)
        proc = cli("fixture", block_file, "--mode", "gravity", flag, old)
        line = assert_one_line_failure(proc, 2, str(old))
        assert "previous file is kept" in line or "No space left" in line
        assert digests(old) == before
        assert no_staging_left(mnt)
    assert digests(block_file) == before_in


def test_save_on_full_disk_leaves_no_broken_file(block_file):
    """No previous file: nothing at all is left, not a truncated zip."""
    with tmpfs(2048) as mnt:
        fill(mnt)
        target = mnt / "new.FCStd"
        proc = cli("fixture", block_file, "--mode", "gravity", "--save", target)
        assert_one_line_failure(proc, 2, str(target))
        assert not target.exists()
        assert no_staging_left(mnt)


def test_one_failing_output_writes_none(block_file, tmp_path):
    """JSON would fit but the report does not: neither is replaced."""
    good = tmp_path / "good.json"
    good.write_text('{"old": true}\n')
    before = digests(good)
    with tmpfs(2048) as mnt:
        fill(mnt)
        proc = cli("fixture", block_file, "--mode", "gravity", "--json", good,
                   "--report", mnt / "r.html")
        assert_one_line_failure(proc, 2, "r.html")
    assert digests(good) == before
    assert no_staging_left(tmp_path)


def test_read_only_folder_names_path_and_os_error(block_file):
    with tmpfs(1024) as mnt:
        old = mnt / "r.json"
        old.write_text("{}\n")
        remount_read_only(mnt)
        proc = cli("analyze", block_file, "--json", old)
        assert_one_line_failure(proc, 2, str(old), "Read-only file system")
        assert old.read_text() == "{}\n"


@pytest.mark.parametrize("flag", ["--json", "--save"])
def test_dev_full_names_path_and_os_error(block_file, flag):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    args = ("fixture", block_file, "--mode", "gravity") if flag == "--save" else ("analyze", block_file)
    if flag == "--save":
        proc = cli(*args, "--save", "/dev/full")
        assert_one_line_failure(proc, 2, "/dev/full")  # not a .FCStd name
    else:
        proc = cli(*args, flag, "/dev/full")
        assert_one_line_failure(proc, 2, "/dev/full", "No space left on device")
    assert os.path.exists("/dev/full") and not Path("/dev/full").is_file()


def test_dev_null_is_accepted(block_file):
    proc = cli("analyze", block_file, "--json", "/dev/null")
    assert proc.returncode == 0, proc.stderr
    assert not Path("/dev/null").is_file()


# ------------------------------------------------------------------ overwrite guard


def test_hard_link_of_the_input_is_refused(block_file, tmp_path):
    other = tmp_path / "second_name.json"
    os.link(block_file, other)
    before = digests(block_file)
    proc = cli("analyze", block_file, "--json", other)
    assert_one_line_failure(proc, 2, "--json", "input")
    assert digests(block_file) == before


def test_symbolic_link_to_the_input_is_refused(block_file, tmp_path):
    other = tmp_path / "alias.html"
    other.symlink_to(block_file)
    before = digests(block_file)
    proc = cli("analyze", block_file, "--report", other)
    assert_one_line_failure(proc, 2, "--report", "input")
    assert digests(block_file) == before


@pytest.mark.parametrize("how", ["same", "hardlink"])
def test_linked_part_file_is_refused(linked_files, tmp_path, how):
    asm, part = linked_files
    target = part
    if how == "hardlink":
        target = tmp_path / "part_again.FCStd"
        os.link(part, target)
    before = digests(asm.parent)
    proc = cli("fixture", asm, "--mode", "gravity", "--save", target)
    assert_one_line_failure(proc, 2, "--save", "links to")
    assert digests(asm.parent) == before


def test_same_file_for_two_outputs_is_refused(block_file, tmp_path):
    out = tmp_path / "both.json"
    proc = cli("fixture", block_file, "--json", out, "--csv", out)
    assert_one_line_failure(proc, 2, "same file")
    assert not out.exists()


def test_folder_as_output_is_refused(block_file, tmp_path):
    proc = cli("analyze", block_file, "--json", tmp_path)
    assert_one_line_failure(proc, 2, "folder")


# ------------------------------------------------------------------ links of a saved copy


def _link_values(path):
    with zipfile.ZipFile(path) as zf:
        xml = zf.read("Document.xml").decode()
    import re

    return [v for v in re.findall(r'<XLink file="([^"]*)"', xml) if v]


def test_save_in_another_folder_keeps_linked_parts(linked_files, tmp_path):
    asm, part = linked_files
    before = digests(asm.parent)
    ref = cli("analyze", asm, "--json", tmp_path / "ref.json")
    assert ref.returncode == 0, ref.stderr
    n_parts = len(json.loads((tmp_path / "ref.json").read_text())["parts"])
    assert n_parts == 3
    copy = tmp_path / "elsewhere" / "deeper" / "copy.FCStd"
    proc = cli("fixture", asm, "--mode", "gravity", "--save", copy)
    assert proc.returncode == 0, proc.stderr
    assert digests(asm.parent) == before
    (value,) = set(_link_values(copy))
    assert (copy.parent / value).resolve() == part.resolve()
    again = cli("analyze", copy, "--json", tmp_path / "again.json")
    assert again.returncode == 0, again.stderr
    data = json.loads((tmp_path / "again.json").read_text())
    assert len(data["parts"]) == n_parts
    assert data["verdict"] == json.loads((tmp_path / "ref.json").read_text())["verdict"]


def test_save_next_to_the_input_keeps_links_as_they_are(linked_files, tmp_path):
    asm, _part = linked_files
    copy = asm.parent / "copy.FCStd"
    proc = cli("fixture", asm, "--mode", "gravity", "--save", copy)
    assert proc.returncode == 0, proc.stderr
    assert set(_link_values(copy)) == {"parts/part.FCStd"}


# ------------------------------------------------------------------ Ctrl-C


@pytest.mark.parametrize("delay", [0.3, 2.5])
def test_ctrl_c_exits_130_with_one_line_and_no_output(unstable_file, tmp_path, delay):
    out = tmp_path / "out"
    before = digests(unstable_file)
    proc = subprocess.Popen(
        [sys.executable, "-m", "fixturing", "fixture", str(unstable_file), "--fewest",
         "--json", str(out / "r.json"), "--report", str(out / "r.html"),
         "--save", str(out / "s.FCStd")],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=600)
    done = subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)
    if done.returncode == 0:  # finished before the signal: nothing to check
        pytest.skip("the run ended before Ctrl-C arrived")
    assert_one_line_failure(done, 130, "interrupted")
    assert not out.exists() or not any(out.iterdir())
    assert digests(unstable_file) == before


def test_output_below_a_file_names_path_and_os_error(block_file, tmp_path):
    blocker = tmp_path / "plain_file"
    blocker.write_text("x")
    target = blocker / "r.json"
    proc = cli("analyze", block_file, "--json", target)
    assert_one_line_failure(proc, 2, str(target), "is a file, not a folder")
    assert blocker.read_text() == "x"


def test_save_needs_an_fcstd_name(block_file, tmp_path):
    proc = cli("fixture", block_file, "--mode", "gravity", "--save", tmp_path / "copy.step")
    assert_one_line_failure(proc, 2, "copy.step", ".FCStd")
    assert not (tmp_path / "copy.step").exists()


# ------------------------------------------------------------------ killed runs


_STAGE_AND_WAIT = """
import sys, time
from fixturing.core.atomic import AtomicOutputs
out = AtomicOutputs()
out.stage(sys.argv[1], lambda p: p.write_text("partial"))
print("staged", flush=True)
time.sleep(600)
"""


def test_next_run_removes_the_staging_folder_of_a_killed_run(block_file, tmp_path):
    """A run killed with SIGKILL while writing leaves its hidden staging folder
    (nothing can remove it then); the next CLI run writing there removes it."""
    target = tmp_path / "out" / "r.json"
    target.parent.mkdir()
    target.write_text('{"previous": true}\n')
    killed = subprocess.Popen([sys.executable, "-c", _STAGE_AND_WAIT, str(target)], cwd=ROOT,
                              stdout=subprocess.PIPE, text=True)
    assert killed.stdout.readline().strip() == "staged"
    os.kill(killed.pid, signal.SIGKILL)
    killed.wait()
    assert not no_staging_left(target.parent)
    assert json.loads(target.read_text()) == {"previous": True}

    proc = cli("fixture", block_file, "--mode", "gravity", "--json", target)
    assert proc.returncode == 0, proc.stderr
    assert no_staging_left(target.parent)
    assert json.loads(target.read_text())["verdict"]
