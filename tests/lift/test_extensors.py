"""L5/S1 compression with the back extensors: the single equivalent extensor model."""

from dataclasses import replace

import numpy as np
import pytest

from pinprbm.commands import main
from pinprbm.errors import InvalidInputError
from pinprbm.lift.export import table
from pinprbm.lift.extensors import (
    NIOSH_ACTION_LIMIT,
    NIOSH_MAXIMUM_PERMISSIBLE,
    compression_with_extensors,
    extensor_force,
    niosh_text,
)
from pinprbm.lift.pipeline import LiftOptions


def test_compression_at_stoop1_peak_is_the_hand_computation(lift_result):
    """At stoop1's peak moment: moment / 0.05 m + net compression, within 3500-5000 N."""
    k = int(np.nanargmax(lift_result.l5s1_extension))
    moment, net = lift_result.l5s1_extension[k], lift_result.l5s1_force[k, 1]
    assert 200.0 < moment < 230.0  # the trial's peak, 220.0 N m (test_regression_pins.py)
    hand = moment / 0.05 + net
    assert lift_result.l5s1_extensor_force[k] == pytest.approx(moment / 0.05, rel=1e-12)
    assert lift_result.l5s1_compression_with_extensors[k] == pytest.approx(hand, rel=1e-12)
    assert 3500.0 < hand < 5000.0


def test_a_longer_arm_needs_less_force(lift_result):
    """With a 6 cm arm the compression at the peak is moment / 0.06 + net, still 3500-5000 N."""
    longer = replace(lift_result, options=replace(lift_result.options, extensor_moment_arm=0.06))
    k = int(np.nanargmax(lift_result.l5s1_extension))
    hand = lift_result.l5s1_extension[k] / 0.06 + lift_result.l5s1_force[k, 1]
    assert longer.l5s1_compression_with_extensors[k] == pytest.approx(hand, rel=1e-12)
    assert 3500.0 < hand < lift_result.l5s1_compression_with_extensors[k]


def test_a_flexion_moment_takes_no_extensor_force_and_nan_stays_nan():
    """A muscle only pulls: a flexion moment adds nothing; a missing frame stays missing."""
    force = extensor_force([-20.0, 0.0, 10.0, np.nan], arm=0.05)
    np.testing.assert_array_equal(force[:3], [0.0, 0.0, 200.0])
    assert np.isnan(force[3])
    np.testing.assert_allclose(compression_with_extensors([100.0, 100.0], [-20.0, 10.0], 0.05),
                               [100.0, 300.0])


def test_the_table_holds_both_columns(lift_result):
    """The loads table has the extensor force and the compression, from its own columns."""
    names, data = table(lift_result)
    column = {name: data[:, i] for i, name in enumerate(names)}
    moment, net = column["l5s1_extension_Nm"], column["l5s1_compression_N"]
    np.testing.assert_allclose(column["l5s1_extensor_force_N"], np.maximum(moment, 0) / 0.05)
    np.testing.assert_allclose(column["l5s1_compression_with_extensors_N"],
                               net + np.maximum(moment, 0) / 0.05)


@pytest.mark.parametrize("arm", [0.0, -0.05, 5.0, float("nan"), 1e-9, 0.019, 0.21, "0.05x"])
def test_an_arm_not_in_metres_is_refused(arm):
    """An arm of 0, negative, not finite, in cm (5), of no trunk (1e-9 m) or no number."""
    with pytest.raises(InvalidInputError, match=r"extensor moment arm must be in \[0.02, 0.2\] m"):
        LiftOptions(extensor_moment_arm=arm)
    assert LiftOptions(extensor_moment_arm=0.02).extensor_moment_arm == 0.02


def test_niosh_words():
    """Below, between and above the NIOSH limits (3400 N, 6400 N)."""
    assert niosh_text(NIOSH_ACTION_LIMIT - 1).startswith("below the NIOSH action limit 3400 N")
    assert niosh_text(NIOSH_ACTION_LIMIT + 1).startswith("above the NIOSH action limit")
    assert niosh_text(NIOSH_MAXIMUM_PERMISSIBLE + 1).startswith("above the NIOSH maximum")
    assert niosh_text(float("nan")) == "not computed"


def test_cli_summary_and_refusal(tmp_path, capsys):
    """The summary gives the peak against NIOSH; --extensor-arm 5 (cm) is one line, exit 2."""
    out = tmp_path / "loads.csv"
    assert main(["lift", "--no-exo", "--out", str(out)]) == 0
    summary = capsys.readouterr().out
    assert "compression with the back extensors" in summary and "NIOSH action limit" in summary
    assert main(["lift", "--no-exo", "--extensor-arm", "5", "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--extensor-arm" in err and not (tmp_path / "x.csv").exists()
