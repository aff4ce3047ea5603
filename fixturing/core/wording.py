"""Short sentences about many parts: freedoms and fall motions grouped.

A verdict on a 1000-brick wall must not list every brick.  Parts that share
a free motion (or a fall motion) are counted together, a few of their names
are shown, and the sentence stops at a character budget; the JSON and the
report's per-part tables keep the full detail.

Example: ``998 parts can slide along Y; 40 parts can also move away along
±X (b0_0, b0_49, ... and 38 more)``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from .model import Assembly

#: Characters of the summary line (about; the last group may overshoot a little).
SUMMARY_BUDGET = 300

#: Longest label shown in a grouped sentence.
LABEL_CHARS = 24

_AXES = "XYZ"
_SIGNED = re.compile(r"^(?P<head>.*along )(?P<sign>[+-])(?P<axis>[XYZ])$")


@dataclass
class PartGroup:
    """Parts that share the same phrases.

    Attributes
    ----------
    parts : list of int
        Part indices, in assembly order.
    phrases : list of str
        E.g. ``["slide along Y", "spin about Z"]`` (verb first, no "can").
    also : bool
        Every one of these parts is already counted in an earlier group.
    """

    parts: list[int]
    phrases: list[str]
    also: bool = False


def short_label(assembly: Assembly, p: int) -> str:
    """The part's label (or name), cut to :data:`LABEL_CHARS`."""
    part = assembly.parts[p]
    text = part.label or part.name
    return text if len(text) <= LABEL_CHARS else text[:LABEL_CHARS - 1] + "\u2026"


def name_list(assembly: Assembly, parts: list[int], shown: int = 2) -> str:
    """``A``, ``A and B``, ``A, B and C``, or ``A, B, ... and 36 more``."""
    names = [short_label(assembly, p) for p in parts[:shown + 1]]
    n = len(parts)
    if n == 1:
        return names[0]
    if n <= shown + 1:
        return ", ".join(names[:-1]) + " and " + names[-1]
    return ", ".join(names[:shown]) + f", ... and {n - shown} more"


def all_fixed_message(parts: list) -> str:
    """The error for an assembly whose every part is fixed, saying by what.

    Parts are grouped by what fixes them (their ``fixed_by``: a Fixed
    property, a grounded joint, A2plus' fixedPosition, ``--fixed``), at
    most :data:`_FIXED_SHOWN` names in all.

    Parameters
    ----------
    parts : list of Part

    Returns
    -------
    str
        E.g. ``every part is fixed, so nothing can move and there is nothing
        to analyse: Floor and Wall by their Fixed property; Box by grounded
        joint GroundedJoint; --movable NAME lets a part move``.
    """
    groups: dict[str, list[str]] = {}
    for p in parts:
        groups.setdefault(p.fixed_by or "", []).append(p.label or p.name)
    phrases = []
    left = _FIXED_SHOWN
    ordered = sorted(groups.items(), key=lambda kv: (not kv[0], -len(kv[1]), kv[0]))
    for k, (why, names) in enumerate(ordered):
        later = len(ordered) - k - 1  # every later group keeps at least one name
        shown = names[:max(left - later, 1)]
        left -= len(shown)
        listed = ", ".join(shown)
        if len(names) > len(shown):
            listed += f" and {len(names) - len(shown)} more"
        phrases.append(f"{listed} ({_by(why)})" if why else listed)
    return ("every part is fixed, so nothing can move and there is nothing to analyse: "
            + "; ".join(phrases) + "; --movable NAME lets a part move")


#: Names listed at most in :func:`all_fixed_message`.
_FIXED_SHOWN = 12


def _by(why: str) -> str:
    if why == "--fixed":
        return "named with --fixed"
    return f"by {why}"


def join_phrases(phrases: list[str]) -> str:
    """``slide along X and Y and spin about Z`` from the single phrases."""
    from .stability import _join

    return _join(list(phrases))[len("can "):]


def group_phrases(per_part: dict[int, list[str]]) -> list[PartGroup]:
    """Group parts by shared phrases, largest groups first.

    A phrase ``... along +X`` held by some parts and ``... along -X`` held by
    others becomes ``... along ±X`` for all of them.  Phrases held by the
    same set of parts are joined into one group.

    Parameters
    ----------
    per_part : dict
        Part index -> its phrases (verb first).

    Returns
    -------
    list of PartGroup
    """
    holders: dict[str, set[int]] = {}
    order: list[str] = []
    for p in sorted(per_part):
        for t in per_part[p]:
            if t not in holders:
                holders[t] = set()
                order.append(t)
            holders[t].add(p)
    # +A and -A of the same motion -> +-A.
    merged: dict[str, set[int]] = {}
    merged_order: list[str] = []
    for t in order:
        m = _SIGNED.match(t)
        key = t
        if m:
            other = m["head"] + ("-" if m["sign"] == "+" else "+") + m["axis"]
            if other in holders:
                key = m["head"] + "\u00b1" + m["axis"]
        if key not in merged:
            merged[key] = set()
            merged_order.append(key)
        merged[key] |= holders[t]
    by_set: dict[frozenset, list[str]] = {}
    for t in merged_order:
        by_set.setdefault(frozenset(merged[t]), []).append(t)
    groups = [PartGroup(sorted(s), phrases) for s, phrases in by_set.items()]
    first = {t: k for k, t in enumerate(merged_order)}
    groups.sort(key=lambda g: (-len(g.parts), first[g.phrases[0]]))
    seen: set[int] = set()
    for g in groups:
        g.also = bool(seen) and set(g.parts) <= seen
        seen |= set(g.parts)
    return groups


def group_sentence(assembly: Assembly, g: PartGroup, verb: str = "can") -> str:
    """One group in words: ``Box can slide along X`` or ``40 parts can also ... (a, b, ... and 38 more)``."""
    what = join_phrases(g.phrases)
    also = "also " if g.also else ""
    if len(g.parts) <= 3:
        return f"{name_list(assembly, g.parts)} {verb} {also}{what}"
    return f"{len(g.parts)} parts {verb} {also}{what} ({name_list(assembly, g.parts)})"


def budget_join(sentences: list[str], budget: int, rest_word: str) -> str:
    """Join sentences with ``; `` until ``budget`` characters; count what is left out."""
    out: list[str] = []
    used = 0
    for k, s in enumerate(sentences):
        tail = len(sentences) - k - 1
        extra = len(s) + (2 if out else 0)
        if out and used + extra > budget:
            left = len(sentences) - k
            out.append(f"{left} more {rest_word} (see the report)")
            break
        out.append(s)
        used += extra
        if tail and used > budget:
            out.append(f"{tail} more {rest_word} (see the report)")
            break
    return "; ".join(out)


def free_groups(assembly: Assembly, free, coupled: list[int] = ()) -> list[PartGroup]:
    """Groups of the zero-work motions of :class:`~fixturing.core.stability.StabilityResult`."""
    per: dict[int, list[str]] = {}
    for f in free:
        per.setdefault(f.part, []).append(f.text)
    groups = group_phrases(per)
    if coupled:
        groups.append(PartGroup(sorted(coupled), ["move together in a coupled zero-work motion"]))
    return groups


def free_sentence(assembly: Assembly, free, coupled: list[int] = (), budget: int = 250) -> str:
    """The zero-work motions in one bounded sentence (no leading ``can``)."""
    groups = free_groups(assembly, free, coupled)
    return budget_join([group_sentence(assembly, g) for g in groups], budget, "groups of free motions")


def fall_phrase(v: np.ndarray, w: np.ndarray, size: float) -> str:
    """A coarse description of one part's fall motion, shared by similar parts.

    The translation is named by the nearest signed world axis, a rotation
    (when its speed at half the part's size is at least a third of the
    translation's) by the nearest axis: ``moving along +X and turning about Y``.
    """
    t = float(np.linalg.norm(v))
    r = float(np.linalg.norm(w)) * 0.5 * max(size, 1e-12)
    words = []
    if t > 1e-9:
        k = int(np.argmax(np.abs(v)))
        words.append("moving along " + ("+" if v[k] > 0 else "-") + _AXES[k])
    if r > max(t, 1e-12) / 3:
        words.append("turning about " + _AXES[int(np.argmax(np.abs(w)))])
    return " and ".join(words) if words else "moving"


def fall_sentence(assembly: Assembly, motion, budget: int = 250) -> str:
    """The parts of a fall-down motion in one bounded sentence.

    Up to three parts are named (``A and B would fall``); more are counted
    and grouped by :func:`fall_phrase`.
    """
    parts = [m.part for m in motion]
    if len(parts) <= 3:
        return f"{name_list(assembly, parts)} would fall"
    per = {m.part: [fall_phrase(m.v, m.w, assembly.parts[m.part].size)] for m in motion}
    head = f"{len(parts)} parts would fall: "
    sentences = []
    for g in group_phrases(per):
        if len(g.parts) <= 3:
            sentences.append(f"{name_list(assembly, g.parts)} {g.phrases[0]}")
        else:
            sentences.append(f"{len(g.parts)} {g.phrases[0]} ({name_list(assembly, g.parts)})")
    return head + budget_join(sentences, budget - len(head), "groups")


__all__ = ["PartGroup", "SUMMARY_BUDGET", "all_fixed_message", "budget_join", "fall_phrase", "fall_sentence",
           "free_groups", "free_sentence", "group_phrases", "group_sentence", "join_phrases",
           "name_list", "short_label"]
