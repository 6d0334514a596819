"""Progress bars: tqdm on a terminal's standard error, nothing elsewhere."""

import io
import os
import pty
import subprocess
import sys

from pinprbm.commands import main
from pinprbm.commands._progress import terminal_progress

BARS = """
from pinprbm.commands._progress import terminal_progress
progress = terminal_progress()
for done in range(1, 11):
    progress("inverse kinematics", done, 10)
"""


class Terminal(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self) -> bool:
        """Yes: a terminal."""
        return True


def test_no_bar_off_a_terminal():
    """Off a terminal there is no callback: nothing is drawn."""
    assert terminal_progress(stream=io.StringIO()) is None
    assert terminal_progress("sweep runs", unit="run", stream=io.StringIO()) is None


def test_one_bar_per_stage_and_a_new_one_when_a_stage_starts_again():
    """Stage callbacks draw a bar per stage, each to its total; a stage run again gets a new one."""
    stream = Terminal()
    progress = terminal_progress(stream=stream)
    for stage in ("inverse kinematics", "inverse dynamics", "inverse dynamics"):
        for done in range(1, 182):
            progress(stage, done, 181)
    text = stream.getvalue()
    assert text.count("inverse kinematics") >= 1
    assert text.count("181/181") == 3 and "frame/s" in text
    assert not progress.bars  # every bar closed


def test_named_bar_for_a_study():
    """A named callback takes (done, total), the study's form, and counts runs."""
    stream = Terminal()
    progress = terminal_progress("sweep runs", unit="run", stream=stream)
    for done in range(1, 9):
        progress(done, 8)
    text = stream.getvalue()
    assert "sweep runs" in text and "8/8" in text and "run/s" in text


def test_lift_summary_is_the_same_with_bars(tmp_path, capsys, monkeypatch):
    """On a terminal the bars go to stderr; standard output (the summary) is unchanged."""
    def summary(terminal: bool) -> tuple[list[str], str]:
        stream = Terminal() if terminal else io.StringIO()
        monkeypatch.setattr("sys.stderr", stream)
        assert main(["lift", "--no-exo", "--out", str(tmp_path / "loads.csv")]) == 0
        lines = capsys.readouterr().out.splitlines()
        return [line for line in lines if "wall time" not in line], stream.getvalue()

    plain, quiet = summary(terminal=False)
    barred, bars = summary(terminal=True)
    # Without a terminal stderr has no bar: only the failed checks' warnings, if any.
    assert barred == plain
    assert all(line.startswith("pinprbm lift: warning: ") for line in quiet.splitlines())
    assert "181/181" not in quiet and "\r" not in quiet
    assert "inverse kinematics" in bars and "inverse dynamics" in bars and "181/181" in bars


def test_bar_drawn_on_a_terminal_without_a_size():
    """A command whose stderr is a pseudo-terminal of no size (0 x 0) still draws its bars."""
    master, slave = pty.openpty()  # no window size set
    try:
        subprocess.run([sys.executable, "-c", BARS], stderr=slave, check=True, timeout=60)
        drawn = os.read(master, 65536).decode()
    finally:
        os.close(master)
        os.close(slave)
    assert "inverse kinematics: 100%" in drawn and "10/10" in drawn
