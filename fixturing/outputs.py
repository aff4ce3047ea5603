"""Writing a run's outputs (JSON, HTML, CSV, FCStd) without risk to the user's files.

* Every output is staged, checked and renamed into place all together
  (:class:`fixturing.core.atomic.AtomicOutputs`): a full disk, an
  unwritable folder or Ctrl-C leaves every previous file as it was.
* No output may be the input or any document the input links to, compared
  by device and inode (hard links and symbolic links are caught too).
* A saved copy in another folder gets its relative cross-document link
  paths rewritten so that they still resolve.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from .cad.guard import check_targets, protected_files
from .core.atomic import AtomicOutputs
from .core.errors import OutputError

FLAGS = ("json", "report", "csv", "save")


def _check_json(path: Path) -> None:
    json.loads(path.read_text(encoding="utf-8"))


def _check_html(path: Path) -> None:
    if not path.read_text(encoding="utf-8").rstrip().endswith("</html>"):
        raise ValueError("the report was cut short")


def _check_csv(path: Path) -> None:
    rows = list(csv.reader(io.StringIO(path.read_text(encoding="utf-8"))))
    if not rows:
        raise ValueError("the table is empty")


def _check_fcstd(path: Path) -> None:
    from .cad.fcstd import check_fcstd

    check_fcstd(path)


def write_outputs(run, *, json_path=None, report=None, csv_path=None, save=None,
                  extra_pictures=None) -> list[Path]:
    """Write the requested outputs of a run, all or none of them.

    Parameters
    ----------
    run : fixturing.api.Run
    json_path, report, csv_path, save : path, optional
    extra_pictures : list of str, optional
        PNG files added to the HTML report.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    InputError
        An output would replace the input or a document it links to.
    OutputError
        An output cannot be written (the path and the OS error are named);
        no output was changed.
    """
    from .interrupts import check
    from .report.jsonout import write_json

    check()  # a Ctrl-C that FreeCAD swallowed still stops the run before anything is written
    targets = {"json": json_path, "report": report, "csv": csv_path, "save": save}
    check_targets(targets, protected_files(getattr(run, "source_path", ""), getattr(run, "doc", None)))
    from . import api

    with AtomicOutputs() as out:
        if json_path:
            data = api.result_dict(run)
            out.stage(json_path, lambda p: write_json(data, p), _check_json)
        if report:
            from .report.html import write_analysis_html, write_html

            if getattr(run, "kind", "analysis") == "analysis":
                out.stage(report, lambda p: write_analysis_html(p, run.analysis,
                                                                extra_pictures=extra_pictures),
                          _check_html)
            else:
                quality = getattr(run, "quality", None)
                quality = None if quality is None else quality.as_dict(run.analysis.assembly)
                out.stage(report, lambda p: write_html(p, run.analysis, run.synthesis,
                                                       settings=run.settings,
                                                       extra_pictures=extra_pictures,
                                                       quality=quality,
                                                       alternatives=list(getattr(run, "alternatives",
                                                                                 None) or [])),
                          _check_html)
        if csv_path:
            from .report.csvout import write_contacts_csv, write_fixels_csv

            if run.synthesis is not None:
                out.stage(csv_path, lambda p: write_fixels_csv(p, run.synthesis, run.analysis.assembly),
                          _check_csv)
            else:
                out.stage(csv_path, lambda p: write_contacts_csv(p, run.analysis), _check_csv)
        if save:
            from .cad.results import write_copy

            final = Path(save)
            out.stage(final, lambda p: write_copy(run, p, final), _check_fcstd)
        return out.commit()


__all__ = ["write_outputs", "protected_files", "check_targets", "FLAGS", "OutputError"]
