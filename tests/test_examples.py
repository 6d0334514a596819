"""The examples run as written and print what their docstrings say.

The two validation scripts are run whole (about 2 s each); the viewer examples, which start a
Meshcat server, are left to tests/viewer and tests/commands, which cover the same code.
"""

import re
import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _run(name: str) -> str:
    run = subprocess.run([sys.executable, str(EXAMPLES / name)], capture_output=True, text=True,
                         check=False, timeout=120)
    assert run.returncode == 0, run.stderr
    return run.stdout


def test_beam_validation_shows_second_order_convergence():
    """Each row's mid-layout error falls about 4x per doubling of N (order 2), to <= 0.05 % of L."""
    rows = re.findall(r"^\s*\d+\s+[\d.]+ \|((?:\s+[\d.]+){8})$", _run("beam_validation.py"),
                      flags=re.M)
    assert len(rows) == 20  # ten forces in each of the two directions
    for row in rows:
        mid = [float(v) for v in row.split()[:4]]  # N = 5, 10, 20, 40
        ratios = [a / b for a, b in zip(mid, mid[1:], strict=False)]
        assert all(3.0 < r < 5.0 for r in ratios), mid
        assert mid[-1] <= 0.05


def test_constraint_force_validation_exact_method_hits_the_target():
    """The exact method leaves no tip error, the P-controller some; exact errors fall with N."""
    out = _run("constraint_force_validation.py")
    exact = re.search(r"exact: F = .*remaining tip error ([\d.e+-]+) mm", out)
    controller = re.search(r"P-controller: F = .*remaining tip error ([\d.e+-]+) mm", out)
    assert float(exact.group(1)) < 1e-6 and float(controller.group(1)) > 1.0
    largest = re.findall(r"^\s+(10|20|40|80)\s+([\d.]+)\s+([\d.]+)$", out, flags=re.M)
    magnitudes = [float(m) for _, m, _ in largest]
    assert len(magnitudes) == 4 and magnitudes == sorted(magnitudes, reverse=True)
