"""Benchmark of the candidate-region stage (``regions.build_candidates``).

Scenes are core parts (no CAD kernel): a disc of N planar side faces
standing on its edge on a fixed floor (the many-faced part of the issue),
and the toppling tower and the wall with loose bricks of
:mod:`benchmarks.run`.  Each scene's candidates are built with the code of
this checkout and, with ``--baseline REV``, with ``fixturing/core/regions.py``
as it is at git revision ``REV`` (loaded from ``git show``), in the same
run, so that the ratio compares like with like.  The two results are
compared region by region (polygons, origins, half-planes, samples,
excluded faces); ``identical`` means bit for bit.

Run ``python -m benchmarks.candidates --baseline main~1`` (or any revision
before the change).  Only numbers are printed: nothing here asserts on speed.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.run import build_assembly, emit, environment, table, tower, wall_with_loose  # noqa: E402
from fixturing.core import regions  # noqa: E402
from fixturing.core.model import Assembly  # noqa: E402
from fixturing.core.pipeline import run_analysis  # noqa: E402
from fixturing.core.polyhedron import box_part, prism_part  # noqa: E402
from fixturing.core.tolerance import Tolerances  # noqa: E402


def disc(n: int) -> Assembly:
    """A disc (radius 50 mm, 10 mm thick) of ``n`` side faces on its edge on a fixed floor."""
    ang = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    # prism_part's profile is (z, x) for an extrusion along Y.
    part = prism_part("Disc", np.column_stack((50.0 * np.cos(ang) + 50.0, 50.0 * np.sin(ang))),
                      10.0, axis="y")
    floor = box_part("Floor", (400.0, 400.0, 10.0), (-200.0, -200.0, -10.0), fixed=True)
    return Assembly([part, floor])


def baseline_module(rev: str):
    """``fixturing.core.regions`` as it is at git revision ``rev``."""
    text = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:fixturing/core/regions.py"],
                          capture_output=True, text=True, check=True).stdout
    path = Path(tempfile.mkdtemp(prefix="fixturing-bench-")) / "regions_baseline.py"
    path.write_text(text)
    name = "fixturing.core._regions_baseline"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def difference(a, b) -> str:
    """``identical``, or the first way two candidate sets differ."""
    if (len(a.regions), len(a.samples)) != (len(b.regions), len(b.samples)):
        return f"{len(a.regions)}/{len(b.regions)} regions, {len(a.samples)}/{len(b.samples)} samples"
    if a.excluded != b.excluded:
        return "excluded faces differ"
    worst = 0.0
    for r, s in zip(a.regions, b.regions):
        if (r.part, r.face) != (s.part, s.face) or r.polygon.shape != s.polygon.shape:
            return f"region {r.face} / {s.face} differs"
        for x, y in ((r.polygon, s.polygon), (r.origin, s.origin), (r.halfplanes, s.halfplanes)):
            worst = max(worst, float(np.max(np.abs(x - y))))
    for r, s in zip(a.samples, b.samples):
        if (r.part, r.face) != (s.part, s.face):
            return "samples differ"
        worst = max(worst, float(np.max(np.abs(r.point - s.point))))
    return "identical" if worst == 0.0 else f"max difference {worst:.2g} mm"


def _prepared(asm: Assembly):
    res = run_analysis(asm, Tolerances(), require_fixed=False)
    return res, [c for c in res.contacts if c.b >= 0]


def measure(label: str, make, old, max_old: float) -> dict:
    """Seconds of the current and (when given) the baseline candidate stage on one scene."""
    res, between = _prepared(make())
    t0 = time.perf_counter()
    cur = regions.build_candidates(res.assembly, between, res.tolerances.gap, regions.RegionSettings(),
                                   tol=res.tolerances)
    t_new = time.perf_counter() - t0
    row = {"scene": label, "planar faces": sum(len(p.planar_faces) for p in res.assembly.parts),
           "regions": len(cur.regions), "new s": t_new, "old s": None, "ratio": None, "same": "-"}
    if old is not None and max_old > 0:
        res2, between2 = _prepared(make())  # fresh parts: no cache carried over
        t0 = time.perf_counter()
        ref = old.build_candidates(res2.assembly, between2, res2.tolerances.gap, old.RegionSettings(),
                                   tol=res2.tolerances)
        row["old s"] = time.perf_counter() - t0
        row["ratio"] = row["old s"] / max(t_new, 1e-9)
        row["same"] = difference(cur, ref)
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.candidates", description=__doc__.split("\n\n")[0])
    ap.add_argument("--discs", type=int, nargs="+", default=[250, 1000, 2000, 10000],
                    help="side counts of the disc scenes")
    ap.add_argument("--baseline", default=None, help="git revision whose regions.py is timed too")
    ap.add_argument("--boxes", type=int, default=300,
                    help="parts of the toppling tower and of the wall with loose bricks (0: leave them out)")
    ap.add_argument("--baseline-max-faces", type=int, default=2000,
                    help="largest disc the baseline runs on (it is quadratic; default 2000)")
    args = ap.parse_args(argv)
    old = baseline_module(args.baseline) if args.baseline else None
    env = environment()
    emit("Candidate-region benchmark: " + ", ".join(f"{k} {v}" for k, v in env.items()))
    rows = []
    scenes = [(f"disc {n}", (lambda n=n: disc(n)), n <= args.baseline_max_faces) for n in args.discs]
    if args.boxes > 0:
        nb = args.boxes
        scenes += [(f"toppling tower {nb}", lambda: build_assembly(tower(nb, topple=True)), True),
                   (f"wall + loose {nb}", lambda: build_assembly(wall_with_loose(nb)), True)]
    for label, make, with_old in scenes:
        row = measure(label, make, old if with_old else None, 1.0)
        emit(f"  {label}: {row['new s']:.2f} s" + (f", baseline {row['old s']:.2f} s ({row['same']})"
                                                   if row["old s"] is not None else ""))
        rows.append(row)

    def f(v):
        return "-" if v is None else f"{v:.2f}" if isinstance(v, float) else str(v)

    emit()
    emit(table(f"Candidate regions (baseline: {args.baseline or 'none'})",
               ["scene", "planar faces", "regions", "old s", "new s", "ratio", "same"],
               [[f(r[k]) for k in ("scene", "planar faces", "regions", "old s", "new s", "ratio", "same")]
                for r in rows]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
