# SPDX-License-Identifier: LGPL-2.1-or-later
"""Analyse / synthesise from the GUI: solve in the background, then record.

1. The solve runs in a worker thread (:func:`runner.run_in_background`),
   reading the document but not changing it.  Cancel or an error ends
   here: the document is unchanged, errors are shown in a message box.
2. The run is handed to :mod:`fixturing.actions` (``prepare``) and the
   same call is made through ``Gui.doCommand``, so the macro recorder sees
   ``fa.fixture(App.getDocument('...'), mode='robust', ...)``; that call
   writes the result in one transaction; the result group then gets its
   view providers (pins coloured by force).
"""

from __future__ import annotations

import threading

from .. import actions, api
from ..core.progress import StageTracker
from . import runner, viewproviders

#: Keyword arguments of :func:`actions.fixture` in the order they are recorded.
FIXTURE_KEYS = ("mode", "tolerance", "tip_radius", "clearance", "forbid", "approach", "fewest",
                "fixed", "density", "disturbance", "time_limit", "backend", "friction",
                "fixel_friction", "cone_edges")
ANALYZE_KEYS = ("fixed", "density", "tolerance", "backend", "friction", "fixel_friction",
                "cone_edges")


def _ordered(options: dict, keys) -> dict:
    return {k: options.get(k) for k in keys if k in options}


def analyze(doc, options: dict | None = None):
    """Analyse ``doc`` with a progress dialog; returns (group, run) or None."""
    options = _ordered(dict(options or {}), ANALYZE_KEYS)
    return _solve(doc, "analyze", options, api.analyze_path,
                  f"Analysing the stability of '{doc.Label}'...", "analysis", "analyse the stability")


def fixture(doc, options: dict | None = None):
    """Synthesise a fixture for ``doc``; returns (group, run) or None."""
    options = _ordered(dict(options or {}), FIXTURE_KEYS)
    if options.get("forbid") is None:
        options["forbid"] = actions.forbidden_faces(doc)
    return _solve(doc, "fixture", options, api.fixture_path,
                  f"Synthesising a fixture for '{doc.Label}'...", "synthesis", "synthesise a fixture")


def _solve(doc, kind: str, options: dict, function, label: str, noun: str, verb: str):
    """Run ``function`` in the background; record its result in one transaction."""
    clean = actions.clean_options(options)
    tracker = StageTracker()  # the same stage words as the command line's --progress
    cancelled = threading.Event()
    try:
        run = runner.run_in_background(lambda: _solved(function(doc, progress=tracker, **clean),
                                                       cancelled),
                                       label=label, stage=tracker.text)
    except runner.Cancelled:
        cancelled.set()  # the worker skips the extras once its solve returns
        runner.status(f"{noun} cancelled; the document was not changed")
        return None
    except Exception as exc:  # noqa: BLE001 - shown in words
        runner.show_error(exc, action=verb, doc=doc)
        return None
    return _record(doc, kind, options, run, "record the fixture" if kind == "fixture" else "record the analysis")


def _solved(run, cancelled=None):
    """The run, with its friction utilisation and quality computed here (the worker thread).

    Nothing more is computed for a run whose dialog was cancelled.
    """
    from ..cad.results import utilisation_of

    if cancelled is not None and cancelled.is_set():
        return run
    utilisation_of(run)
    if cancelled is not None and cancelled.is_set():
        return run
    try:
        api.add_quality(run)
    except Exception:  # noqa: BLE001 - the metrics are extra: the fixture stands without them
        pass
    return run


def _record(doc, kind: str, options: dict, run, action: str):
    func = "analyze" if kind == "analyze" else "fixture"
    actions.prepare(doc, kind, options, run)
    # A synthesis always records its forbidden faces, even none, so that a
    # replayed macro does not pick up faces stored later in the document.
    keep = ("forbid",) if kind == "fixture" else ()
    try:
        runner.doc_call(func, doc, keep=keep, **options)
    except Exception as exc:  # noqa: BLE001 - shown in words
        actions.forget_prepared(doc)
        runner.show_error(exc, action=action, doc=doc)
        return None
    grp = actions.result_group(doc)
    viewproviders.attach(grp)
    return grp, run


def summary(run) -> tuple[str, str]:
    """(verdict before, verdict after) of a run in words."""
    res, syn = run.analysis, run.synthesis
    before = res.summary()
    if syn is None:
        if run.kind == api.ANALYSIS:
            after = ""
        else:
            after = "no fixture needed: the assembly stands as it is"
    else:
        verdict = syn.verification.verdict if syn.verification is not None else "not verified"
        after = f"{verdict}: {syn.message}"
    return before, after
