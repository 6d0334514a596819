"""Property tests of the force CSV reader: any well-formed file reads back, a broken cell is named.

Hypothesis draws the files (derandomized: the same examples on every run and machine).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pinprbm.errors import InvalidInputError
from pinprbm.mocap.trial import read_force_csv

RATE = 50.0  # [Hz]
SETTINGS = settings(max_examples=25, deadline=None, derandomize=True, database=None)
VALUES = st.floats(min_value=-1e4, max_value=1e4, allow_nan=False, allow_infinity=False)


@st.composite
def force_tables(draw):
    """A force CSV's table: time at RATE from some start, then 6 finite columns per plate."""
    frames = draw(st.integers(min_value=2, max_value=30))
    plates = draw(st.integers(min_value=1, max_value=3))
    values = draw(st.lists(VALUES, min_size=frames * 6 * plates, max_size=frames * 6 * plates))
    start = draw(st.floats(min_value=0.0, max_value=100.0))
    time = start + np.arange(frames) / RATE
    return np.column_stack([time, np.reshape(values, (frames, 6 * plates))])


def _write(path, table, formats):
    lines = [",".join(f"{x:{f}}" for x, f in zip(row, formats, strict=False))
             for row in table]
    path.write_text("\n".join(lines) + "\n")


@SETTINGS
@given(table=force_tables(), notation=st.sampled_from(["r", "e", "g"]))
def test_any_well_formed_force_file_reads_back(tmp_path_factory, table, notation):
    """Any finite table at the markers' rate, in any float notation, reads back exactly."""
    path = tmp_path_factory.mktemp("csv") / "forces.csv"
    spec = {"r": "", "e": ".17e", "g": ".17g"}[notation]
    _write(path, table, [spec] * table.shape[1])
    plates = read_force_csv(path, table.shape[0], RATE)
    assert [p.name for p in plates] == [f"plate{k + 1}" for k in range(len(plates))]
    for k, plate in enumerate(plates):
        np.testing.assert_array_equal(plate.force, table[:, 1 + 6 * k: 4 + 6 * k])
        np.testing.assert_array_equal(plate.cop, table[:, 4 + 6 * k: 7 + 6 * k])


@SETTINGS
@given(table=force_tables(), data=st.data(),
       junk=st.sampled_from(["abc", "1,5", "--3", "1.2.3", "", "0x1g", "nan", "inf"]))
def test_a_broken_cell_is_named_by_its_line(tmp_path_factory, table, data, junk):
    """A cell that is no finite number is refused naming its file line (1-based), never read."""
    path = tmp_path_factory.mktemp("csv") / "forces.csv"
    row = data.draw(st.integers(min_value=0, max_value=table.shape[0] - 1))
    column = data.draw(st.integers(min_value=1, max_value=table.shape[1] - 1))
    cells = [[repr(float(x)) for x in r] for r in table]
    cells[row][column] = junk
    path.write_text("\n".join(",".join(r) for r in cells) + "\n")
    with pytest.raises(InvalidInputError, match=rf"line {row + 1}\b"):
        read_force_csv(path, table.shape[0], RATE)
