"""What the tests start and read is the checkout's too, not an installed copy.

(tests/test_layout.py checks the package the tests import.)
"""

import os
import subprocess
import sys
from pathlib import Path

from pinprbm.exo.assembly import robots_dir

REPOSITORY = Path(__file__).resolve().parents[1]


def test_commands_started_by_the_tests_run_the_checkout(tmp_path):
    """A ``python -m pinprbm`` started from another directory imports the checkout's package."""
    done = subprocess.run([sys.executable, "-c", "import pinprbm; print(pinprbm.__file__)"],
                          cwd=tmp_path, capture_output=True, text=True, check=True,
                          env=os.environ.copy())
    assert Path(done.stdout.strip()).resolve().parent == REPOSITORY / "pinprbm"


def test_bundled_exoskeleton_is_the_checkouts():
    """The bundled exoskeleton's files are read from the repository's robots/ folder."""
    assert robots_dir().resolve() == REPOSITORY / "robots"
