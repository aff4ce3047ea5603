"""Finding parts by the names users type (``--bond``, ``--exclude``, ``--movable``).

A key matches a part's unique name (its full path, e.g. ``Model.Wheel.Body``),
its selection path (as the GUI picks it through links), its label, its object
name, one component of its path, or the product of a numbered label (``Bracket``
for the STEP solids ``Bracket#1`` and ``Bracket#2``).  A key with
``*``, ``?`` or ``[`` is a wildcard pattern (``fnmatch``) and may match many
parts; a plain key that matches several parts is an error that lists them,
so that ``--fixed Body`` never silently means three parts.
"""

from __future__ import annotations

import fnmatch
from typing import Sequence

from .errors import InputError
from .model import Assembly, Part

_WILDCARD = set("*?[")


def is_pattern(key: str) -> bool:
    """True if ``key`` is a wildcard pattern."""
    return any(ch in _WILDCARD for ch in key)


def _keys(part: Part) -> list[str]:
    comps = [c for c in part.name.split("#")[0].split(".") if c]
    product = _product(part.label)
    return [part.name, part.label, part.object_name, *comps, *([product] if product else [])]


def _product(label: str) -> str:
    """The product a numbered label belongs to: ``Bracket`` for ``Bracket#2``, else ''."""
    base, sep, number = label.rpartition("#")
    return base if sep and base and number.isdigit() else ""


def _listing(assembly: Assembly, idx: Sequence[int], limit: int = 12) -> str:
    shown = ", ".join(assembly.parts[i].display for i in list(idx)[:limit])
    return shown + (f" and {len(idx) - limit} more" if len(idx) > limit else "")


def find_parts(assembly: Assembly, key: str, *, option: str, many: bool = False) -> list[int]:
    """Indices of the parts ``key`` names.

    Parameters
    ----------
    assembly : Assembly
    key : str
        A name, label, path component or wildcard pattern.
    option : str
        The option being resolved (for messages), e.g. ``--bond``.
    many : bool
        Whether a plain key may match several parts.

    Returns
    -------
    list of int

    Raises
    ------
    InputError
        Nothing matches, or a plain key matches several parts.
    """
    parts = assembly.parts
    if is_pattern(key):
        hits = [i for i, p in enumerate(parts) if any(fnmatch.fnmatchcase(k, key) for k in _keys(p) if k)]
    else:
        hits = [i for i, p in enumerate(parts) if p.name == key]
        for level in (lambda p: bool(p.subpath) and p.subpath.rstrip(".") == key,
                      lambda p: p.label == key, lambda p: p.object_name == key,
                      lambda p: key in _keys(p)[3:]):
            if hits:
                break
            hits = [i for i, p in enumerate(parts) if level(p)]
    if not hits:
        names = _listing(assembly, range(len(parts)), 20)
        raise InputError(f"{option} {key}: no part has this name; parts: {names}")
    if len(hits) > 1 and not many and not is_pattern(key):
        every = (f"'{key}#*' for all of them" if all(_product(parts[i].label) == key for i in hits)
                 else "a wildcard pattern for all of them")
        raise InputError(f"{option} {key} matches {len(hits)} parts: {_listing(assembly, hits)}; "
                         f"give the full name (or {every})")
    return hits


def find_all(assembly: Assembly, keys: Sequence[str], *, option: str, many: bool = False) -> list[int]:
    """Union of :func:`find_parts` over ``keys``, in part order."""
    out: set[int] = set()
    for k in keys:
        out.update(find_parts(assembly, str(k), option=option, many=many))
    return sorted(out)


def bond_pairs(assembly: Assembly, keys: Sequence[str]) -> list[tuple[int, int]]:
    """Pairs bonded by ``--bond A B [C ...]``: every part named is joined to the first.

    Returns
    -------
    list of (int, int)
        Sorted index pairs.
    """
    keys = list(keys or ())
    if not keys:
        return []
    if len(keys) < 2:
        raise InputError("--bond needs at least two parts: --bond A B")
    groups = [find_parts(assembly, str(k), option="--bond", many=is_pattern(str(k))) for k in keys]
    members = sorted({i for g in groups for i in g})
    if len(members) < 2:
        raise InputError(f"--bond {' '.join(keys)} names only one part ({_listing(assembly, members)})")
    root = members[0]
    return [(root, j) for j in members[1:]]
