# SPDX-License-Identifier: LGPL-2.1-or-later
"""Start-up hook of the Fixturing workbench (console and GUI mode).

FreeCAD executes this file for every start, including ``freecadcmd``, so it
must stay cheap: no numpy, no solver, no import of the ``fixturing``
package.  It only registers the headless test module, which makes

    freecadcmd -t fixturing.tests_freecad

and FreeCAD's "Test framework" (``freecadcmd -t 0``) pick the tests up.

Note: FreeCAD runs this file with ``exec`` and without ``__file__``; keep
everything at top level and do not rely on names defined here from inside
functions.
"""

import FreeCAD

if not hasattr(FreeCAD, "__unit_test__"):
    FreeCAD.__unit_test__ = []
if "fixturing.tests_freecad" not in FreeCAD.__unit_test__:
    FreeCAD.__unit_test__ += ["fixturing.tests_freecad"]
