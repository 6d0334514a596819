"""tools/mutants.py's list stays applicable: each planted bug's text is in its file once.

A mutant whose text the code no longer holds is reported as stale only when someone runs the
script; this test says so at once, when the code that a mutant targets is edited.
"""

import importlib.util
import sys
from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parents[1]


def _mutants_module():
    spec = importlib.util.spec_from_file_location("mutants", REPOSITORY / "tools" / "mutants.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["mutants"] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


SCRIPT = _mutants_module()
MUTANTS = SCRIPT.MUTANTS


@pytest.mark.parametrize("mutant", MUTANTS, ids=[m.name for m in MUTANTS])
def test_mutant_applies_once_and_changes_the_code(mutant):
    """The mutant's text occurs exactly once in its file, and its replacement differs."""
    text = (REPOSITORY / mutant.path).read_text()
    assert text.count(mutant.old) == 1, f"{mutant.name}: mend its text in tools/mutants.py"
    assert mutant.new != mutant.old


def test_names_are_unique():
    """Mutants are chosen by name on the command line, so no two share one."""
    names = [m.name for m in MUTANTS]
    assert len(names) == len(set(names))


@pytest.mark.parametrize("argv", [["--jobs", "0"], ["--timeout", "-1"], ["--timeout", "nan"]])
def test_silly_options_are_refused(argv, capsys):
    """A number of copies below 1 or a timeout that is not positive ends the script at once."""
    with pytest.raises(SystemExit) as stop:
        SCRIPT.main(argv)
    assert stop.value.code == 2
    assert argv[0] in capsys.readouterr().err
