"""Every document kept in ``tests/`` (and the bundled example) through the command line.

No input may produce a traceback, on stdout or on stderr, and every run ends
with a documented exit code (README, "Exit codes"): 0 a verdict, 2 bad
input or an output that cannot be written (one ``error:`` line naming it), 3
no fixture.  Exit 1 (an unexpected error) is a failure of this test.  The
documents and every file next to them stay byte-identical.

Each document is run as a new user would: ``analyze`` with every output,
``fixture`` with every output and ``--save`` (in gravity mode, the cheaper
one: robust synthesis on these files is tested elsewhere and would double
this sweep's time), and, when the document fixes nothing, ``analyze
--fixed`` on its lowest part (read from the fixture's JSON).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from clikit import ROOT, cli, digests, traceback_free

#: Extensions of the documents the CLI reads (any case).
EXTENSIONS = {".fcstd", ".step", ".stp", ".brep", ".brp"}
#: Exit codes the README documents for a run that did not fail unexpectedly.
DOCUMENTED = {0, 2, 3}


def _documents() -> list[Path]:
    found = [p for folder in (ROOT / "tests", ROOT / "resources" / "examples")
             for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in EXTENSIONS]
    return sorted(found)


DOCUMENTS = _documents()

def _params():
    return [pytest.param(p, id=str(p.relative_to(ROOT))) for p in DOCUMENTS]


def _check(proc, what: str) -> None:
    """A documented exit code, no traceback, one ``error:`` line on failure."""
    shown = f"{what}: exit {proc.returncode}\nstdout:\n{proc.stdout[-3000:]}\nstderr:\n{proc.stderr[-3000:]}"
    assert traceback_free(proc), shown
    assert proc.returncode in DOCUMENTED, shown
    errors = [ln for ln in proc.stderr.splitlines() if ln.startswith("error:")]
    if proc.returncode == 2:
        assert len(errors) == 1, shown
        assert "unexpected" not in errors[0] and "sErrMsg" not in errors[0], shown
    else:
        assert not errors, shown


def _strict_json(path: Path) -> dict:
    """The JSON written, parsed strictly (a bare NaN or Infinity is an error)."""
    def refuse(token):
        raise ValueError(f"{path.name}: non-finite number {token} in JSON")

    return json.loads(path.read_text(encoding="utf-8"), parse_constant=refuse)


def _lowest_part(data: dict) -> str | None:
    parts = [p for p in data.get("parts") or [] if p.get("com_mm")]
    if not parts:
        return None
    return min(parts, key=lambda p: p["com_mm"][2])["name"]


def test_documents_found():
    """The sweep below is not empty: the bundled example and the real documents are found."""
    names = {p.name for p in DOCUMENTS}
    assert "table_and_boxes.FCStd" in names
    assert any(p.suffix.lower() in (".step", ".stp") for p in DOCUMENTS)
    assert len(DOCUMENTS) >= 5


@pytest.mark.parametrize("document", _params())
def test_no_traceback_and_documented_exit(document, tmp_path):
    before = digests(document.parent)

    out = tmp_path / "analyze"
    proc = cli("analyze", document, "--json", out / "a.json", "--csv", out / "a.csv",
               "--report", out / "a.html")
    _check(proc, "analyze")
    if proc.returncode == 0:
        assert _strict_json(out / "a.json")["verdict"] in ("stable", "neutral", "unstable")
    else:
        assert not (out / "a.json").exists(), "a failed run wrote its JSON"
    nothing_fixed = proc.returncode == 2 and "nothing is fixed" in proc.stderr

    out = tmp_path / "fixture"
    proc = cli("fixture", document, "--mode", "gravity", "--json", out / "f.json", "--csv",
               out / "f.csv", "--report", out / "f.html", "--save", out / "saved.FCStd")
    _check(proc, "fixture")
    data = _strict_json(out / "f.json") if proc.returncode in (0, 3) else {}
    if proc.returncode == 0:
        assert data["fixture_found"] or not data["fixture_needed"], data.get("message")
        assert (out / "saved.FCStd").stat().st_size > 0
    assert not [p for p in out.rglob("*") if ".fixturing-" in p.name], "staging folder left"

    lowest = _lowest_part(data)
    if nothing_fixed and lowest is not None:
        proc = cli("analyze", document, "--fixed", lowest, "--json", tmp_path / "fixed.json")
        _check(proc, f"analyze --fixed {lowest}")
        if proc.returncode == 0:
            assert _strict_json(tmp_path / "fixed.json")["verdict"] in ("stable", "neutral", "unstable")

    assert digests(document.parent) == before, "the document or a file next to it changed"
