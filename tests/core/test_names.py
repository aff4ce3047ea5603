"""Part names as users type them: labels, full paths, GUI selection paths, wildcards, ambiguity."""

from __future__ import annotations

import pytest

from fixturing.core.errors import InputError
from fixturing.core.model import Assembly
from fixturing.core.names import bond_pairs, find_all, find_parts
from fixturing.core.polyhedron import box_part
from fixturing.core.regions import parse_forbidden


def _asm4_like():
    """Three Assembly4-style parts: each a 'Body' shown through a link named after the part."""
    parts = []
    for k, link in enumerate(("Support", "Wheel", "Triangle")):
        p = box_part(f"Model.{link}.Body", (10, 10, 10), (20 * k, 0, 0), fixed=(k == 0))
        p.label, p.object_name, p.subpath = link, "Body", f"Model.{link}.Body."
        parts.append(p)
    return Assembly(parts)


def test_label_full_name_and_selection_path_find_one_part():
    asm = _asm4_like()
    assert find_parts(asm, "Wheel", option="--fixed") == [1]
    assert find_parts(asm, "Model.Wheel.Body", option="--fixed") == [1]


def test_a_name_shared_by_several_parts_is_an_error_listing_them():
    asm = _asm4_like()
    with pytest.raises(InputError, match=r"--fixed Body matches 3 parts: Support \(Model.Support.Body\), "
                                         r"Wheel \(Model.Wheel.Body\), Triangle"):
        find_parts(asm, "Body", option="--fixed")


def test_wildcards_may_match_many():
    asm = _asm4_like()
    assert find_all(asm, ["*.Body"], option="--exclude") == [0, 1, 2]
    assert find_all(asm, ["W*", "T*"], option="--exclude") == [1, 2]
    with pytest.raises(InputError, match="no part has this name"):
        find_parts(asm, "Nope*", option="--exclude")


def test_forbid_a_face_by_label_or_through_the_link_path():
    asm = _asm4_like()
    assert parse_forbidden(asm, ["Wheel.Face2"]) == (set(), {(1, "Face2")})
    # what the GUI stores for a face picked through the link
    assert parse_forbidden(asm, ["Model.Wheel.Body.Face2"]) == (set(), {(1, "Face2")})
    with pytest.raises(InputError, match="matches 3 parts"):
        parse_forbidden(asm, ["Body.Face2"])  # the old, ambiguous form is no longer silently ignored


def test_bond_groups_join_every_part_to_the_first():
    asm = _asm4_like()
    assert bond_pairs(asm, ["Support", "Wheel", "Triangle"]) == [(0, 1), (0, 2)]
    with pytest.raises(InputError, match="at least two"):
        bond_pairs(asm, ["Wheel"])


def _step_like():
    """A STEP-style assembly: product ``Bracket`` placed twice (``Bracket#1``, ``Bracket#2``), and a ``Plate``."""
    parts = []
    for k, label in enumerate(("Plate", "Bracket#1", "Bracket#2")):
        p = box_part(f"Solid{k + 1}", (10, 10, 10), (20 * k, 0, 0), fixed=False)
        p.label, p.object_name = label, f"Solid{k + 1}"
        parts.append(p)
    return Assembly(parts)


def test_a_product_name_names_its_numbered_solids_and_asks_which():
    asm = _step_like()
    assert find_parts(asm, "Bracket#2", option="--fixed") == [2]
    with pytest.raises(InputError, match=r"--fixed Bracket matches 2 parts: Bracket#1 \(Solid2\), "
                                         r"Bracket#2 \(Solid3\); give the full name \(or 'Bracket#\*' for all"):
        find_parts(asm, "Bracket", option="--fixed")
    assert find_all(asm, ["Bracket"], option="--exclude", many=True) == [1, 2]
    assert find_all(asm, ["Bracket#*"], option="--fixed") == [1, 2]
    # a label that merely contains '#' with no number after it is not a product's solid
    asm.parts[0].label = "Plate#top"
    with pytest.raises(InputError, match="no part has this name"):
        find_parts(asm, "Plate", option="--fixed")
