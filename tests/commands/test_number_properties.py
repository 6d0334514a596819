"""Property test of the command line's numbers: a negative value in any notation is refused.

Hypothesis draws the values (derandomized: the same examples on every run and machine).
"""

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pinprbm.commands import main


# capsys is read and emptied by each example, so one fixture for all of them is what is meant.
@settings(max_examples=25, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(value=st.floats(min_value=-1e6, max_value=-1e-6),
       notation=st.sampled_from(["{:g}", "{:e}", "{:.3f}", "{!r}", "{:E}"]))
def test_a_negative_cut_off_in_any_notation_is_refused(tmp_path_factory, capsys, value,
                                                       notation):
    """A negative --cut-off in any notation ends the command at once, naming the option."""
    out = tmp_path_factory.mktemp("cli") / "loads.csv"
    text = notation.format(value)
    assert main(["lift", "--no-exo", "--out", str(out), "--cutoff", text]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--cutoff" in err[0], (text, err)
    assert not out.exists()
