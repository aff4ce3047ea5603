"""The workbench's headless entry points, shared by the CLI, macros and GUI.

From a ``freecadcmd`` macro::

    import fixturing.api as fx
    run = fx.fixture_document(App.ActiveDocument, mode="robust")
    print(run.synthesis.message)
    fx.write_outputs(run, json_path="fixture.json", report="fixture.html")
"""

from __future__ import annotations

import dataclasses

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from .core import validate
from .core.errors import InputError
from .core.pipeline import (
    AnalysisOptions,
    AnalysisResult,
    FixtureOptions,
    run_analysis,
    run_fixture,
)
from .core.progress import notify
from .core.regions import RegionSettings
from .core.synthesis import SynthesisResult, SynthesisSettings
from .core.tolerance import Tolerances
from .report.jsonout import analysis_dict, fixture_dict

#: Values of :attr:`Run.kind`.
ANALYSIS = "analysis"
FIXTURE = "fixture"


@dataclass
class Run:
    """One analysis (and possibly fixture) of a document or file.

    Attributes
    ----------
    analysis : AnalysisResult
    synthesis : SynthesisResult or None
        None for ``analyze``, or when the assembly needed no fixture.
    records : list
        The document's solids (:class:`fixturing.cad.tree.SolidRecord`),
        in the order of ``analysis.assembly.parts``.
    doc : App.Document or None
        The document when the run was given an open one; None for files
        (their document is closed after reading).
    settings : dict
        The options used, as reports show them.
    source_path : str
        The input file ("" for an open document).
    kind : str
        ``analysis`` (:func:`analyze_path`) or ``fixture``
        (:func:`fixture_path`, also when no fixture was needed).
    fixture_options : FixtureOptions or None
        The typed options of a fixture run.
    quality : FixtureQuality or None
        Closure, epsilons and margins of a verified fixture
        (:mod:`fixturing.core.fixture_quality`).
    advice : list of str
        When no fixture was found: what decided it and what to try, with values.
    """

    analysis: AnalysisResult
    synthesis: SynthesisResult | None = None
    records: list = field(default_factory=list)
    doc: Any = None
    settings: dict = field(default_factory=dict)
    source_path: str = ""
    kind: str = ANALYSIS
    fixture_options: FixtureOptions | None = None
    advice: list = field(default_factory=list)

    @property
    def tip_radius(self) -> float:
        """The fixel tip radius (mm) of a fixture run, 0 for an analysis."""
        if self.fixture_options is None:
            return 0.0
        return float(self.fixture_options.regions.tip_radius)

    @property
    def mode(self) -> str:
        """The synthesis mode of a fixture run, ``analysis`` for an analysis."""
        if self.fixture_options is None:
            return ANALYSIS
        return self.fixture_options.synthesis.mode
    quality: Any = None
    #: Other layouts for the report's quality table: (name, quality dict,
    #: fixel count, total force), e.g. from :mod:`fixturing.alternatives`.
    alternatives: list = field(default_factory=list)


def _prefs():
    from .cad import preferences

    return preferences.load()


def _read(source, fixed, density, gravity):
    """Assembly, solid records, open document (or None), source name, seconds and read warnings.

    A document opened here from a path is closed again before returning:
    the solids are copies, and the records remember each object's Name so
    that results can be written into a fresh copy later.
    """
    from .cad import import_freecad

    import_freecad()
    from .cad.reader import ReadOptions, read

    options = ReadOptions(fixed_names=tuple(fixed or ()), density=density,
                          gravity=tuple(gravity) if gravity is not None else (0.0, 0.0, -9.80665))
    t0 = time.perf_counter()
    reading = read(source, options)
    seconds = time.perf_counter() - t0
    notes = list(reading.warnings)
    if isinstance(source, (str, os.PathLike)):
        return reading.assembly, reading.records, None, os.fspath(source), seconds, notes
    name = getattr(source, "FileName", "") or getattr(source, "Name", "")
    return reading.assembly, reading.records, source, name, seconds, notes


@dataclass
class _Loaded:
    """A source read for a run, with what the pipeline needs besides the assembly."""

    assembly: Any
    records: list
    doc: Any
    name: str
    read_seconds: float
    oracle: Any
    tolerances: Tolerances
    bonds: tuple = ()
    auto_bond: bool = True
    notes: list = field(default_factory=list)


def _open_source(source):
    """Refuse a closed document before any work (its attributes are gone)."""
    if isinstance(source, (str, os.PathLike)):
        return
    try:
        source.Name
    except ReferenceError as exc:
        raise InputError("the document was closed; open it again and rerun") from exc
    except AttributeError as exc:
        raise InputError(f"source must be a file name or an open FreeCAD document, "
                         f"got {type(source).__name__}") from exc


def _check_file(source) -> None:
    """An unreadable or damaged ``.FCStd``, or one whose linked documents are
    missing, gets its own message before FreeCAD sees it."""
    if not isinstance(source, (str, os.PathLike)):
        return
    path = os.fspath(source)
    if not os.path.isfile(path):
        return  # the reader names folders and missing files
    if not path.lower().endswith(".fcstd"):
        try:
            open(path, "rb").close()
        except OSError as exc:
            raise InputError(f"cannot read {path}: {exc.strerror or exc}") from exc
        return
    from .cad.fcstd import diagnose, missing_links

    why = diagnose(path)
    if why is not None:
        raise InputError(f"cannot read {path}: {why}")
    missing = missing_links(path)
    if missing:
        doc, obj, target, file = missing[0]
        where = "" if os.path.samefile(doc, path) else f" (in {doc})"
        more = f"; {len(missing) - 1} more missing link(s)" if len(missing) > 1 else ""
        raise InputError(f"{obj}{where} links to {target} in {file}, which is not found at "
                         f"{os.path.normpath(os.path.join(os.path.dirname(doc), file))}{more}")


def friction_settings(friction=None, fixel_friction=None, cone_edges=None, prefs=None):
    """The friction settings of a run from the options (or the preferences' defaults).

    Raises
    ------
    InputError
        A coefficient that is negative, NaN or not a number; a cone with
        fewer than 3 or more than 64 edges.
    """
    from .core.friction import FrictionSettings, coefficient

    prefs = prefs or {}
    mu = prefs.get("friction", 0.0) if friction is None else friction
    fmu = prefs.get("fixel_friction", 0.0) if fixel_friction is None else fixel_friction
    k = prefs.get("cone_edges", 8) if cone_edges is None else cone_edges
    mu = coefficient(mu, "--friction")
    fmu = coefficient(fmu, "--fixel-friction")
    try:
        edges = None if isinstance(k, bool) else float(str(k).strip())
        edges = int(edges) if edges == int(edges) else None
    except (ValueError, OverflowError):
        edges = None
    if edges is None or edges < 3 or edges > 64:
        raise InputError(f"--cone-edges must be a whole number from 3 to 64, got {k!r}")
    return FrictionSettings(mu=mu, fixel_mu=fmu, edges=edges)


@dataclass
class PartOptions:
    """What the user said about parts beyond ``--fixed``.

    Attributes
    ----------
    bond : list of list of str
        Groups of parts that move as one rigid body (``--bond A B``).
    exclude : list of str
        Parts left out of the analysis (names or wildcard patterns).
    movable : list of str
        Parts that move even if the document fixes or grounds them.
    auto_bond : bool
        Bond fasteners in coaxial holes automatically.
    """

    bond: list = field(default_factory=list)
    exclude: list = field(default_factory=list)
    movable: list = field(default_factory=list)
    auto_bond: bool = True


def _apply_part_options(assembly, records, opts: PartOptions, fixed=()):
    """Fix ``--fixed`` parts, exclude parts, free ``--movable`` ones.

    Returns the assembly, the records and the bonded pairs.  Every name may
    be a part's full name, its label, its object name or a wildcard; a plain
    name that matches several parts is an error listing them.
    """
    from .core.model import Assembly
    from .core.names import bond_pairs, find_all

    for k in find_all(assembly, [str(n) for n in fixed or ()], option="--fixed"):
        part = assembly.parts[k]
        part.fixed_by = (part.fixed_by if part.fixed else "") or "--fixed"
        part.fixed = True
    if opts.exclude:
        drop = set(find_all(assembly, opts.exclude, option="--exclude", many=True))
        if len(drop) == len(assembly.parts):
            raise InputError("--exclude leaves no part to analyse")
        keep = [k for k in range(len(assembly.parts)) if k not in drop]
        assembly = Assembly([assembly.parts[k] for k in keep], gravity=assembly.gravity)
        records = [records[k] for k in keep] if len(records) == len(keep) + len(drop) else records
    for k in find_all(assembly, opts.movable, option="--movable"):
        part = assembly.parts[k]
        if not (part.mass > 0):
            raise InputError(f"--movable {part.label}: its mass is unknown (give it a Mass or Density)")
        part.fixed = False
        part.fixed_by = ""
    pairs: list[tuple[int, int]] = []
    for group in opts.bond or ():
        pairs.extend(bond_pairs(assembly, group))
    return assembly, records, pairs


def _limits(time_limit):
    """The time limits of a run: ``--time-limit`` per solve, ten times it for the exact checks."""
    from .core.budget import use_limits

    if time_limit is not None and not (time_limit > 0):
        raise InputError(f"--time-limit must be a positive number of seconds, got {time_limit}")
    return use_limits(time_limit, exact=time_limit * 10 if time_limit else None)


def _finish_warnings(res, loaded: "_Loaded", opts: PartOptions) -> None:
    extra = list(loaded.notes)
    if opts.exclude:
        extra.append("left out (--exclude): " + ", ".join(opts.exclude))
    res.warnings[:0] = extra


def _load(source, fixed, density, gravity, tolerance,
          part_options: PartOptions | None = None, progress=None, friction=None) -> _Loaded:
    _open_source(source)
    fixed = validate.names("fixed", fixed)
    gravity = validate.gravity(gravity)
    prefs = _prefs()
    density = prefs["density"] if density is None else density
    density = validate.number("density", density, unit="kg/m^3", positive=True)
    tol_mm = prefs["tolerance"] if tolerance is None else tolerance
    tol_mm = validate.optional_number("tolerance", tol_mm, unit="mm", minimum=0.0)
    _check_file(source)
    notify(progress, "read_and_face_data")
    assembly, records, doc, name, t_read, notes = _read(source, (), density, gravity)
    opts = part_options or PartOptions()
    assembly, records, bonds = _apply_part_options(assembly, records, opts, fixed)
    if friction is not None:
        assembly.friction = friction
    from .cad.oracle import SolidOracle

    return _Loaded(assembly=assembly, records=records, doc=doc, name=name, read_seconds=t_read,
                   oracle=SolidOracle([r.solid for r in records]),
                   tolerances=Tolerances(gap=tol_mm or 0.0), bonds=tuple(bonds),
                   auto_bond=opts.auto_bond, notes=notes)


def _source_path(source) -> str:
    return os.fspath(source) if isinstance(source, (str, os.PathLike)) else ""


def analyze_path(source, *, fixed: Sequence[str] = (), density: float | None = None,
                 gravity=None, tolerance: float | None = None, backend: str | None = None,
                 progress=None, friction: float | None = None,
                 fixel_friction: float | None = None, cone_edges: int | None = None,
                 time_limit: float | None = None, part_options: PartOptions | None = None) -> Run:
    """Stability analysis of a ``.FCStd``/STEP file or an open document.

    Parameters
    ----------
    source : str, path or App.Document
    fixed : sequence of str
        Extra fixed parts (Name or Label).
    density : float, optional
        kg/m^3 for parts without Mass/Density (default from preferences).
    gravity : (3,) floats, optional
    tolerance : float, optional
        Gap tolerance in mm (default: size-relative).
    backend : str, optional
        ``highspy`` or ``scipy``.
    progress : callable, optional
        ``progress(stage, detail)`` at the start of each stage
        (:mod:`fixturing.core.progress`).
    friction : float, optional
        Coefficient of friction of contacts whose parts have no ``Friction``
        property (default from preferences, else 0: frictionless).
    fixel_friction : float, optional
        Coefficient at the fixel tips (default 0).
    cone_edges : int, optional
        Edges of each polyhedral friction cone (default 8).
    time_limit : float, optional
        Seconds per solve (default derived from each problem's size).
    part_options : PartOptions, optional
        ``--bond``, ``--exclude``, ``--movable``.

    Returns
    -------
    Run
    """
    _open_source(source)
    fixed = validate.names("fixed", fixed)
    backend = validate.backend(backend)
    fr = friction_settings(friction, fixel_friction, cone_edges, _prefs())
    opts = part_options or PartOptions()
    with _limits(time_limit):
        loaded = _load(source, fixed, density, gravity, tolerance, opts, progress, fr)
        res = run_analysis(loaded.assembly, oracle=loaded.oracle, progress=progress,
                           options=AnalysisOptions(tolerances=loaded.tolerances, backend=backend,
                                                   source=loaded.name, bonds=loaded.bonds,
                                                   auto_bond=loaded.auto_bond))
    _finish_warnings(res, loaded, opts)
    res.timings = {"read_and_face_data": loaded.read_seconds, **res.timings}
    settings = {"fixed": list(fixed), "density": density, "tolerance": tolerance}
    return Run(analysis=res, records=loaded.records, doc=loaded.doc, settings=settings,
               source_path=_source_path(source), kind=ANALYSIS)


analyze_document = analyze_path


def fixture_path(source, *, fixed: Sequence[str] = (), density: float | None = None, gravity=None,
                 tolerance: float | None = None, backend: str | None = None,
                 forbid: Sequence[str] = (), approach: Sequence[str] = (), mode: str | None = None,
                 fewest: bool = False, tip_radius: float | None = None,
                 clearance: float | None = None, disturbance: float | None = None,
                 time_limit: float | None = None, progress=None, margin: float | None = None,
                 loads: Sequence = (), quality: bool = False,
                 friction: float | None = None, fixel_friction: float | None = None,
                 cone_edges: int | None = None, part_options: PartOptions | None = None,
                 elements: Sequence[str] | None = None, grid_spacing: float | None = None,
                 plane_form: str | None = None) -> Run:
    """Analyse, and when the assembly does not stand, synthesise a fixture.

    Parameters
    ----------
    source, fixed, density, gravity, tolerance, backend, friction, fixel_friction, cone_edges
        As for :func:`analyze_path`.
    forbid : sequence of str
        ``Part`` or ``Part.FaceN`` entries where no fixel may go.
    approach : sequence of str
        Allowed approach sides (default all).
    mode : str, optional
        ``gravity``, ``robust`` or ``immobilise`` (default from preferences).
    fewest : bool
        Fewest fixels (MIP).
    tip_radius, clearance : float, optional
        mm.
    disturbance : float, optional
        Robust mode disturbance fraction.
    time_limit : float, optional
        Seconds per solve, the MIP's included (default: the MIP's from the
        preferences, every other solve's derived from its size); with
        ``fewest`` also the whole run's deadline.
    part_options : PartOptions, optional
        ``--bond``, ``--exclude``, ``--movable``.
    progress : callable, optional
        As for :func:`analyze_path`.
    margin : float, optional
        mm: hold every part's weight moved this far across gravity
        (:mod:`fixturing.core.loads`).
    loads : sequence of Load
        Process loads; ``mode="loads"`` holds gravity plus each of them.
    quality : bool
        Also compute the verified fixture's closure, epsilons and margins
        (``Run.quality``; the command line asks for them).
    elements : sequence of str, optional
        Fixture element kinds: ``point``, ``line``, ``plane`` (default
        point fixels only; :mod:`fixturing.core.elements`).
    plane_form : str, optional
        Plane elements as support ``plate`` (default) or three coplanar ``pins``.
    grid_spacing : float, optional
        mm between the candidate fixel points of a region when the fixels
        have friction (default, or 0: a quarter of the region's extent).

    Returns
    -------
    Run
        ``synthesis`` is None when the assembly already stands and the mode
        is ``gravity``.
    """
    _open_source(source)
    fixed = validate.names("fixed", fixed)
    forbid = validate.names("forbid", forbid)
    approach = validate.names("approach", approach)
    backend = validate.backend(backend)
    prefs = _prefs()
    mode = mode or prefs["mode"]
    if not isinstance(mode, str):
        raise InputError(f"mode must be a mode name (gravity, robust, ...), got {mode!r}")
    disturbance = validate.number("disturbance", prefs["disturbance"] if disturbance is None
                                  else disturbance, minimum=0.0)
    given = time_limit is not None
    time_limit = validate.number("time_limit", prefs["time_limit"] if time_limit is None
                                 else time_limit, unit="s", positive=True)
    # Without --time-limit each solve's limit is derived from its size (as for
    # analyze); the preference's default is the MIP's and --fewest's run limit.
    per_solve = time_limit if given or fewest else None
    grid_spacing = validate.number("grid_spacing", 0.0 if grid_spacing is None else grid_spacing,
                                   unit="mm", minimum=0.0)
    if mode == "loads" and not loads and not _may_hold_loads(source):
        raise InputError("--mode loads needs at least one --load PART FX FY FZ")
    settings = SynthesisSettings(
        mode=mode, fewest=bool(fewest),
        disturbance=prefs["disturbance"] if disturbance is None else disturbance,
        time_limit=prefs["time_limit"] if time_limit is None else time_limit,
        margin=float(margin or 0.0), loads=tuple(loads),
        elements=tuple(elements) if elements else ("point",), grid_spacing=float(grid_spacing),
        plane_form=plane_form or "plate",
    )
    tip = validate.number("tip_radius", prefs["tip_radius"] if tip_radius is None else tip_radius,
                          unit="mm", minimum=0.0)
    clr = validate.number("clearance", prefs["clearance"] if clearance is None else clearance,
                          unit="mm", minimum=0.0)
    fr = friction_settings(friction, fixel_friction, cone_edges, prefs)
    popts = part_options or PartOptions()
    from .core.budget import run_deadline

    # --fewest: the time limit is the whole run's (reading, analysis,
    # candidates, LPs and MIP), not each solve's alone; the answer's
    # verification then runs to its end (synthesis._finish).
    with _limits(per_solve), run_deadline(time_limit if fewest else None):
        loaded = _load(source, fixed, density, gravity, tolerance, popts, progress, fr)
        doc_loads = document_loads(source, loaded.assembly, loaded.doc)
        if doc_loads:
            loads = tuple(loads) + tuple(doc_loads)
            settings = dataclasses.replace(settings, loads=tuple(loads))
        if mode == "loads" and not loads:
            raise InputError("--mode loads needs at least one --load PART FX FY FZ, or a load "
                             "object in the document's Loads group")
        options = FixtureOptions(
            synthesis=settings,
            regions=RegionSettings(forbid=list(forbid), approach=list(approach), tip_radius=tip,
                                   clearance=clr),
            tolerances=loaded.tolerances, backend=backend, source=loaded.name,
            bonds=loaded.bonds, auto_bond=loaded.auto_bond,
        )
        out = run_fixture(loaded.assembly, options, oracle=loaded.oracle, progress=progress)
        # Inside the deadline: with --fewest the quality figures share the run's time limit.
        fixture_q = None
        if quality and out.synthesis is not None:
            fixture_q = _fixture_quality(out.analysis, [c for c in out.analysis.contacts if c.b >= 0],
                                         out.synthesis, backend, settings.loads)
    res = out.analysis
    _finish_warnings(res, loaded, popts)
    res.timings = {"read_and_face_data": loaded.read_seconds, **res.timings}
    opts = {"mode": mode, "fewest": bool(fewest), "forbid": list(forbid),
            "approach": list(approach) or "all sides",
            "tip_radius_mm": tip, "clearance_mm": clr or "auto",
            "disturbance": settings.disturbance, "fixed": list(fixed)}
    if margin:
        opts["margin_mm"] = float(margin)
    if grid_spacing:
        opts["grid_spacing_mm"] = float(grid_spacing)
    if tuple(settings.elements) != ("point",):
        opts["elements"] = list(settings.elements)
        if "plane" in settings.elements:
            opts["plane_form"] = settings.plane_form
    if loads:
        opts["loads"] = [{"part": ld.part, "force_N": list(ld.force), "moment_Nmm": list(ld.moment),
                          "at_mm": None if ld.at is None else list(ld.at), "name": ld.label}
                         for ld in loads]
    run = Run(analysis=res, synthesis=out.synthesis, records=loaded.records, doc=loaded.doc,
              settings=opts, source_path=_source_path(source), kind=FIXTURE,
              fixture_options=options, advice=list(out.advice))
    run.quality = fixture_q
    return run


def add_quality(run: Run) -> Run:
    """Compute ``run.quality`` of a fixture run (closure, epsilons, margins) if it is missing.

    The GUI asks for it after the synthesis (in its worker thread); the
    command line passes ``quality=True`` instead.

    Returns
    -------
    Run
        The same run.
    """
    syn = run.synthesis
    if run.quality is not None or syn is None or run.fixture_options is None:
        return run
    res = run.analysis
    between = [c for c in res.contacts if c.b >= 0]
    opts = run.fixture_options
    run.quality = _fixture_quality(res, between, syn, opts.backend, opts.synthesis.loads)
    return run


def _may_hold_loads(source) -> bool:
    """True when ``source`` may hold load objects (an open document or an FCStd file)."""
    if not isinstance(source, (str, os.PathLike)):
        return True
    return os.fspath(source).lower().endswith(".fcstd")


def document_loads(source, assembly, doc=None) -> list:
    """Process loads stored in the document's ``Loads`` group (:mod:`fixturing.cad.loadobjects`).

    Parameters
    ----------
    source : path or App.Document
    assembly : Assembly
        The parts the loads are resolved against.
    doc : App.Document, optional
        The open document, when the run has one.

    Returns
    -------
    list of Load
        Empty for STEP files and documents without load objects.
    """
    if doc is None and isinstance(source, (str, os.PathLike)):
        from .cad.proxies import saved_proxy_classes

        path = os.fspath(source)
        if not path.lower().endswith(".fcstd"):
            return []
        if "fixturing.cad.loadobjects.LoadProxy" not in saved_proxy_classes(path).values():
            return []
    from .cad.loadobjects import loads_from_source

    return loads_from_source(doc if doc is not None else source, assembly)


def _fixture_quality(res, between, syn, backend, loads=()):
    """Closure, epsilon and margins of a verified fixture (None for large assemblies).

    With process loads the expected-force metric (largest fixel or contact
    force needed for each load, on top of nothing else) is added per part.
    Friction: each contact's coefficient (parts' pair, fixels' own) and the
    run's cone edges, as in the analysis.
    """
    from .core.fixture_quality import QUALITY_MAX_PARTS, fixture_quality

    if not syn.ok or len(res.assembly.movable) > QUALITY_MAX_PARTS:
        return None
    t0 = time.perf_counter()
    per_part: dict = {}
    for k, ld in enumerate(loads, 1):
        per_part.setdefault(res.assembly.index(ld.part), []).append(
            (ld.name or f"load {k}", ld.force, ld.moment, ld.at))
    from .core.friction import contact_coefficients

    elem = [c for e in getattr(syn, "elements", None) or [] for c in e.contacts()]
    contacts = between + [f.contact() for f in syn.fixels] + elem
    fr = res.assembly.friction
    q = fixture_quality(res.assembly, contacts, detail=False, loads=per_part or None, backend=backend,
                        mu=contact_coefficients(res.assembly.parts, contacts, fr), edges=fr.edges,
                        tol=res.tolerances)
    res.timings["quality"] = time.perf_counter() - t0
    if q is None:
        res.warnings.append("time limit: the fixture's quality figures (closure, epsilons, "
                            "margins) were not computed")
    return q


fixture_document = fixture_path


def result_dict(run: Run) -> dict:
    """The JSON dictionary of a run (analysis or fixture)."""
    if run.kind == ANALYSIS:
        return analysis_dict(run.analysis)
    data = fixture_dict(run.analysis, run.synthesis, run.settings)
    if run.quality is not None:
        data["quality"] = run.quality.as_dict(run.analysis.assembly)
    if run.advice:
        data["advice"] = list(run.advice)
    return data


def write_outputs(run: Run, *, json_path=None, report=None, csv_path=None, save=None,
                  extra_pictures=None) -> list[Path]:
    """Write the requested JSON, HTML, CSV and FCStd outputs of a run.

    All or none: each file is staged, checked and renamed into place, so a
    failure (full disk, unwritable folder, Ctrl-C) keeps every previous
    file; no output may be the input or a document it links to.  See
    :func:`fixturing.outputs.write_outputs`.  ``extra_pictures`` (PNG
    paths) are added to the HTML report's pictures.

    Returns
    -------
    list of Path
        The files written.
    """
    from .outputs import write_outputs as _write

    return _write(run, json_path=json_path, report=report, csv_path=csv_path, save=save,
                  extra_pictures=extra_pictures)
