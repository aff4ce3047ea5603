"""Command line: ``python -m fixturing analyze|fixture INPUT ...``.

Human-readable lines go to standard output; machine-readable results only
to the files named by ``--json`` / ``--csv`` (HiGHS may print on stdout).
Exit codes: 0 a verdict (and, for ``fixture``, a verified fixture or none
needed); 2 bad input or an output that cannot be written; 3 no fixture
could be found or verified; 130 interrupted (Ctrl-C), nothing written; 1 an
unexpected error.
"""

from __future__ import annotations

import argparse
import re
import sys
import traceback
from pathlib import Path

from .core.errors import FixturingError, InputError

EXIT_OK = 0
EXIT_ERROR = 1
EXIT_INPUT = 2
EXIT_NO_FIXTURE = 3
EXIT_INTERRUPTED = 130  # Ctrl-C, as shells report SIGINT


class _Parser(argparse.ArgumentParser):
    """Errors in one line plus a hint (never the whole usage); ``-1e300`` is a number."""

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        # argparse takes "-1e300" for an option (its pattern knows no exponents)
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

    def error(self, message):  # noqa: D102 - argparse's hook
        self.exit(EXIT_INPUT, f"error: {message} (see: {self.prog} --help)\n")


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", help="a .FCStd document or a .step/.stp file")
    p.add_argument("--fixed", nargs="+", default=[], metavar="NAME",
                   help="parts that do not move (object Name or Label)")
    p.add_argument("--density", type=float, default=None, metavar="KG_M3",
                   help="density for parts without Mass/Density (default 7850)")
    p.add_argument("--gravity", type=float, nargs=3, default=None, metavar=("X", "Y", "Z"),
                   help="gravity in m/s^2 (default 0 0 -9.80665)")
    p.add_argument("--tolerance", type=float, default=None, metavar="MM",
                   help="contact gap tolerance in mm (0 or omitted: 1e-5 of the model size)")
    p.add_argument("--friction", default=None, metavar="MU",
                   help="coefficient of friction of contacts whose parts have no Friction "
                        "property (default 0: frictionless)")
    p.add_argument("--fixel-friction", default=None, metavar="MU",
                   help="coefficient of friction at the fixel tips (default 0)")
    p.add_argument("--cone-edges", default=None, metavar="K",
                   help="edges of each polyhedral friction cone (default 8)")
    p.add_argument("--solver", choices=["highspy", "scipy"], default=None,
                   help="LP backend (default: highspy if installed)")
    p.add_argument("--json", type=Path, default=None, metavar="OUT.json", help="write results as JSON")
    p.add_argument("--report", type=Path, default=None, metavar="OUT.html", help="write an HTML report")
    p.add_argument("--csv", type=Path, default=None, metavar="OUT.csv",
                   help="write fixels (fixture) or contact forces (analyze) as CSV")
    p.add_argument("--progress", action="store_true",
                   help="print each stage on stderr (the default when stderr is a terminal)")
    p.add_argument("--bond", nargs="+", action="append", default=[], metavar="PART",
                   help="parts that move as one rigid body (their overlap is accepted); repeatable")
    p.add_argument("--exclude", nargs="+", default=[], metavar="PART",
                   help="parts left out of the analysis (names or wildcards, e.g. 'Screw*')")
    p.add_argument("--movable", nargs="+", default=[], metavar="PART",
                   help="parts that move even if the document fixes or grounds them")
    p.add_argument("--no-auto-bond", action="store_true",
                   help="do not bond cylindrical parts in coaxial holes (fasteners) automatically")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="seconds per solve (default: from the problem size; fixture --fewest: 30)")
    p.add_argument("--debug", action="store_true", help="show tracebacks of unexpected errors")


class _LoadAction(argparse.Action):
    """``--load PART FX FY FZ [MX MY MZ]``: appends ``[tokens, at]``."""

    def __call__(self, parser, namespace, values, option_string=None):
        items = list(getattr(namespace, self.dest) or [])
        items.append([list(values), None])
        setattr(namespace, self.dest, items)


class _AtAction(argparse.Action):
    """``--at X Y Z``: the point of the preceding ``--load``."""

    def __call__(self, parser, namespace, values, option_string=None):
        items = getattr(namespace, "load", None) or []
        if not items or items[-1][1] is not None:
            parser.error("--at must follow a --load")
        items[-1][1] = list(values)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m fixturing``."""
    parser = _Parser(
        prog="python -m fixturing",
        description="Stability analysis and fixture synthesis for FreeCAD assemblies.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    a = sub.add_parser("analyze", help="does the assembly stand under gravity?")
    _common(a)
    f = sub.add_parser("fixture", help="find fixels that hold the assembly")
    _common(f)
    f.add_argument("--forbid", nargs="+", default=[], metavar="PART[.FaceN]",
                   help="parts or faces where no fixel may go")
    f.add_argument("--approach", nargs="+", default=[], metavar="SIDE",
                   help="allowed approach sides: below above sides +X -X +Y -Y +Z -Z (default all)")
    f.add_argument("--mode", default=None, help="gravity, robust (default), immobilise or loads")
    f.add_argument("--margin", type=float, default=None, metavar="MM",
                   help="hold each part's weight moved MM across gravity (centre of mass MM inside its supports)")
    f.add_argument("--load", nargs="+", action=_LoadAction, default=[], metavar="ARG",
                   help="PART FX FY FZ [MX MY MZ] (N, N mm) a process load; repeatable; --mode loads holds each")
    f.add_argument("--at", nargs=3, action=_AtAction, metavar=("X", "Y", "Z"),
                   help="point (mm) where the preceding --load acts (default its centre of mass)")
    f.add_argument("--fewest", action="store_true", help="fewest fixels (mixed-integer program)")
    f.add_argument("--compare-modes", action="store_true",
                   help="also synthesise in the other modes and compare their quality in the report")
    f.add_argument("--elements", nargs="+", default=None, metavar="KIND",
                   help="fixture elements synthesis may use: point line plane (default point)")
    f.add_argument("--plane-form", choices=["plate", "pins"], default=None,
                   help="plane elements as support plates (default) or three coplanar pins")
    f.add_argument("--tip-radius", type=float, default=None, metavar="MM", help="fixel tip radius")
    f.add_argument("--clearance", type=float, default=None, metavar="MM",
                   help="free approach length along the face normal")
    f.add_argument("--grid-spacing", type=float, default=None, metavar="MM",
                   help="with --fixel-friction: spacing of the candidate fixel points in each face "
                        "region (default: a quarter of the region's extent)")
    f.add_argument("--disturbance", type=float, default=None, metavar="FRACTION",
                   help="robust mode: disturbance as a fraction of each part's weight (default 0.1)")
    f.add_argument("--save", type=Path, default=None, metavar="OUT.FCStd",
                   help="save a copy of the document with the fixture in it")
    from . import batch

    batch.add_parser(sub, a, f)
    _closure_parser(sub)
    _layouts_parser(sub)
    return parser


def _layouts_parser(sub) -> None:
    g = sub.add_parser("layouts", help="enumerate fixture layouts of one part, ranked by quality")
    g.add_argument("input", help="a .FCStd document or a .step/.stp file")
    g.add_argument("--part", required=True, metavar="NAME", help="the part to fixture")
    g.add_argument("--max-elements", type=int, default=7, metavar="K", help="largest layout (default 7)")
    g.add_argument("--top", type=int, default=10, metavar="N", help="layouts listed (default 10)")
    g.add_argument("--elements", nargs="+", default=["point"], metavar="KIND",
                   help="fixture elements: point, plane (default point)")
    g.add_argument("--friction", type=float, default=0.0, metavar="MU")
    g.add_argument("--fixed", nargs="+", default=[], metavar="NAME")
    g.add_argument("--forbid", nargs="+", default=[], metavar="PART[.FaceN]")
    g.add_argument("--tolerance", type=float, default=None, metavar="MM")
    g.add_argument("--solver", choices=["highspy", "scipy"], default=None)
    g.add_argument("--json", type=Path, default=None, metavar="OUT.json")
    g.add_argument("--report", type=Path, default=None, metavar="OUT.html",
                   help="the ranked layouts as an HTML table")
    g.add_argument("--debug", action="store_true")


def _layouts(args) -> int:
    from .layouts_run import layouts_dict, layouts_path
    from .report.jsonout import write_json

    lr = layouts_path(args.input, part=args.part, max_elements=args.max_elements, top=args.top,
                      elements=args.elements, friction=args.friction, fixed=args.fixed,
                      forbid=args.forbid, tolerance=args.tolerance, backend=args.solver)
    s = lr.search
    print(f"{Path(args.input).name}: {lr.part}: {len(lr.pair_names)} contact pairs, "
          f"{len(s.layouts)} candidate layouts, {s.checked} of {s.tree_size} nodes checked "
          f"({s.seconds:.3g} s)")
    for k, r in enumerate(lr.ranked, 1):
        state = f"epsilon L1 {r.epsilon:.4g}" if r.closed else "not in closure when placed"
        print(f"  {k}. {', '.join(r.names)}: {state}")
    if args.json:
        write_json(layouts_dict(lr), args.json)
    if args.report:
        from .report.quality_html import layouts_page

        args.report.parent.mkdir(parents=True, exist_ok=True)
        tmp = args.report.with_name(f".{args.report.name}.part")
        tmp.write_text(layouts_page(layouts_dict(lr)), encoding="utf-8")
        tmp.replace(args.report)
    return EXIT_OK


def _closure_parser(sub) -> None:
    c = sub.add_parser("closure", help="is each part held against any load (form/force closure)?")
    c.add_argument("input", help="a .FCStd document or a .step/.stp file")
    c.add_argument("--part", nargs="+", default=[], metavar="NAME", help="parts to test (default all movable)")
    c.add_argument("--fixels", type=Path, default=None, metavar="FILE.json",
                   help="fixels from a fixture run's JSON (default: the document's Fixture group)")
    c.add_argument("--fixed", nargs="+", default=[], metavar="NAME", help="parts that do not move")
    c.add_argument("--friction", type=float, default=0.0, metavar="MU",
                   help="coefficient of friction at every contact (default 0: form closure)")
    c.add_argument("--cone-edges", type=int, default=8, metavar="K", help="friction cone edges (default 8)")
    c.add_argument("--density", type=float, default=None, metavar="KG_M3")
    c.add_argument("--gravity", type=float, nargs=3, default=None, metavar=("X", "Y", "Z"))
    c.add_argument("--tolerance", type=float, default=None, metavar="MM")
    c.add_argument("--solver", choices=["highspy", "scipy"], default=None)
    c.add_argument("--json", type=Path, default=None, metavar="OUT.json", help="write results as JSON")
    c.add_argument("--debug", action="store_true", help="show tracebacks of unexpected errors")


def _closure(args) -> int:
    from .closure_run import closure_dict, closure_path
    from .report.jsonout import write_json

    cr = closure_path(args.input, parts=args.part, fixels=args.fixels, fixed=args.fixed,
                      density=args.density, gravity=args.gravity, tolerance=args.tolerance,
                      backend=args.solver, friction=args.friction, cone_edges=args.cone_edges)
    print(f"{Path(args.input).name}: {len(cr.fixels)} fixels from {cr.fixel_source}")
    for line in cr.quality.summary_lines(cr.run.analysis.assembly):
        print(f"  {line}")
    if args.json:
        write_json(closure_dict(cr), args.json)
    return EXIT_OK


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    import faulthandler

    if not faulthandler.is_enabled():
        try:
            faulthandler.enable()  # a crash inside FreeCAD at least says where, instead of nothing
        except (AttributeError, ValueError, OSError):  # no real stderr (captured, GUI)
            pass
    parser = build_parser()
    args = parser.parse_args(argv)
    from .interrupts import watch

    interrupted = watch().seen
    try:
        if args.command == "batch":
            from . import batch

            return batch.main(args)
        _check_outputs(args)
        from . import api

        args.progress_printer = _progress(args)
        if args.command == "analyze":
            return _analyze(api, args)
        if args.command == "closure":
            return _closure(args)
        if args.command == "layouts":
            return _layouts(args)
        return _fixture(api, args)
    except KeyboardInterrupt:
        print("interrupted: no output was written", file=sys.stderr)
        return EXIT_INTERRUPTED
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except FixturingError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except Exception as exc:  # noqa: BLE001 - the CLI never shows a bare traceback
        if interrupted:  # Ctrl-C inside FreeCAD or a solver, reported as another error
            print("interrupted: no output was written", file=sys.stderr)
            return EXIT_INTERRUPTED
        if args.debug:
            traceback.print_exc()
        log = _error_log(exc)
        where = f"details in {log}" if log else "run with --debug for details"
        text = " ".join(str(exc).split())[:300]
        print(f"error: unexpected {type(exc).__name__}: {text} ({where})", file=sys.stderr)
        return EXIT_ERROR


def _error_log(exc: BaseException) -> str:
    """Write the traceback of an unexpected error to a log file; its path, or "" if none could be written."""
    import tempfile

    path = Path(tempfile.gettempdir()) / "fixturing-error.log"
    try:
        path.write_text("".join(traceback.format_exception(type(exc), exc, exc.__traceback__)))
    except OSError:
        return ""
    return str(path)


def _check_outputs(args) -> None:
    """Refuse, before any work, outputs that would replace the input or a
    document it links to (compared by device and inode)."""
    from .cad.guard import check_targets, protected_files
    from .outputs import FLAGS

    check_targets({f: getattr(args, f, None) for f in FLAGS}, protected_files(args.input))


def _progress(args):
    """A stderr progress printer when asked for or when stderr is a terminal, else None."""
    from .core.progress import StreamProgress

    wanted = getattr(args, "progress", False)
    try:
        wanted = wanted or sys.stderr.isatty()
    except (AttributeError, ValueError):
        pass
    return StreamProgress(sys.stderr) if wanted else None


def _options(args) -> dict:
    from .api import PartOptions

    return {
        "fixed": args.fixed, "density": args.density, "gravity": args.gravity,
        "tolerance": args.tolerance, "backend": args.solver,
        "progress": getattr(args, "progress_printer", None),
        "friction": args.friction, "fixel_friction": args.fixel_friction,
        "cone_edges": args.cone_edges, "time_limit": args.time_limit,
        "part_options": PartOptions(bond=args.bond, exclude=args.exclude, movable=args.movable,
                                    auto_bond=not args.no_auto_bond),
    }


def _outputs(api, args, run, **kw) -> None:
    printer = getattr(args, "progress_printer", None)
    if printer is not None and any(kw.values()):
        printer("outputs")
    api.write_outputs(run, **kw)
    if printer is not None:
        printer.finish()


def _analyze(api, args) -> int:
    run = api.analyze_path(args.input, **_options(args))
    res = run.analysis
    print(f"{Path(args.input).name}: {res.summary()}")
    print(f"  {len(res.assembly.parts)} parts, {len(res.contacts)} contacts, gap tolerance {res.tolerances.gap:.3g} mm"
          f"{_friction_words(res)}")
    _motion_lines(res)
    for w in res.warnings:
        print(f"  warning: {w}")
    _outputs(api, args, run, json_path=args.json, report=args.report, csv_path=args.csv)
    return EXIT_OK


def _friction_words(res) -> str:
    fr = res.assembly.friction
    if res.assembly.frictionless:
        return ", frictionless"
    return f", friction {fr.mu:g} (fixels {fr.fixel_mu:g}, {fr.edges}-edge cones)"


def _motion_lines(res) -> None:
    """How each falling part falls, in words."""
    from .core.words import describe_motion

    for m in res.stability.motion[:LISTED]:
        text = describe_motion(res.assembly, m.part, m.v, m.w, res.contacts)
        print(f"  {res.assembly.parts[m.part].label}: {text}")
    _more(len(res.stability.motion), "falling parts")


#: At most this many lines per list on stdout; the JSON, CSV and report keep them all.
LISTED = 12


def _locator_job(f) -> str:
    """For a fixel without load under gravity (friction runs): the load cases it is there for."""
    from .core.prune import case_words

    jobs = getattr(f, "needed_for", None)
    if not jobs:
        return ""
    return "; a locator for " + ", ".join(f"{n} ({case_words(n)})" if case_words(n) != n else n
                                          for n in jobs)


def _more(count: int, what: str, where: str = "the JSON, CSV and report") -> None:
    """The line that stands for the rest of a list cut at :data:`LISTED`."""
    if count > LISTED:
        print(f"  ... and {count - LISTED} more {what} (all of them in {where})")


def _fixture(api, args) -> int:
    opts = _options(args)
    opts.update({
        "forbid": args.forbid, "approach": args.approach, "mode": args.mode,
        "fewest": args.fewest, "tip_radius": args.tip_radius, "clearance": args.clearance,
        "disturbance": args.disturbance, "time_limit": args.time_limit, "quality": True,
        "elements": args.elements, "grid_spacing": args.grid_spacing, "plane_form": args.plane_form,
    })
    if args.margin is not None:
        opts["margin"] = args.margin
    if args.load:
        from .core.loads import parse_load

        opts["loads"] = [parse_load(tokens, at, f"load {k}") for k, (tokens, at) in enumerate(args.load, 1)]
    run = api.fixture_path(args.input, **opts)
    if args.compare_modes and run.synthesis is not None:
        from .alternatives import mode_alternatives

        run.alternatives = mode_alternatives(run)
    from .core.words import describe_face

    res, syn = run.analysis, run.synthesis
    print(f"{Path(args.input).name}: before: {res.summary()}")
    print(f"  gap tolerance {res.tolerances.gap:.3g} mm{_friction_words(res)}")
    _motion_lines(res)
    if syn is None:
        print("  no fixture needed")
    else:
        print(f"  mode {syn.mode}{' (fewest)' if syn.fewest else ''}: {syn.message}")
        for k, f in enumerate(syn.fixels[:LISTED], 1):
            part = res.assembly.parts[f.part]
            words = describe_face(res.assembly, part, f.face)
            print(f"  fixel {k}: {part.label}.{f.face}{f' ({words})' if words else ''} at "
                  f"({f.point[0]:.2f}, {f.point[1]:.2f}, {f.point[2]:.2f}) mm, {f.force:.4g} N"
                  f"{_locator_job(f)}")
        _more(len(syn.fixels), "fixels")
        for k, e in enumerate(getattr(syn, "elements", None) or [], 1):
            part = res.assembly.parts[e.part]
            c = e.centre
            print(f"  element E{k}: {e.kind} ({e.form}) on {part.label}.{e.face}, {len(e.points)} "
                  f"points about ({c[0]:.2f}, {c[1]:.2f}, {c[2]:.2f}) mm, {e.force:.4g} N")
        if syn.rejected:
            print(f"  {len(syn.rejected)} candidate fixel(s) rejected (listed in the JSON as rejected_fixels)")
        if syn.verification is not None and syn.ok:
            print(f"  after: {syn.verification.verdict}")
        if getattr(run, "quality", None) is not None:
            lines = run.quality.summary_lines(res.assembly)
            per_part = len(run.quality.parts)  # one line per part first, then the assembly's
            for line in lines[:min(per_part, LISTED)] + lines[per_part:]:
                print(f"  quality: {line}")
            _more(per_part, "parts' quality lines")
        for name, _q, n, total in run.alternatives:
            print(f"  compare: {name}: {n} fixel(s), {total:.4g} N")
        for line in run.advice:
            print(f"  try: {line}")
    for w in res.warnings[:LISTED]:
        print(f"  warning: {w}")
    _more(len(res.warnings), "warnings", "the JSON")
    _outputs(api, args, run, json_path=args.json, report=args.report, csv_path=args.csv, save=args.save)
    if syn is not None and not syn.ok:
        return EXIT_NO_FIXTURE
    return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
