"""Benchmark of curved-face sample thinning (``RegionSettings.max_samples``) on a real part.

Reads one document (a STEP part such as NIST CTC-02, see
``benchmarks/real_documents.md`` for where to get them), analyses it, and
then, in the same run, builds the candidates and synthesises a fixture
twice: with every curved-face sample (``max_samples=0``, the code before
the bound) and with the default bound.  It prints the seconds of each
stage, the sample counts, the ratio of the synthesis times and whether
each fixture verified.  Only numbers are printed: nothing asserts on speed.

Run ``python -m benchmarks.curved_samples PATH [--mode robust]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.run import emit, environment  # noqa: E402
from fixturing import api  # noqa: E402
from fixturing.core.pipeline import run_analysis  # noqa: E402
from fixturing.core.regions import MAX_CURVED_SAMPLES, RegionSettings, build_candidates  # noqa: E402
from fixturing.core.synthesis import SynthesisSettings, synthesize  # noqa: E402


def run(path: str, mode: str) -> None:
    """Time both candidate sets and syntheses on the document at ``path``."""
    emit("Curved-face samples: " + ", ".join(f"{k} {v}" for k, v in environment().items()))
    t = time.perf_counter()
    ld = api._load(path, (), None, None, None)
    res = run_analysis(ld.assembly, ld.tolerances, oracle=ld.oracle, require_fixed=False)
    emit(f"  {Path(path).name}: read and analysed in {time.perf_counter() - t:.1f} s ({res.verdict})")
    between = [c for c in res.contacts if c.b >= 0]
    times = {}
    for label, bound in (("every sample", 0), (f"at most {MAX_CURVED_SAMPLES}", MAX_CURVED_SAMPLES)):
        t = time.perf_counter()
        cand = build_candidates(res.assembly, between, res.tolerances.gap,
                                RegionSettings(max_samples=bound), tol=res.tolerances)
        t_cand = time.perf_counter() - t
        t = time.perf_counter()
        syn = synthesize(res.assembly, between, cand, res.tolerances, SynthesisSettings(mode=mode))
        t_syn = time.perf_counter() - t
        times[label] = t_syn
        lps = [s for s in syn.solves if s.get("lp") != "gravity-forces"]
        limited = sum(1 for s in lps if s.get("status") not in ("optimal",))
        emit(f"  {label:>16}: {len(cand.regions)} regions, {len(cand.samples)} samples; "
             f"candidates {t_cand:.1f} s, synthesis ({mode}) {t_syn:.1f} s, "
             f"{len(lps)} fixel LPs ({limited} not optimal), "
             f"{'verified' if syn.ok else 'NOT verified'}, {len(syn.fixels)} fixels, "
             f"{syn.total_force:.1f} N in all")
    a, b = times.values()
    emit(f"  synthesis time, every sample / bounded: {a / max(b, 1e-9):.2f}")


def main(argv: list[str] | None = None) -> None:
    """Command line: ``python -m benchmarks.curved_samples PATH [--mode MODE]``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("path", help="a STEP or FreeCAD document with many curved faces")
    ap.add_argument("--mode", default="robust", help="synthesis mode (default robust)")
    args = ap.parse_args(argv)
    run(args.path, args.mode)


if __name__ == "__main__":
    main()
