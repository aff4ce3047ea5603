"""Bad options and damaged inputs: exit 2 (or 3) and one line, never 'unexpected'."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from faultkit import ROOT, assert_one_line_failure, cli, digests

from fixturing.core import lp


@pytest.mark.parametrize("args,words", [
    (("analyze", "--tolerance", "inf"), ("tolerance", "finite")),
    (("analyze", "--tolerance", "nan"), ("tolerance", "finite")),
    (("analyze", "--tolerance", "-1"), ("tolerance", "at least 0")),
    (("analyze", "--density", "nan"), ("density",)),
    (("analyze", "--density", "0"), ("density", "positive")),
    (("fixture", "--time-limit", "-1"), ("time_limit", "positive")),
    (("fixture", "--time-limit", "nan"), ("time_limit", "finite")),
    (("fixture", "--tip-radius", "nan"), ("tip_radius", "finite")),
    (("fixture", "--clearance", "nan"), ("clearance", "finite")),
    (("fixture", "--disturbance", "inf"), ("disturbance", "finite")),
    (("analyze", "--gravity", "0", "0", "-1e300"), ("gravity", "unreasonable")),
    (("analyze", "--gravity", "0", "0", "nan"), ("gravity", "finite")),
    (("analyze", "--gravity", "0", "0", "0"), ("gravity", "zero")),
    (("fixture", "--mode", "sideways"), ("mode", "sideways")),
])
def test_bad_number_exits_2_with_one_line(block_file, tmp_path, args, words):
    out = tmp_path / "r.json"
    before = digests(block_file)
    proc = cli(args[0], block_file, *args[1:], "--json", out)
    assert_one_line_failure(proc, 2, *words)
    assert not out.exists()
    assert digests(block_file) == before


@pytest.mark.parametrize("args,words", [
    (("analyze", "IN", "--gravity", "0", "0"), ("--gravity", "expected 3", "--help")),
    (("analyze", "IN", "--tolerance", "abc"), ("--tolerance", "invalid float", "--help")),
    (("analyze", "IN", "--solver", "cplex"), ("--solver", "cplex", "--help")),
    (("analyze", "IN", "--bogus"), ("--bogus", "--help")),
    (("fixture",), ("input", "--help")),
    ((), ("command", "--help")),
])
def test_argparse_errors_are_one_line_with_a_hint(block_file, args, words):
    args = [block_file if a == "IN" else a for a in args]
    proc = cli(*args)
    line = assert_one_line_failure(proc, 2, *words)
    assert "usage:" not in proc.stderr and line.startswith("error: ")


def test_unknown_backend_in_environment(block_file):
    proc = cli("analyze", block_file, env={"FIXTURING_LP_BACKEND": "bogus"})
    assert_one_line_failure(proc, 2, "FIXTURING_LP_BACKEND", "bogus")


def test_highspy_asked_for_but_missing(block_file, tmp_path):
    """A Python where ``import highspy`` fails (a blocking module on the path)."""
    block = tmp_path / "block"
    (block / "highspy").mkdir(parents=True)
    (block / "highspy" / "__init__.py").write_text("raise ImportError('highspy blocked for this test')\n")
    env = {"PYTHONPATH": os.pathsep.join([str(block), str(ROOT), os.environ.get("PYTHONPATH", "")])}
    proc = cli("analyze", block_file, "--solver", "highspy", env=env)
    assert_one_line_failure(proc, 2, "highspy", "not installed")
    ok = cli("analyze", block_file, "--solver", "scipy", env=env)
    assert ok.returncode == 0, ok.stderr


# ------------------------------------------------------------------ damaged inputs


def _rewrite(src: Path, dst: Path, change) -> Path:
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = change(info.filename, zin.read(info.filename))
            if data is not None:
                zout.writestr(info.filename, data)
    return dst


def _damaged(kind: str, good: Path, folder: Path) -> Path:
    bad = folder / f"{kind}.FCStd"
    if kind == "truncated":
        data = good.read_bytes()
        bad.write_bytes(data[: len(data) // 2])
    elif kind == "not_a_zip":
        bad.write_text("<Document/>\n")
    elif kind == "empty":
        bad.write_bytes(b"")
    elif kind == "bad_xml":
        _rewrite(good, bad, lambda n, d: d[: len(d) // 2] if n == "Document.xml" else d)
    elif kind == "no_document_xml":
        _rewrite(good, bad, lambda n, d: None if n == "Document.xml" else d)
    elif kind == "missing_brp":
        with zipfile.ZipFile(good) as zf:
            last = sorted(n for n in zf.namelist() if n.endswith(".brp"))[-1]
        _rewrite(good, bad, lambda n, d: None if n == last else d)
    return bad


@pytest.mark.parametrize("kind,words", [
    ("truncated", ("truncated",)),
    ("not_a_zip", ("not a zip",)),
    ("empty", ("empty",)),
    ("bad_xml", ("Document.xml", "not valid XML")),
    ("no_document_xml", ("no Document.xml",)),
    ("missing_brp", ("lacks", ".brp", "object")),
])
def test_damaged_document_has_its_own_message(block_file, tmp_path, kind, words):
    bad = _damaged(kind, block_file, tmp_path)
    before = digests(bad)
    proc = cli("analyze", bad, "--json", tmp_path / "r.json")
    line = assert_one_line_failure(proc, 2, str(bad), *words)
    assert "has no solids" not in line and "Invalid project file" not in line
    assert digests(bad) == before
    assert not (tmp_path / "r.json").exists()


def test_unreadable_input_says_permission_denied(block_file, tmp_path):
    """Run as an unprivileged user (root reads everything)."""
    if os.geteuid() != 0:
        pytest.skip("needs root to switch to another user")
    import pwd

    try:
        nobody = pwd.getpwnam("nobody")
    except KeyError:
        pytest.skip("no user 'nobody'")
    import tempfile

    folder = Path(tempfile.mkdtemp(prefix="fixturing-perm-"))  # outside pytest's private folder
    os.chmod(folder, 0o755)
    try:
        _run_as(nobody, folder, block_file)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def _run_as(nobody, folder: Path, block_file: Path) -> None:
    home = folder / "home"
    home.mkdir()
    os.chown(home, nobody.pw_uid, nobody.pw_gid)
    secret = folder / "secret.FCStd"
    shutil.copy(block_file, secret)
    os.chmod(secret, 0o600)
    before = digests(secret)

    def demote():
        os.setgid(nobody.pw_gid)
        os.setuid(nobody.pw_uid)

    env = dict(os.environ, HOME=str(home))
    try:
        probe = subprocess.run([sys.executable, "-c", "import fixturing, FreeCAD"], cwd=ROOT,
                               env=env, capture_output=True, text=True, preexec_fn=demote,
                               timeout=300)
    except PermissionError as exc:  # the checkout or its venv lies in a folder only root enters
        pytest.skip(f"the unprivileged user cannot run this checkout's Python: {exc}")
    if probe.returncode != 0:
        pytest.skip(f"the unprivileged user cannot run this checkout: {probe.stderr.strip()[-200:]}")
    proc = subprocess.run([sys.executable, "-m", "fixturing", "analyze", str(secret)], cwd=ROOT,
                          env=env, capture_output=True, text=True, preexec_fn=demote, timeout=600)
    assert_one_line_failure(proc, 2, str(secret), "permission denied")
    assert digests(secret) == before


# ------------------------------------------------------------------ no allowed area


@pytest.mark.parametrize("extra,why", [
    (("--tip-radius", "1000"), "tip radius"),
    (("--forbid", "Base", "Over"), "forbidden"),
])
def test_no_allowed_area_exits_3_with_the_reason_in_json(unstable_file, tmp_path, extra, why):
    out = tmp_path / "r.json"
    before = digests(unstable_file)
    proc = cli("fixture", unstable_file, "--mode", "gravity", *extra, "--json", out)
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr
    data = json.loads(out.read_text())
    assert data["fixture_needed"] is True and data["fixture_found"] is False
    assert why in data["message"] and data["fixels"] == []
    assert set(data["unheld_parts"]) == {"Base", "Over"}
    assert digests(unstable_file) == before
