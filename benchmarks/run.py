"""Benchmarks of the Fixturing pipeline.

Three parts, all printed as tables and written as JSON to ``--out``:

1. **Analysis** end to end through FreeCAD: in-memory documents of ``Part::Box``
   objects (a standing tower and a running-bond brick wall of N boxes on a
   fixed floor) run through :func:`fixturing.api.analyze_path`; time per stage.
2. **Synthesis** on the core only (no FreeCAD, parts from
   :func:`fixturing.core.polyhedron.box_part`): a toppling tower and a wall
   with loose bricks on top, per fixel mode; LP sizes and times.
3. **Fewest fixels** (MIP, gravity mode) against the number of candidate
   regions.
4. **Friction**: the analysis of the tower and the wall without and with
   friction (mu = 0.5) in the same run, and gravity-mode synthesis on the
   toppling tower with friction.

Run ``python -m benchmarks.run`` (full), ``--quick`` (no N = 1000, shorter
MIP limit) or ``--sizes 10 100``; ``--profile`` adds cProfile listings of the
largest cases.  Only numbers are printed: nothing here asserts on speed.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import math
import os
import platform
import pstats
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from fixturing.core import synthesis as synthesis_module  # noqa: E402
from fixturing.core.budget import run_deadline  # noqa: E402
from fixturing.core.errors import SolverError  # noqa: E402
from fixturing.core.model import Assembly  # noqa: E402
from fixturing.core.pipeline import run_analysis  # noqa: E402
from fixturing.core.polyhedron import box_part  # noqa: E402
from fixturing.core.face_pricing import pricing_applies  # noqa: E402
from fixturing.core.regions import RegionSettings, build_candidates  # noqa: E402
from fixturing.core.synthesis import SynthesisSettings, synthesize  # noqa: E402
from fixturing.core.tolerance import Tolerances  # noqa: E402

SEED = 20240613

# Tower boxes and bricks (mm).
BOX = (20.0, 20.0, 10.0)
BRICK = (200.0, 100.0, 50.0)
HALF = (100.0, 100.0, 50.0)
FLOOR_THICKNESS = 10.0

# Fixel LP count per mode (robust: gravity + 12 disturbances; immobilise: 12
# unit wrenches), used to estimate whether a large robust run fits the budget.
LPS_PER_MODE = {"gravity": 1, "robust": 13, "immobilise": 12}
#: Estimated time of a mode relative to gravity mode, for the budget: the
#: load cases share one warm-started LP, so far less than the LP count.
COST_PER_MODE = {"gravity": 1, "robust": 4, "immobilise": 4}


# --------------------------------------------------------------------------
# Scenes as plain lists of boxes, shared by the FreeCAD and the core builds.
# --------------------------------------------------------------------------


@dataclass
class Block:
    """An axis-aligned box: name, size (dx, dy, dz) and lower corner, in mm."""

    name: str
    size: tuple
    origin: tuple
    fixed: bool = False


def _floor(blocks: list[Block], margin: float) -> Block:
    lo = np.min([b.origin for b in blocks], axis=0)
    hi = np.max([np.add(b.origin, b.size) for b in blocks], axis=0)
    return Block("Floor", (hi[0] - lo[0] + 2 * margin, hi[1] - lo[1] + 2 * margin, FLOOR_THICKNESS),
                 (lo[0] - margin, lo[1] - margin, -FLOOR_THICKNESS), fixed=True)


def tower(n: int, seed: int = SEED, *, topple: bool = False) -> list[Block]:
    """A tower of ``n`` boxes on a fixed floor.

    Standing (``topple=False``): every box is off the axis by at most 5 % of
    its width in x and y (not accumulated), so the centre of mass of every
    sub-stack stays well inside the patch it stands on.

    Toppling (``topple=True``): the tower stands at the floor's +x edge, the
    lowest box reaching 45 % of its width past it (alone it would stand),
    and every box is 15-35 % of the width further out than the one below.
    From two boxes on, the whole tower and the stacks above many levels
    lean out of their support.
    """
    rng = np.random.default_rng(seed)
    w, d, h = BOX
    blocks = []
    x = 0.0
    for k in range(n):
        if topple:
            x += (0.15 + 0.20 * rng.random()) * w if k else 0.0
            dx = x
        else:
            dx = (rng.random() - 0.5) * 0.1 * w
        dy = (rng.random() - 0.5) * 0.1 * d
        blocks.append(Block(f"Box{k + 1}", BOX, (dx, dy, k * h)))
    base = blocks[0]
    x_edge = base.origin[0] + (0.55 * w if topple else 5.5 * w)
    floor = Block("Floor", (10 * w, 10 * d, FLOOR_THICKNESS),
                  (x_edge - 10 * w, base.origin[1] - 4.5 * d, -FLOOR_THICKNESS), fixed=True)
    return [floor] + blocks


def _wall_pieces(n: int, per_row: int) -> list[Block]:
    """``n`` pieces in running bond: even rows ``per_row`` bricks, odd rows a
    half brick, ``per_row - 1`` bricks and a half brick; the top row may be
    partial (filled from the left)."""
    H = BRICK[2]
    out: list[Block] = []
    row = 0
    while len(out) < n:
        if row % 2 == 0:
            sizes = [BRICK] * per_row
        else:
            sizes = [HALF] + [BRICK] * (per_row - 1) + [HALF]
        x = 0.0
        for size in sizes:
            if len(out) == n:
                break
            out.append(Block(f"Brick{len(out) + 1}", size, (x, 0.0, row * H)))
            x += size[0]
        row += 1
    return out


def wall(n: int) -> list[Block]:
    """A running-bond wall of ``n`` bricks (half bricks close the odd rows)."""
    bricks = _wall_pieces(n, max(2, math.ceil(math.sqrt(n))))
    return [_floor(bricks, 100.0)] + bricks


def _pieces_in_rows(per_row: int, rows: int) -> int:
    return sum(per_row + (r % 2) for r in range(rows))


def wall_with_loose(n: int) -> list[Block]:
    """A wall of complete rows plus about ``n / 50`` loose bricks on its top.

    The wall (``per_row`` and ``rows`` picked so that wall plus loose bricks
    make exactly ``n`` movable parts) is the running bond of :func:`wall`.
    The loose bricks lie across every second piece of the top row, so the
    gaps between them leave room for fixels on their ends.  Each rests on
    70 % of the wall's thickness and reaches past its +y face, its centre of
    mass 0.3 thicknesses beyond the face: it topples.
    """
    target = max(1, n // 50)
    best = None
    for per_row in range(2, n + 1):
        for rows in range(1, n + 1):
            pieces = _pieces_in_rows(per_row, rows)
            if pieces >= n:
                break
            loose = n - pieces
            top = per_row + ((rows - 1) % 2)
            if loose > (top + 1) // 2:
                continue
            score = (abs(loose - target), abs(per_row - math.sqrt(n)))
            if best is None or score < best[0]:
                best = (score, per_row, rows, loose)
    if best is None:
        raise ValueError(f"no wall with loose bricks has {n} parts")
    _, per_row, rows, loose = best
    bricks = _wall_pieces(_pieces_in_rows(per_row, rows), per_row)
    L, W, H = BRICK
    top_z = max(b.origin[2] for b in bricks)
    top_row = sorted((b for b in bricks if b.origin[2] == top_z), key=lambda b: b.origin[0])
    out = list(bricks)
    for k, b in enumerate(top_row[::2][:loose]):
        xc = b.origin[0] + 0.5 * b.size[0]
        # Across the wall (long side along y), from y = 0.3 W to 0.3 W + L.
        out.append(Block(f"Loose{k + 1}", (W, L, H), (xc - 0.5 * W, 0.3 * W, top_z + H)))
    return [_floor(bricks, 100.0)] + out


# --------------------------------------------------------------------------
# Builders
# --------------------------------------------------------------------------


def freecad():
    """FreeCAD's App module (raises InputError when FreeCAD is missing)."""
    from fixturing.cad import import_freecad

    return import_freecad()


def build_document(blocks: list[Block], name: str):
    """An in-memory FreeCAD document with one ``Part::Box`` per block."""
    App = freecad()
    try:
        doc = App.newDocument(name, hidden=True, temp=True)
    except TypeError:  # older signatures
        doc = App.newDocument(name)
    for b in blocks:
        obj = doc.addObject("Part::Box", b.name)
        obj.Label = b.name
        obj.Length, obj.Width, obj.Height = b.size
        obj.Placement = App.Placement(App.Vector(*b.origin), App.Rotation())
        if b.fixed:
            obj.addProperty("App::PropertyBool", "Fixed", "Fixturing", "Part does not move")
            obj.Fixed = True
    doc.recompute()
    return doc


def build_assembly(blocks: list[Block]) -> Assembly:
    """The same scene as core parts (no CAD kernel)."""
    return Assembly([box_part(b.name, b.size, b.origin, fixed=b.fixed) for b in blocks])


# --------------------------------------------------------------------------
# Output helpers
# --------------------------------------------------------------------------


def fmt(value, digits: int = 3) -> str:
    """Numbers for tables: seconds with 3 decimals, ints as ints."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if value != 0 and abs(value) < 10 ** -digits:
            return f"{value:.1e}"
        return f"{value:.{digits}f}"
    return str(value)


def table(title: str, headers: list[str], rows: list[list]) -> str:
    """An aligned text table (numbers right-aligned, text left-aligned)."""
    cells = [[fmt(v) for v in r] for r in rows]
    widths = [max([len(h)] + [len(r[k]) for r in cells]) for k, h in enumerate(headers)]
    numeric = [all(isinstance(r[k], (int, float, np.integer, type(None))) and not isinstance(r[k], bool)
                   for r in rows) for k in range(len(headers))]

    def line(vals):
        return "  ".join(v.rjust(w) if num else v.ljust(w) for v, w, num in zip(vals, widths, numeric)).rstrip()

    out = [title, line(headers), "  ".join("-" * w for w in widths)]
    out.extend(line(r) for r in cells)
    return "\n".join(out)


def emit(text: str = "") -> None:
    print(text, flush=True)


def environment() -> dict:
    import highspy  # noqa: F401
    import scipy
    import shapely

    env = {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
           "shapely": shapely.__version__, "cpus": os.cpu_count(), "machine": platform.machine()}
    try:
        env["freecad"] = ".".join(freecad().Version()[:3])
    except Exception:  # noqa: BLE001 - FreeCAD is optional for parts 2 and 3
        env["freecad"] = None
    return env


def rss_mb() -> float:
    """Resident memory of this process (MB), from /proc (0 where there is none)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return 0.0


class PeakMemory:
    """Highest resident memory while the ``with`` block runs (a thread samples /proc every 20 ms).

    ``peak_mb`` is the highest RSS seen, ``delta_mb`` its rise above the
    RSS at the start (what the case itself needed).
    """

    def __init__(self, interval: float = 0.02):
        self.interval = interval
        self.start_mb = self.peak_mb = 0.0
        self._stop = None

    def __enter__(self):
        import threading

        self.start_mb = self.peak_mb = rss_mb()
        self._stop = threading.Event()

        def sample():
            while not self._stop.wait(self.interval):
                self.peak_mb = max(self.peak_mb, rss_mb())

        self._thread = threading.Thread(target=sample, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.peak_mb = max(self.peak_mb, rss_mb())
        return False

    @property
    def delta_mb(self) -> float:
        return self.peak_mb - self.start_mb


def profile_call(fn, *args, limit: int = 18, **kw):
    """Run ``fn`` under cProfile; return its result and the top functions by own time."""
    prof = cProfile.Profile()
    result = prof.runcall(fn, *args, **kw)
    buf = io.StringIO()
    st = pstats.Stats(prof, stream=buf)
    st.sort_stats("tottime").print_stats(limit)
    text = buf.getvalue()
    lines = text.splitlines()
    start = next((i for i, ln in enumerate(lines) if ln.strip().startswith("ncalls")), 0)
    short = [ln.replace(str(ROOT) + os.sep, "") for ln in lines[start:] if ln.strip()]
    return result, "\n".join(short)


# --------------------------------------------------------------------------
# 1. Analysis through FreeCAD
# --------------------------------------------------------------------------

STAGES = ["read_and_face_data", "broad_phase", "narrow_phase", "exact_checks", "lp"]


def bench_analysis(sizes: list[int], profile: bool, repeat: int) -> tuple[list[dict], list[str]]:
    from fixturing import api

    App = freecad()
    scenes = {"tower": lambda n: tower(n), "wall": wall}
    # Both scenes stand; frictionless contacts leave level sliding free.
    expected = {"tower": "neutral", "wall": "neutral"}
    results, profiles = [], []
    for scene, make in scenes.items():
        for n in sizes:
            blocks = make(n)
            t0 = time.perf_counter()
            doc = build_document(blocks, f"Bench_{scene}_{n}")
            t_doc = time.perf_counter() - t0
            try:
                # The fastest of ``repeat`` runs (the document is read afresh
                # each time); one run from 10 000 parts on.  The first run's
                # peak resident memory is reported.
                best = None
                mem = None
                for _ in range(max(1, repeat if n < 10000 else 1)):
                    with PeakMemory() as pm:
                        c0, t0 = time.process_time(), time.perf_counter()
                        run = api.analyze_path(doc)
                        total, cpu = time.perf_counter() - t0, time.process_time() - c0
                    mem = mem or pm
                    if best is None or total < best[1]:
                        best = (run, total, cpu)
                    del run
                run, total, cpu = best
                if profile and n == max(sizes):
                    # A second, untimed run under the profiler.
                    _, prof = profile_call(api.analyze_path, doc)
                    profiles.append(f"cProfile: analysis, {scene}, N = {n} (top functions by own time)\n{prof}")
            finally:
                App.closeDocument(doc.Name)
            tm = run.analysis.timings
            row = {"scene": scene, "n": n, "parts": len(run.analysis.assembly.parts), "document_build": t_doc,
                   **{k: float(tm.get(k, 0.0)) for k in STAGES}, "total": total, "cpu": cpu,
                   "extraction": sum(float(tm.get(k, 0.0)) for k in STAGES[:4]),
                   "contacts": len(run.analysis.contacts), "verdict": run.analysis.verdict,
                   "expected": expected[scene], "peak_rss_mb": mem.peak_mb, "rss_rise_mb": mem.delta_mb,
                   "lp_solves": [{k: v for k, v in s.items()} for s in run.analysis.stability.solves]}
            results.append(row)
            emit(f"  analysis {scene:5s} N={n:<5d} total {total:7.3f} s  ({row['contacts']} contacts, "
                 f"{row['verdict']}, peak {mem.peak_mb:.0f} MB)")
            del run, best
    return results, profiles


def print_analysis(results: list[dict]) -> None:
    headers = ["scene", "N", "doc build s", "read+faces s", "broad s", "narrow s", "exact s", "LPs s",
               "total s", "CPU s", "contacts", "verdict", "expected", "peak MB", "rise MB"]
    rows = [[r["scene"], r["n"], r["document_build"], r["read_and_face_data"], r["broad_phase"],
             r["narrow_phase"], r["exact_checks"], r["lp"], r["total"], r.get("cpu"), r["contacts"], r["verdict"],
             r["expected"], round(r["peak_rss_mb"]), round(r["rss_rise_mb"])] for r in results]
    emit(table("Analysis through FreeCAD (document build is not part of total; peak MB = highest "
               "resident memory of the process during the run, rise MB = above its start)", headers, rows))
    emit()
    ratio_rows = _growth_rows(results, ("extraction", "read_and_face_data", "narrow_phase", "broad_phase",
                                        "lp", "total", "cpu"))
    if ratio_rows:
        emit(table("Growth (time ratio between sizes; linear growth = size ratio; "
                   "extraction = read+faces + broad + narrow + exact; CPU: process CPU s of the whole analysis)",
                   ["scene", "sizes", "size ratio", "extraction", "read+faces", "narrow", "broad", "LPs", "total",
                    "CPU"],
                   ratio_rows))
        emit()


def _growth_rows(results: list[dict], keys: tuple[str, ...]) -> list[list]:
    """Per scene and pair of consecutive sizes: the size ratio and each of ``keys``' time ratios."""
    rows = []
    for scene in sorted({r["scene"] for r in results}):
        by_n = {r["n"]: r for r in results if r["scene"] == scene}
        ns = sorted(by_n)
        for a, b in zip(ns, ns[1:]):
            rows.append([scene, f"{b}/{a}", b / a]
                        + [by_n[b][k] / max(by_n[a][k], 1e-12) for k in keys])
    return rows


def bench_analysis_core(sizes: list[int]) -> list[dict]:
    """The analysis scenes on the core (``box_part``, no FreeCAD): CPU and wall s, peak memory, LPs.

    One run per case, in one process, so that the CPU-second ratio between
    sizes is measured under one load (the wall seconds follow the load of
    the machine).
    """
    results = []
    for scene, make in (("tower", lambda n: tower(n)), ("wall", wall)):
        for n in sizes:
            asm = build_assembly(make(n))
            stages: dict[str, tuple[float, str]] = {}  # stage -> (CPU s at its start, detail)
            with PeakMemory() as pm:
                c0, t0 = time.process_time(), time.perf_counter()
                res = run_analysis(asm, Tolerances(), require_fixed=False,
                                   progress=lambda st, d="": stages.setdefault(st, (time.process_time(), d)))
                total, cpu = time.perf_counter() - t0, time.process_time() - c0
            force = [s for s in res.stability.solves if s["lp"].startswith("force")]
            c_narrow, pairs = stages.get("narrow_phase", (c0, "0 pairs"))
            c_lp = stages.get("lp", (c0 + cpu, ""))[0]
            row = {"scene": scene, "n": n, "total": total, "cpu": cpu, "verdict": res.verdict,
                   "contacts": len(res.contacts), "peak_rss_mb": pm.peak_mb, "rss_rise_mb": pm.delta_mb,
                   **{k: float(res.timings.get(k, 0.0)) for k in ("broad_phase", "narrow_phase", "lp")},
                   # CPU s from the narrow phase's start to the LP stage's (pairs from the broad phase),
                   # and of the LP stage (wrench matrix, force certificate, free motions).
                   "pairs": int(pairs.split()[0]), "narrow_cpu": c_lp - c_narrow, "lp_cpu": c0 + cpu - c_lp,
                   "force_lp": " + ".join(f"{s['lp']} {s['status']} {s['seconds']:.2f} s" for s in force),
                   "lp_solves": [dict(s) for s in res.stability.solves]}
            results.append(row)
            emit(f"  core analysis {scene:5s} N={n:<5d} {total:8.2f} s, CPU {cpu:8.2f} s ({row['contacts']} "
                 f"contacts, {row['verdict']}, peak {pm.peak_mb:.0f} MB; {row['force_lp']})")
            del res, asm
    return results


def print_analysis_core(results: list[dict]) -> None:
    headers = ["scene", "N", "total s", "CPU s", "broad s", "narrow s", "narrow CPU s", "pairs",
               "CPU ms/pair", "LPs s", "LPs CPU s", "force LP", "contacts", "verdict", "peak MB", "rise MB"]
    rows = [[r["scene"], r["n"], r["total"], r["cpu"], r["broad_phase"], r["narrow_phase"], r["narrow_cpu"],
             r["pairs"], 1e3 * r["narrow_cpu"] / max(r["pairs"], 1), r["lp"], r["lp_cpu"],
             r["force_lp"], r["contacts"], r["verdict"], round(r["peak_rss_mb"]), round(r["rss_rise_mb"])]
            for r in results]
    emit(table("Analysis on the core (no FreeCAD; one run per case, in one process)", headers, rows))
    emit()
    ratio_rows = _growth_rows(results, ("cpu", "total", "lp", "narrow_cpu", "lp_cpu"))
    if ratio_rows:
        emit(table("Growth on the core (CPU s ratio decides under a changing load; target <= 12 for 10x parts)",
                   ["scene", "sizes", "size ratio", "CPU", "total", "LPs", "narrow CPU", "LPs CPU"], ratio_rows))
        emit()


# --------------------------------------------------------------------------
# 2. Synthesis on the core
# --------------------------------------------------------------------------


class _VerifyTimer:
    """Times :func:`fixturing.core.synthesis.verify` inside ``synthesize``."""

    def __init__(self):
        self.seconds = 0.0
        self.cpu = 0.0
        self._orig = synthesis_module.verify

    def __enter__(self):
        def timed(*a, **kw):
            t0, c0 = time.perf_counter(), time.process_time()
            try:
                return self._orig(*a, **kw)
            finally:
                self.seconds += time.perf_counter() - t0
                self.cpu += time.process_time() - c0

        synthesis_module.verify = timed
        return self

    def __exit__(self, *exc):
        synthesis_module.verify = self._orig
        return False


def prepare(blocks: list[Block]):
    """Core analysis and candidate regions of a scene (with timings)."""
    asm = build_assembly(blocks)
    t0, c0 = time.perf_counter(), time.process_time()
    res = run_analysis(asm, Tolerances(), require_fixed=False)
    t_an = time.perf_counter() - t0
    CPU["analysis"] = time.process_time() - c0
    between = [c for c in res.contacts if c.b >= 0]
    t0, c0 = time.perf_counter(), time.process_time()
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings())
    t_cand = time.perf_counter() - t0
    CPU["candidates"] = time.process_time() - c0
    return asm, res, between, cand, t_an, t_cand


def lazy_candidates(asm, res, between):
    """The candidate set of a priced gravity fixture (faces built on demand), with its timings."""
    t0, c0 = time.perf_counter(), time.process_time()
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings(), lazy=True)
    CPU["candidates"] = time.process_time() - c0
    return cand, time.perf_counter() - t0


def bench_pricing(sizes: list[int]) -> list[dict]:
    """Gravity fixture of the toppling tower with every face's regions, then with faces priced.

    One process per run: the analysis and the full candidate stage once,
    the gravity synthesis on them ("all faces"), then the lazy candidate
    set and the gravity synthesis that builds regions only on the faces the
    LP's duals do not price out ("priced"), whatever the size threshold.
    """
    from fixturing.core import face_pricing

    rows = []
    for n in sizes:
        asm, res, between, cand, t_an, t_cand = prepare(tower(n, topple=True))
        cpu_an, cpu_cand = CPU["analysis"], CPU["candidates"]
        settings = SynthesisSettings(mode="gravity")
        for variant in ("all faces", "priced"):
            use, tc, cc = cand, t_cand, cpu_cand
            saved = face_pricing.PRICING_MIN_FACES
            if variant == "priced":
                use, tc = lazy_candidates(asm, res, between)
                cc = CPU["candidates"]
            t0 = time.perf_counter()
            try:
                face_pricing.PRICING_MIN_FACES = 0
                syn, t_verify = run_synthesis(asm, res, between, use, settings)
            finally:
                face_pricing.PRICING_MIN_FACES = saved
            t_syn = time.perf_counter() - t0
            grav = [s for s in syn.solves if s["lp"] == "gravity"]
            method = grav[-1].get("method") if grav else None
            row = {"n": n, "variant": variant, "analysis_seconds": t_an, "cpu_analysis": cpu_an,
                   "candidates_seconds": tc, "cpu_candidates": cc, "synthesis_seconds": t_syn,
                   "cpu_synthesis": CPU["synthesis"], "verify_seconds": t_verify, "cpu_verify": CPU["verify"],
                   "regions": len(use.regions), "fixels": len(syn.fixels), "total_force": syn.total_force,
                   "verified": bool(syn.ok), "method": method,
                   "faces_built": grav[-1].get("faces_built") if grav else None,
                   "faces_open": grav[-1].get("faces_open") if grav else None,
                   "pricing_rounds": grav[-1].get("pricing_rounds") if grav else None,
                   "fixel_lp_seconds": sum(s.get("pricing_seconds") or s["seconds"] for s in grav),
                   "message": syn.message}
            row["fixture_ratio"] = (t_an + tc + t_syn) / max(t_an, 1e-12)
            row["cpu_fixture_ratio"] = (cpu_an + cc + CPU["synthesis"]) / max(cpu_an, 1e-12)
            rows.append(row)
            emit(f"  pricing toppling tower N={n} {variant}: fixture/analyze {row['fixture_ratio']:.2f} "
                 f"(CPU {row['cpu_fixture_ratio']:.2f}), {row['fixels']} fixels, verified {row['verified']}")
    return rows


def print_pricing(rows: list[dict]) -> None:
    emit(table("Gravity fixture of the toppling tower: regions on every face, or on the faces the fixel "
               "LP's duals do not price out (one run; seconds wall (CPU))",
               ["N", "variant", "analysis s", "candidates s", "synthesis s", "verify s", "fixel LPs s",
                "faces built", "regions", "fixels", "total force N", "fixture/analyze", "CPU ratio",
                "verified"],
               [[r["n"], r["variant"], f"{r['analysis_seconds']:.2f} ({r['cpu_analysis']:.2f})",
                 f"{r['candidates_seconds']:.2f} ({r['cpu_candidates']:.2f})",
                 f"{r['synthesis_seconds']:.2f} ({r['cpu_synthesis']:.2f})",
                 f"{r['verify_seconds']:.2f} ({r['cpu_verify']:.2f})", r["fixel_lp_seconds"],
                 f"{r['faces_built']} of {r['faces_open']}" if r["faces_built"] is not None else "all",
                 r["regions"], r["fixels"], f"{r['total_force']:.6f}", r["fixture_ratio"],
                 r["cpu_fixture_ratio"], r["verified"]] for r in rows]))
    emit()


#: Process CPU seconds of the last analysis, candidates, synthesis and verification
#: (steadier than wall time on a shared machine; HiGHS runs one thread here).
CPU: dict = {}


def run_synthesis(asm, res, between, cand, settings: SynthesisSettings):
    c0 = time.process_time()
    with _VerifyTimer() as vt:
        syn = synthesize(asm, between, cand, res.tolerances, settings)
    CPU["synthesis"], CPU["verify"] = time.process_time() - c0, vt.cpu
    return syn, vt.seconds


def synthesis_row(scene, n, mode, asm, res, cand, t_an, t_cand, syn, t_verify) -> dict:
    fixel_lps = [s for s in syn.solves if s["lp"] != "gravity-forces"]
    lp_s = sum(s["seconds"] for s in syn.solves)
    big = max(fixel_lps, key=lambda s: s["variables"]) if fixel_lps else {}
    return {
        "scene": scene, "n": n, "mode": mode, "parts": len(asm.parts), "verdict": res.verdict,
        "analysis_seconds": t_an, "regions": len(cand.regions), "candidates_seconds": t_cand,
        "lps": len(fixel_lps), "variables": big.get("variables"), "rows": big.get("rows"),
        "nonzeros": big.get("nonzeros"),
        "seconds_per_lp": (sum(s["seconds"] for s in fixel_lps) / len(fixel_lps)) if fixel_lps else None,
        "lp_seconds": lp_s, "verify_seconds": t_verify,
        "build_seconds": max(syn.seconds - lp_s - t_verify, 0.0),
        "synthesis_seconds": syn.seconds, "total_seconds": t_cand + syn.seconds,
        "cpu_analysis": CPU.get("analysis"), "cpu_candidates": CPU.get("candidates"),
        "cpu_synthesis": CPU.get("synthesis"),
        "cpu_verify": CPU.get("verify"),
        "fixels": len(syn.fixels), "verified": bool(syn.ok), "message": syn.message,
        "statuses": sorted({s["status"] for s in syn.solves}),
        "solves": syn.solves,
    }


def error_row(scene, n, mode, asm, res, cand, t_cand, exc, seconds) -> dict:
    """A synthesis case that raised: kept in the results with its message."""
    return {"scene": scene, "n": n, "mode": mode, "parts": len(asm.parts), "verdict": res.verdict,
            "regions": len(cand.regions), "candidates_seconds": t_cand, "error": True,
            "message": f"{type(exc).__name__}: {exc}", "total_seconds": t_cand + seconds,
            "synthesis_seconds": seconds, "verified": False}


SYNTHESIS_SCENES = {"tower": lambda n: tower(n, topple=True), "wall+loose": wall_with_loose}


def bench_synthesis(sizes: list[int], profile: bool, budget: float, scenes: list[str] | None = None,
                    only_modes: list[str] | None = None) -> tuple[list[dict], list[str]]:
    """Gravity, robust (and, at the smallest size, immobilise) synthesis of each scene.

    ``scenes`` and ``only_modes`` restrict the run (default: every scene of
    :data:`SYNTHESIS_SCENES`, every mode).
    """
    results, profiles = [], []
    for scene, make in SYNTHESIS_SCENES.items():
        if scenes and scene not in scenes:
            continue
        for n in sizes:
            asm, res, between, cand, t_an, t_cand = prepare(make(n))
            modes = ["gravity", "robust"] + (["immobilise"] if n == min(sizes) else [])
            modes = [m for m in modes if not only_modes or m in only_modes]
            gravity_seconds = None
            for mode in modes:
                if mode != "gravity" and n >= 1000 and gravity_seconds is not None:
                    estimate = gravity_seconds * COST_PER_MODE[mode]
                    if estimate > budget:
                        emit(f"  synthesis {scene} N={n} {mode}: skipped (estimated {estimate:.0f} s "
                             f"> {budget:.0f} s budget)")
                        results.append({"scene": scene, "n": n, "mode": mode, "skipped": True,
                                        "estimated_seconds": estimate})
                        continue
                settings = SynthesisSettings(mode=mode)
                use, t_use = cand, t_cand
                if mode == "gravity" and pricing_applies(asm, mode, False, settings.form, settings.elements,
                                                         settings.margin, settings.loads, None,
                                                         sum(len(asm.parts[i].planar_faces) for i in asm.movable)):
                    # As run_fixture does: regions only on the faces the LP's duals do not price out.
                    cpu_full = CPU["candidates"]  # the full set's (lazy_candidates overwrites it)
                    use, t_use = lazy_candidates(asm, res, between)
                t0 = time.perf_counter()
                try:
                    syn, t_verify = run_synthesis(asm, res, between, use, settings)
                except Exception as exc:  # noqa: BLE001 - reported, the other cases still run
                    row = error_row(scene, n, mode, asm, res, cand, t_cand, exc, time.perf_counter() - t0)
                    results.append(row)
                    emit(f"  synthesis {scene} N={n} {mode}: error after {row['total_seconds']:.3f} s: "
                         f"{row['message']}")
                    continue
                if profile and n == max(sizes) and mode == "gravity":
                    # Second, untimed runs under the profiler: candidates, then synthesis.
                    _, prof = profile_call(build_candidates, asm, between, res.tolerances.gap, RegionSettings())
                    profiles.append(f"cProfile: candidate regions, {scene}, N = {n} "
                                    f"(top functions by own time)\n{prof}")
                    _, prof = profile_call(run_synthesis, asm, res, between, cand, settings)
                    profiles.append(f"cProfile: synthesis {mode}, {scene}, N = {n} "
                                    f"(top functions by own time)\n{prof}")
                lazy = use.lazy if use is not cand else None
                row = synthesis_row(scene, n, mode, asm, res, use, t_an, t_use, syn, t_verify)
                if use is not cand:
                    CPU["candidates"] = cpu_full
                    # The regions built during the synthesis (left out of robust/gravity,
                    # whose candidates are shared and left out too).
                    row["lazy_build_seconds"] = lazy.seconds if lazy is not None else None
                    row["cpu_lazy_build"] = lazy.cpu if lazy is not None else None
                if mode == "gravity":
                    gravity_seconds = row["synthesis_seconds"] - (row.get("lazy_build_seconds") or 0.0)
                results.append(row)
                emit(f"  synthesis {scene} N={n} {mode}: {row['total_seconds']:.3f} s, "
                     f"{row['fixels']} fixels, verified {row['verified']}")
    return results, profiles


def print_synthesis(results: list[dict]) -> None:
    headers = ["scene", "N", "mode", "verdict", "regions", "cand s", "LPs", "vars", "rows", "nonzeros",
               "s/LP", "LP s", "build s", "verify s", "total s", "fixels", "verified"]
    rows = []
    for r in results:
        if r.get("skipped"):
            rows.append([r["scene"], r["n"], r["mode"], "skipped", None, None, None, None, None, None,
                         None, None, None, None, r["estimated_seconds"], None, None])
            continue
        if r.get("error"):
            rows.append([r["scene"], r["n"], r["mode"], "error", r["regions"], r["candidates_seconds"], None,
                         None, None, None, None, None, None, None, r["total_seconds"], None, False])
            continue
        rows.append([r["scene"], r["n"], r["mode"], r["verdict"], r["regions"], r["candidates_seconds"],
                     r["lps"], r["variables"], r["rows"], r["nonzeros"], r["seconds_per_lp"], r["lp_seconds"],
                     r["build_seconds"], r["verify_seconds"], r["total_seconds"], r["fixels"], r["verified"]])
    emit(table("Synthesis on the core (LP size = largest fixel LP; LP s = all solves incl. final force LP; "
               "build s = matrix assembly and other work; total = candidates + synthesis; "
               "skipped rows show the estimate)", headers, rows))
    emit()
    failed = [r for r in results if not r.get("skipped") and not r["verified"]]
    for r in failed:
        emit(f"  {r['scene']} N={r['n']} {r['mode']}: {r['message']}")
    if failed:
        emit()
    print_targets(results)


def _command_seconds(row: dict, prefix: str = "") -> float:
    """Analysis + candidates + synthesis of a synthesis row: one ``fixture`` command on the core.

    ``prefix`` ``"cpu_"`` gives process CPU seconds instead of wall seconds.
    """
    if prefix:
        return row["cpu_analysis"] + row["cpu_candidates"] + row["cpu_synthesis"]
    return row["analysis_seconds"] + row["candidates_seconds"] + row["synthesis_seconds"]


def print_targets(results: list[dict]) -> None:
    """The synthesis targets as ratios of times measured in this run.

    fixture/analyze: (analysis + candidates + gravity synthesis) / analysis;
    robust/gravity: robust synthesis / gravity synthesis (candidates and
    analysis shared, so left out; so are the regions a priced gravity
    synthesis builds on its way, see :mod:`fixturing.core.face_pricing`);
    verify/synthesis: verification / the rest of the synthesis it verifies;
    fixture robust/gravity: the whole ``fixture --mode robust`` over the
    whole ``fixture --mode gravity`` (the issue's measure), each analysis +
    that mode's candidate set (every face's regions for robust, the lazy set
    of a priced gravity fixture) + synthesis, as ``run_fixture`` runs them.
    """
    ok = {(r["scene"], r["n"], r["mode"]): r for r in results
          if not r.get("skipped") and not r.get("error")}
    rows = []
    for (scene, n, mode), r in sorted(ok.items(), key=lambda kv: (kv[0][0], kv[0][1], kv[0][2])):
        grav = ok.get((scene, n, "gravity"))
        fixture_ratio = ((r["analysis_seconds"] + r["candidates_seconds"] + r["synthesis_seconds"])
                         / max(r["analysis_seconds"], 1e-12)) if mode == "gravity" else None
        robust_ratio = (r["synthesis_seconds"] / max(grav["synthesis_seconds"]
                                                      - (grav.get("lazy_build_seconds") or 0.0), 1e-12)
                        if mode == "robust" and grav else None)
        verify_ratio = r["verify_seconds"] / max(r["synthesis_seconds"] - r["verify_seconds"], 1e-12)
        cpu_robust = (r["cpu_synthesis"] / max(grav["cpu_synthesis"] - (grav.get("cpu_lazy_build") or 0.0),
                                               1e-12)
                      if mode == "robust" and grav else None)
        cpu_verify = r["cpu_verify"] / max(r["cpu_synthesis"] - r["cpu_verify"], 1e-12)
        whole, cpu_whole = None, None
        if mode == "robust" and grav:
            whole = _command_seconds(r) / max(_command_seconds(grav), 1e-12)
            if r.get("cpu_candidates") is not None and grav.get("cpu_candidates") is not None:
                cpu_whole = _command_seconds(r, "cpu_") / max(_command_seconds(grav, "cpu_"), 1e-12)
        cpu_fixture = ((r["cpu_analysis"] + r["cpu_candidates"] + r["cpu_synthesis"])
                       / max(r["cpu_analysis"], 1e-12)
                       if mode == "gravity" and r.get("cpu_candidates") is not None else None)
        rows.append([scene, n, mode, r["analysis_seconds"], r["candidates_seconds"], r["synthesis_seconds"],
                     r["verify_seconds"], fixture_ratio, robust_ratio, whole, verify_ratio, cpu_fixture,
                     cpu_robust, cpu_whole, cpu_verify])
    if rows:
        emit(table("Synthesis targets (ratios in this run; targets: fixture/analyze <= 2 in gravity mode, "
                   "robust/gravity <= 3, verify/synthesis <= 0.5; robust/gravity = synthesis only, "
                   "fixture robust/gravity = analysis + candidates + synthesis of each mode)",
                   ["scene", "N", "mode", "analysis s", "cand s", "synthesis s", "verify s",
                    "fixture/analyze", "robust/gravity", "fixture robust/gravity", "verify/synthesis",
                    "fixture/analyze CPU", "robust/gravity CPU", "fixture robust/gravity CPU",
                    "verify/synthesis CPU"], rows))
        emit()


# --------------------------------------------------------------------------
# 3. Fewest fixels (MIP)
# --------------------------------------------------------------------------


def bench_mip(sizes: list[int], time_limit: float, compare: bool = False) -> list[dict]:
    """Fewest fixels on the toppling tower; ``compare``: each size without and with the motion cuts."""
    from fixturing.core import fewest

    results = []
    rounds_default, groups_default = fewest.CUT_ROUNDS, fewest.GROUP_PARTS
    # compare: no motion cuts; the cuts without the smallest falling groups; all.
    variants = ((0, 0), (rounds_default, 0), (rounds_default, groups_default)) if compare else \
        ((rounds_default, groups_default),)
    for n in sizes:
        asm, res, between, cand, t_an, t_cand = prepare(tower(n, topple=True))
        for rounds, groups in variants:
            fewest.CUT_ROUNDS, fewest.GROUP_PARTS = rounds, groups
            try:
                results.append(_mip_row(n, asm, res, between, cand, t_cand, time_limit))
            finally:
                fewest.CUT_ROUNDS, fewest.GROUP_PARTS = rounds_default, groups_default
            results[-1]["motion_cuts_on"] = rounds > 0
            results[-1]["groups_on"] = groups > 0
    return results


def _mip_row(n, asm, res, between, cand, t_cand, time_limit) -> dict:
    """One fewest-fixel synthesis of a prepared tower, as a result row."""
    settings = SynthesisSettings(mode="gravity", fewest=True, time_limit=time_limit)
    # As fixture --fewest: the time limit is the synthesis' deadline.
    with run_deadline(time_limit):
        syn, t_verify = run_synthesis(asm, res, between, cand, settings)
    mip = [s for s in syn.solves if s.get("integers")]
    m = mip[0] if mip else {}
    heur = [s for s in syn.solves if "rounding" in str(s.get("lp"))]
    row = {"n": n, "parts": len(asm.parts), "verdict": res.verdict, "regions": len(cand.regions),
           "candidates_seconds": t_cand, "mip_seconds": m.get("seconds"), "mip_status": m.get("status"),
           "variables": m.get("variables"), "integers": m.get("integers"), "rows": m.get("rows"),
           "synthesis_seconds": syn.seconds, "fixels": len(syn.fixels), "lp_fixels": syn.lp_fixel_count,
           "mip_gap": float(syn.mip_gap), "verified": bool(syn.ok), "message": syn.message,
           "heuristic_seconds": heur[0]["seconds"] if heur else None,
           "heuristic_steps": heur[0].get("steps") if heur else None,
           "start_fixels": m.get("start_fixels"), "cuts": m.get("cuts"),
           "cut_seconds": m.get("cut_seconds"), "relaxation_bound": m.get("relaxation_bound"),
           "lower_bound": m.get("lower_bound"), "cover_bound": m.get("cover_bound"),
           "groups": m.get("groups"),
           "cpu_synthesis": CPU.get("synthesis"),
           "time_limit": time_limit, "solves": syn.solves}
    emit(f"  MIP tower N={n}: {row['regions']} regions, {fmt(row['mip_seconds'])} s, "
         f"{row['fixels']} fixels (LP {row['lp_fixels']}), gap {row['mip_gap']:.3f}")
    return row


def print_mip(results: list[dict]) -> None:
    headers = ["N", "motion cuts", "groups", "regions", "binaries", "heuristic s", "start fixels", "cuts", "cut s", "MIP s",
               "status", "total s", "CPU s", "fixels", "fixels LP", "cover bound", "lower bound", "gap", "verified"]
    rows = [[r["n"], "on" if r.get("motion_cuts_on", True) else "off",
             r.get("groups") if r.get("groups_on", True) else "off", r["regions"], r["integers"],
             r.get("heuristic_seconds"), r.get("start_fixels"),
             r.get("cuts"), r.get("cut_seconds"), r["mip_seconds"], r["mip_status"], r["synthesis_seconds"],
             r.get("cpu_synthesis"), r["fixels"], r["lp_fixels"], r.get("cover_bound"), r.get("lower_bound"),
             r["mip_gap"], r["verified"]] for r in results]
    limit = results[0]["time_limit"] if results else 0
    emit(table(f"Fewest fixels (MIP, gravity mode, toppling tower, time limit {limit:g} s; "
               "total includes the plain LP run for comparison)", headers, rows))
    emit()


# --------------------------------------------------------------------------


# --------------------------------------------------------------------------
# 4. Friction
# --------------------------------------------------------------------------

#: Coefficient of friction of the friction benchmark.
FRICTION_MU = 0.5


def bench_friction(sizes: list[int], repeat: int, solve_limit: float | None = None) -> list[dict]:
    """Analysis with and without friction in the same run; gravity synthesis with friction.

    The tower and the wall go through FreeCAD (:func:`fixturing.api.analyze_path`),
    frictionless and with ``mu = 0.5`` alternately, the fastest of ``repeat``
    runs each.  The toppling tower is fixtured in gravity mode on the core,
    both ways, each solve limited to ``solve_limit`` seconds when given.
    """
    from fixturing import api

    results = []
    App = freecad() if _freecad_available() else None
    for scene, make in {"tower": lambda n: tower(n), "wall": wall}.items():
        if App is None:
            break
        for n in sizes:
            doc = build_document(make(n), f"BenchF_{scene}_{n}")
            try:
                best: dict = {}
                for _ in range(max(1, repeat)):
                    for mu in (0.0, FRICTION_MU):
                        t0 = time.perf_counter()
                        run = api.analyze_path(doc, friction=mu)
                        total = time.perf_counter() - t0
                        if mu not in best or total < best[mu][1]:
                            best[mu] = (run, total)
            finally:
                App.closeDocument(doc.Name)
            (r0, t0_), (r1, t1_) = best[0.0], best[FRICTION_MU]
            fr = r1.analysis.stability.friction
            row = {"scene": scene, "n": n, "contacts": len(r1.analysis.contacts),
                   "seconds_frictionless": t0_, "seconds_friction": t1_, "ratio": t1_ / max(t0_, 1e-12),
                   "lp_frictionless": r0.analysis.timings.get("lp", 0.0),
                   "lp_friction": r1.analysis.timings.get("lp", 0.0),
                   "columns_frictionless": r0.analysis.stability.wrench.n_columns,
                   "columns_friction": r1.analysis.stability.wrench.n_columns,
                   "verdict_frictionless": r0.analysis.verdict, "verdict_friction": r1.analysis.verdict,
                   "min_mu_to_hold": fr.min_mu_to_hold if fr is not None else None,
                   "lps_friction": [s["lp"] for s in r1.analysis.stability.solves]}
            results.append(row)
            emit(f"  friction analysis {scene:5s} N={n:<5d} mu=0 {t0_:7.3f} s, mu={FRICTION_MU} "
                 f"{t1_:7.3f} s, ratio {row['ratio']:.2f} ({row['verdict_frictionless']} -> "
                 f"{row['verdict_friction']})")
    return results + bench_friction_synthesis(max(sizes), solve_limit)


def bench_friction_synthesis(n: int, solve_limit: float | None = None) -> list[dict]:
    """Gravity-mode synthesis on the toppling tower of ``n`` boxes, frictionless and with
    ``mu = 0.5`` in the same run (core, no FreeCAD); the synthesis-to-frictionless ratio.
    ``solve_limit`` (``--solve-limit``) replaces every solve's size-derived time limit
    (HiGHS' limits are wall-clock seconds: on a shared, loaded machine the derived ones
    can stop an LP that would finish)."""
    from fixturing.core.budget import use_limits
    from fixturing.core.friction import FrictionSettings

    with use_limits(solve_limit):
        return _friction_synthesis_rows(n, solve_limit, FrictionSettings)


def _friction_synthesis_rows(n: int, solve_limit: float | None, FrictionSettings) -> list[dict]:
    results = []
    cand_cache: dict = {}
    blocks = tower(n, topple=True)
    for mu in (0.0, FRICTION_MU):
        asm = build_assembly(blocks)
        asm.friction = FrictionSettings(mu=mu)
        t0 = time.perf_counter()
        try:
            res = run_analysis(asm, Tolerances(), require_fixed=False)
        except SolverError as exc:  # a solve stopped at its time limit: reported, the run goes on
            t_an = time.perf_counter() - t0
            results.append({"mu": mu, "n": n, "scene": "tower-topple (friction synthesis)",
                            "error": str(exc), "analysis_seconds": t_an})
            emit(f"  friction synthesis toppling tower N={n} mu={mu}: analysis failed after {t_an:.1f} s: {exc}")
            continue
        t_an = time.perf_counter() - t0
        between = [c for c in res.contacts if c.b >= 0]
        # The candidate regions do not depend on the parts' friction (the
        # fixels are frictionless here): built once for the same contacts,
        # and the second row says so.
        key = (res.tolerances.gap, tuple((c.a, c.b, len(c.points)) for c in between))
        reused = key in cand_cache
        t0 = time.perf_counter()
        if not reused:
            cand_cache[key] = (build_candidates(asm, between, res.tolerances.gap, RegionSettings()),
                               time.perf_counter() - t0)
        cand, t_cand = cand_cache[key]
        syn, t_verify = run_synthesis(asm, res, between, cand, SynthesisSettings(mode="gravity"))
        row = synthesis_row("tower-topple", n, "gravity", asm, res, cand, t_an, t_cand, syn, t_verify)
        row.update({"mu": mu, "scene": "tower-topple (friction synthesis)", "candidates_reused": reused,
                    "solve_limit": solve_limit})
        # Where the time goes: the fixel LP, the gravity-forces LP, the analysis' LPs.
        lp_s = {}
        for s in row.pop("solves", []):
            lp_s[s["lp"]] = lp_s.get(s["lp"], 0.0) + s["seconds"]
        row["fixel_lp_seconds"] = lp_s.get("gravity")
        row["gravity_forces_seconds"] = lp_s.get("gravity-forces")
        row["analysis_lps"] = {}
        for s in res.stability.solves:
            row["analysis_lps"][s["lp"]] = row["analysis_lps"].get(s["lp"], 0.0) + s["seconds"]
        results.append(row)
        emit(f"  friction synthesis toppling tower N={n} mu={mu}: analysis {t_an:.3f} s, candidates "
             f"{t_cand:.3f} s{' (built for mu = 0, the same regions)' if reused else ''}, synthesis {row['synthesis_seconds']:.3f} s (fixel LP "
             f"{fmt(row['fixel_lp_seconds'])} s, gravity forces {fmt(row['gravity_forces_seconds'])} s, "
             f"verify {t_verify:.3f} s), {row['fixels']} fixels, verified {row['verified']}")
        emit("    analysis LPs: " + ", ".join(f"{k} {v:.2f} s" for k, v in row["analysis_lps"].items()))
    done = {r["mu"]: r for r in results if "synthesis_seconds" in r}
    if 0.0 in done and FRICTION_MU in done:
        ratio = done[FRICTION_MU]["synthesis_seconds"] / max(done[0.0]["synthesis_seconds"], 1e-12)
        done[FRICTION_MU]["synthesis_ratio"] = ratio
        emit(f"  friction synthesis toppling tower N={n}: synthesis with friction / without = {ratio:.2f}")
    return results


def _freecad_available() -> bool:
    try:
        freecad()
    except Exception:  # noqa: BLE001 - reported as a skipped part
        return False
    return True


def print_friction(results: list[dict]) -> None:
    rows = [[r["scene"], r["n"], r["contacts"], r["columns_frictionless"], r["columns_friction"],
             r["seconds_frictionless"], r["seconds_friction"], r["ratio"], r["lp_frictionless"],
             r["lp_friction"], r["verdict_frictionless"], r["verdict_friction"]]
            for r in results if "ratio" in r]
    if rows:
        emit(table(f"Analysis through FreeCAD without and with friction (mu = {FRICTION_MU}, same run)",
                   ["scene", "N", "contacts", "cols mu=0", "cols mu>0", "total s mu=0", "total s mu>0",
                    "ratio", "LPs s mu=0", "LPs s mu>0", "verdict mu=0", "verdict mu>0"], rows))
        emit()
    rows = [[r["mu"], r["n"], r["regions"], r["analysis_seconds"],
             "reused" if r.get("candidates_reused") else r["candidates_seconds"],
             r["synthesis_seconds"], r.get("fixel_lp_seconds"), r["verify_seconds"],
             r.get("synthesis_ratio"), r["fixels"], r["verified"]]
            for r in results if "mu" in r and "error" not in r]
    rows += [[r["mu"], r["n"], None, r["analysis_seconds"], None, None, None, None, None, None,
              "analysis failed"] for r in results if "error" in r]
    if rows:
        emit(table("Gravity-mode synthesis on the toppling tower (core)",
                   ["mu", "N", "regions", "analysis s", "candidates s", "synthesis s", "fixel LP s",
                    "verify s", "ratio", "fixels", "verified"], rows))
        emit()


def _fixel_key(syn) -> list:
    """What a fixture shows, for an exact old/new comparison: each fixel's part, face, point and force."""
    return [(f.part, f.face, np.asarray(f.point, float).tobytes(), f.force) for f in syn.fixels + syn.rejected]


def bench_verify(sizes: list[int], scenes: list[str], repeat: int = 2,
                 modes: tuple[str, ...] = ("gravity",)) -> list[dict]:
    """Verification against the synthesis it verifies, with the sweep's level certificate off and on.

    One process per call, one analysis and candidate set (every face built)
    per scene and size; then the gravity synthesis ``repeat`` times with
    ``stability.LEVEL_SWEEP_FACTORS = ()`` (the sweep certifies nothing:
    the two certificate LPs, as before) and as shipped, alternately; the
    smallest CPU seconds of each are reported.  Every run's verification,
    message and fixels must equal the first run's ("same").  Robust mode
    compares verification's own LPs (the zero-work certificate off and no
    case forces handed over: ``stability._zero_work_certificate`` and
    ``fixel_lp._case_forces`` answer nothing) with the reuse as shipped.
    """
    from fixturing.core import fixel_lp, stability

    makers = {"wall+loose": wall_with_loose, "tower": lambda n: tower(n, topple=True)}
    saved = stability.LEVEL_SWEEP_FACTORS
    saved_cert, saved_cases = stability._zero_work_certificate, fixel_lp._case_forces
    rows = []
    for scene, n, mode in ((sc, n, m) for sc in scenes for n in sizes for m in modes):
        asm, res, between, cand, t_an, t_cand = prepare(makers[scene](n))
        settings = SynthesisSettings(mode=mode)
        best: dict = {}
        first = None
        same = True
        variants = ((("LP certificate", ()), ("sweep certificate", saved)) if mode == "gravity"
                    else (("verification's LPs", None), ("case forces + certificate", saved)))
        try:
            for _ in range(repeat):
                for variant, factors in variants:
                    if mode == "gravity":
                        stability.LEVEL_SWEEP_FACTORS = factors
                    else:
                        own = factors is None
                        stability._zero_work_certificate = (lambda *a, **k: False) if own else saved_cert
                        fixel_lp._case_forces = (lambda *a, **k: None) if own else saved_cases
                    syn, t_verify = run_synthesis(asm, res, between, cand, settings)
                    key = (syn.ok, syn.message, syn.verification, _fixel_key(syn))
                    first = key if first is None else first
                    same = same and key == first
                    cpu_s, cpu_v = CPU["synthesis"], CPU["verify"]
                    if variant not in best or cpu_v < best[variant]["cpu_verify"]:
                        best[variant] = {"scene": scene, "n": n, "mode": mode, "variant": variant,
                                         "cpu_synthesis": cpu_s, "cpu_verify": cpu_v,
                                         "synthesis_seconds": syn.seconds, "verify_seconds": t_verify,
                                         "regions": len(cand.regions), "fixels": len(syn.fixels),
                                         "verified": bool(syn.ok)}
        finally:
            stability.LEVEL_SWEEP_FACTORS = saved
            stability._zero_work_certificate, fixel_lp._case_forces = saved_cert, saved_cases
        for r in best.values():
            r["ratio"] = r["verify_seconds"] / max(r["synthesis_seconds"] - r["verify_seconds"], 1e-12)
            r["cpu_ratio"] = r["cpu_verify"] / max(r["cpu_synthesis"] - r["cpu_verify"], 1e-12)
            r["same"] = same
            rows.append(r)
            emit(f"  verify {scene} N={n} {mode} {r['variant']}: verify/synthesis {r['ratio']:.2f} "
                 f"(CPU {r['cpu_ratio']:.2f}; verify {r['cpu_verify']:.3f} CPU s), same answers {same}")
    return rows


def print_verify(rows: list[dict]) -> None:
    emit(table("Verification / the rest of the synthesis, every face built; gravity: level certificate by "
               "two LPs or by the sweep; robust: verification's own LPs or the checked case forces and "
               "the zero-work certificate (one process; wall s, CPU s; smallest CPU of the runs)",
               ["scene", "N", "mode", "variant", "synthesis s", "verify s", "synthesis CPU", "verify CPU",
                "verify/synthesis", "CPU ratio", "fixels", "verified", "same"],
               [[r["scene"], r["n"], r.get("mode", "gravity"), r["variant"], r["synthesis_seconds"], r["verify_seconds"],
                 r["cpu_synthesis"], r["cpu_verify"], r["ratio"], r["cpu_ratio"], r["fixels"],
                 r["verified"], r["same"]] for r in rows]))
    emit()


def _write_results(out: Path, name: str, env: dict, res) -> None:
    """Write one part's results, with the environment, to ``out/name.json``."""
    (out / f"{name}.json").write_text(json.dumps({"environment": env, "results": res}, indent=1, default=str))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.run", description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=None,
                    help="assembly sizes N (default 10 100 1000; --quick drops 1000)")
    ap.add_argument("--quick", action="store_true", help="sizes 10 100 only; MIP up to N = 20 with a 5 s limit")
    ap.add_argument("--analysis-sizes", type=int, nargs="+", default=None,
                    help="sizes of the analysis benchmark (default: the sizes plus 10000 in a full run)")
    ap.add_argument("--mip-sizes", type=int, nargs="+", default=[2, 5, 10, 20, 50, 60],
                    help="tower sizes of the fewest-fixel benchmark")
    ap.add_argument("--mip-compare", action="store_true",
                    help="run each MIP size without the motion cuts, with them but without the smallest falling groups, and with all")
    ap.add_argument("--solve-limit", type=float, default=None,
                    help="friction synthesis (--only friction or friction-synthesis): seconds per solve instead of the size-derived limits")
    ap.add_argument("--mip-time-limit", type=float, default=None, help="MIP time limit in s (default 30, the CLI's; quick 5)")
    ap.add_argument("--budget", type=float, default=60.0,
                    help="seconds a non-gravity mode at N >= 1000 may take (estimated from the gravity run)")
    ap.add_argument("--repeat", type=int, default=3,
                    help="analysis runs per case, the fastest is reported (default 3)")
    ap.add_argument("--only", choices=["analysis", "analysis-core", "synthesis", "mip", "friction",
                                       "friction-synthesis", "pricing", "verify"],
                    nargs="+", default=None,
                    help="run only these parts (friction-synthesis: the toppling tower part of friction; "
                         "analysis-core: the analysis scenes without FreeCAD, CPU seconds)")
    ap.add_argument("--verify-scenes", nargs="+", choices=["wall+loose", "tower"], default=["wall+loose"],
                    help="scenes of --only verify (default: the wall with loose bricks)")
    ap.add_argument("--verify-modes", nargs="+", choices=["gravity", "robust"], default=["gravity"],
                    help="synthesis modes of --only verify (default gravity)")
    ap.add_argument("--verify-repeat", type=int, default=2,
                    help="runs of each variant in --only verify, the smallest CPU is reported (default 2)")
    ap.add_argument("--synthesis-scenes", nargs="+", choices=sorted(SYNTHESIS_SCENES), default=None,
                    help="synthesis benchmark: only these scenes (default all)")
    ap.add_argument("--synthesis-modes", nargs="+", choices=["gravity", "robust", "immobilise"], default=None,
                    help="synthesis benchmark: only these modes (default all; the ratios need gravity)")
    ap.add_argument("--profile", action="store_true", help="print cProfile listings of the largest cases")
    ap.add_argument("--out", default="out/bench", help="folder for the JSON results (default out/bench)")
    args = ap.parse_args(argv)

    sizes = args.sizes or ([10, 100] if args.quick else [10, 100, 1000])
    sizes = sorted(set(sizes))
    analysis_sizes = sorted(set(args.analysis_sizes or (
        sizes + ([10000] if not args.quick and args.sizes is None else []))))
    mip_sizes = sorted(set(args.mip_sizes if not args.quick else [n for n in args.mip_sizes if n <= 20]))
    mip_limit = args.mip_time_limit if args.mip_time_limit is not None else (5.0 if args.quick else 30.0)
    parts = args.only or ["analysis", "synthesis", "mip", "friction"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    env = environment()
    emit("Fixturing benchmarks: " + ", ".join(f"{k} {v}" for k, v in env.items()))
    emit()
    t_start = time.perf_counter()
    profiles: list[str] = []
    printers = []
    if "analysis" in parts:
        if env["freecad"] is None:
            emit("FreeCAD is not importable: analysis benchmark skipped")
        else:
            emit("Running the analysis benchmark ...")
            res, prof = bench_analysis(analysis_sizes, args.profile, args.repeat)
            profiles += prof
            _write_results(out, "analysis", env, res)
            printers.append(lambda res=res: print_analysis(res))
    if "analysis-core" in parts:
        emit("Running the core analysis benchmark ...")
        res = bench_analysis_core(analysis_sizes)
        _write_results(out, "analysis_core", env, res)
        printers.append(lambda res=res: print_analysis_core(res))
    if "synthesis" in parts:
        emit("Running the synthesis benchmark ...")
        res, prof = bench_synthesis(sizes, args.profile, args.budget, args.synthesis_scenes,
                                    args.synthesis_modes)
        profiles += prof
        _write_results(out, "synthesis", env, res)
        printers.append(lambda res=res: print_synthesis(res))
    if "pricing" in parts:
        emit("Running the face-pricing benchmark ...")
        res = bench_pricing(sizes)
        _write_results(out, "pricing", env, res)
        printers.append(lambda res=res: print_pricing(res))
    if "verify" in parts:
        emit("Running the verification benchmark ...")
        res = bench_verify(sizes, args.verify_scenes, args.verify_repeat, tuple(args.verify_modes))
        _write_results(out, "verify", env, res)
        printers.append(lambda res=res: print_verify(res))
    if "mip" in parts:
        emit("Running the fewest-fixel benchmark ...")
        res = bench_mip(mip_sizes, mip_limit, args.mip_compare)
        _write_results(out, "mip", env, res)
        printers.append(lambda res=res: print_mip(res))
    if "friction" in parts:
        emit("Running the friction benchmark ...")
        res = bench_friction(sizes if args.sizes or args.quick else [1000], args.repeat, args.solve_limit)
        _write_results(out, "friction", env, res)
        printers.append(lambda res=res: print_friction(res))
    elif "friction-synthesis" in parts:
        emit("Running the friction synthesis benchmark ...")
        res = bench_friction_synthesis(max(sizes if args.sizes or args.quick else [1000]), args.solve_limit)
        _write_results(out, "friction_synthesis", env, res)
        printers.append(lambda res=res: print_friction(res))
    emit()
    for p in printers:
        p()
    for text in profiles:
        emit(text)
        emit()
    emit(f"Benchmarks done in {time.perf_counter() - t_start:.1f} s; JSON in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
