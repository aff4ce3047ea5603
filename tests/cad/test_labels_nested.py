"""Labels of parts shown through links to a sub-assembly in another file.

The case of Assembly4's V4 engine (Zolko-123/FreeCAD_Examples,
``Asm4_Example2/asm_V4.FCStd``): four links ``Bielle_1`` .. ``Bielle_4`` to
a connecting-rod sub-assembly holding a rod, a bushing and two screws.  The
screws used to be labelled ``Bielle_1`` and ``Model.Bielle_1`` (the link's
label alone, though the link shows five parts); the tree shows them as
``Bielle_1 > M6x20-Screw``.
"""

from __future__ import annotations

import uuid
from pathlib import Path

from fixturing.cad import import_freecad

FreeCAD = import_freecad()

from fixturing.cad.reader import read  # noqa: E402

from clikit import add_box  # noqa: E402


def _save_linked(folder: Path) -> Path:
    """``rod.FCStd``: container ``Rod`` with ``Shank`` and two screws; ``wheel.FCStd``:
    container ``Hub`` with one box; ``asm.FCStd``: ``Model`` linking each twice."""
    docs = []
    try:
        rod = FreeCAD.newDocument("R" + uuid.uuid4().hex[:8])
        docs.append(rod)
        part = rod.addObject("App::Part", "Rod")
        part.addObject(add_box(rod, "Shank", (40, 10, 10), (0, 0, 0)))
        for k, y in enumerate((0, 5)):
            screw = add_box(rod, f"Screw{k}", (2, 2, 10), (2, y, 10))
            screw.Label = f"M2-Screw{k}"
            part.addObject(screw)
        rod.recompute()
        rod.saveAs(str(folder / "rod.FCStd"))

        hub = FreeCAD.newDocument("H" + uuid.uuid4().hex[:8])
        docs.append(hub)
        holder = hub.addObject("App::Part", "Hub")
        holder.addObject(add_box(hub, "Body", (10, 10, 10), (0, 0, 0)))
        hub.recompute()
        hub.saveAs(str(folder / "wheel.FCStd"))

        asm = FreeCAD.newDocument("A" + uuid.uuid4().hex[:8])
        docs.append(asm)
        asm.saveAs(str(folder / "asm.FCStd"))
        model = asm.addObject("App::Part", "Model")
        for name, target, x in (("Rod_1", part, 0), ("Rod_2", part, 100), ("Wheel_1", holder, 200),
                                ("Wheel_2", holder, 300)):
            link = asm.addObject("App::Link", name)
            link.LinkedObject = target
            link.Placement = FreeCAD.Placement(FreeCAD.Vector(x, 0, 0), FreeCAD.Rotation())
            model.addObject(link)
        asm.recompute()
        asm.save()
        return folder / "asm.FCStd"
    finally:
        for d in docs:
            FreeCAD.closeDocument(d.Name)


def test_parts_of_linked_sub_assemblies_read_as_link_and_part(tmp_path):
    path = _save_linked(tmp_path)
    labels = sorted(p.label for p in read(path).assembly.parts)
    assert labels == sorted([
        "Rod_1.Shank", "Rod_1.M2-Screw0", "Rod_1.M2-Screw1",
        "Rod_2.Shank", "Rod_2.M2-Screw0", "Rod_2.M2-Screw1",
        "Wheel_1", "Wheel_2",  # a link showing one part: its own label alone
    ]), labels


def test_labels_name_one_part_each_and_select_it(tmp_path):
    """Each label is unique and names exactly that part for ``--fixed`` and the like."""
    from fixturing.core.names import find_all

    path = _save_linked(tmp_path)
    asm = read(path).assembly
    assert len({p.label for p in asm.parts}) == len(asm.parts)
    (k,) = find_all(asm, ["Rod_2.M2-Screw1"], option="--fixed")
    assert asm.parts[k].name == "Model.Rod_2.Screw1"
