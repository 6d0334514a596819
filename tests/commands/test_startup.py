"""The command line's help and version are quick: they import none of the heavy libraries.

`pinprbm --help` imports every command's module (their options are added only for the command
that runs, see pinprbm.commands.build_parser), so an import at the top of one of them, or of a
module they read a constant from, would make every call of the command line pay for
Pinocchio (about 0.1 s of 0.15 s), proxsuite or SciPy.
"""

import subprocess
import sys

import pytest

HEAVY = ("pinocchio", "proxsuite", "scipy", "meshcat", "matplotlib")

PROBE = f"""
import sys
from pinprbm.commands import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
imported = sorted({{name.split(".")[0] for name in sys.modules}} & set({HEAVY!r}))
print("heavy libraries imported:", ",".join(imported))
"""


@pytest.mark.parametrize("argv", [["--help"], ["--version"]])
def test_help_imports_no_heavy_library(argv):
    """The help and version print with Pinocchio, proxsuite, SciPy, Meshcat, Matplotlib unloaded."""
    run = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True,
                         check=True)
    assert "usage: pinprbm" in run.stdout or run.stdout.startswith("pinprbm ")
    assert run.stdout.splitlines()[-1] == "heavy libraries imported: "
