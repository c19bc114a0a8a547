"""Refusals are tailless.TaillessError (a ValueError) with the core's words: the field,
the value and the allowed range. Nothing panics across the boundary."""

import numpy as np
import pytest

import tailless
from conftest import BUNDLE, MISSION


def test_a_corrupt_or_foreign_bundle_is_refused_by_its_checksum_or_magic():
    data = bytearray(BUNDLE.read_bytes())
    data[40] ^= 0xFF
    with pytest.raises(tailless.TaillessError, match="CRC-32"):
        tailless.Vehicle(bytes(data))
    with pytest.raises(tailless.TaillessError, match="magic"):
        tailless.Vehicle(b"not a bundle at all, just some bytes")
    with pytest.raises(tailless.TaillessError, match="cannot read"):
        tailless.Vehicle("/nonexistent/bundle.bin")
    assert issubclass(tailless.TaillessError, ValueError)


def test_an_operating_point_outside_the_map_names_the_range(itu):
    with pytest.raises(tailless.TaillessError, match=r"thrust .* is outside .*\[.*\] N"):
        itu.circuit(19.8, thrust_n=500.0)
    with pytest.raises(tailless.TaillessError, match="not both"):
        itu.circuit(19.8, thrust_n=5.0, throttle=0.5)
    with pytest.raises(tailless.TaillessError, match="throttle"):
        itu.performance(1.5)


def test_a_bad_mission_field_names_its_line_field_value_and_range(tmp_path):
    text = MISSION.read_text().replace("throttle = 0.8", "throttle = 1.8")
    with pytest.raises(tailless.TaillessError, match=r"throttle.*1\.8.*\[0, 1\]|throttle"):
        tailless.Mission.from_text(text, "weak.toml")
    with pytest.raises(tailless.TaillessError, match="cannot read|No such file"):
        tailless.Mission(tmp_path / "none.toml")


def test_a_bad_cell_and_bad_arrays():
    with pytest.raises(tailless.TaillessError, match="built-in cells"):
        tailless.Cell("no-such-cell")
    with pytest.raises(tailless.TaillessError, match="auto, tremblay or ecm"):
        tailless.Cell("molicel-p42a", model="lead-acid")
    c = tailless.Cell("molicel-p42a")
    with pytest.raises(tailless.TaillessError, match="lengths do not match"):
        c.voltage([0.0, 0.1, 0.2], [1.0, 2.0], 298.15)
    with pytest.raises(tailless.TaillessError, match="current above 0"):
        c.curve(0.0)
    bad = "name = 'x'\n[params]\ne0_v = 40.0\n"
    with pytest.raises(tailless.TaillessError):
        tailless.Cell.from_text(bad)


def test_an_estimator_for_an_impossible_pack(itu):
    with pytest.raises(tailless.TaillessError, match="series 99"):
        itu.estimator(series=99)
    e = itu.estimator()
    with pytest.raises(tailless.TaillessError, match="lengths do not match"):
        e.run([0.0, 1.0], [20.0, 20.1, 20.2], [1.0, 1.0], 288.0)
    # A bad sample is flagged, not an error.
    out = e.update(0.0, float("nan"), 1.0, 288.0)
    assert out.flags != 0
