"""The golden vectors computed in Python are the committed ones, bit for bit: the same
core as on x86_64, wasm32 and the Cortex-M4F."""

import struct

import numpy as np

import tailless
from conftest import BUNDLE, MISSION, ROOT


def committed():
    text = (ROOT / "tests" / "golden" / "core-f32.txt").read_text()
    return dict(line.split(" ", 1) for line in text.splitlines() if line and not line.startswith("#"))


def bits(x: float) -> str:
    return struct.pack(">f", np.float32(x)).hex()


def test_the_golden_vectors_are_the_committed_ones():
    assert tailless._native.real_bits() == 32
    mine = dict(line.split(" ", 1) for line in tailless.golden_vectors())
    theirs = committed()
    assert len(theirs) > 100
    assert mine == theirs


def test_the_itu_mission_through_the_api_gives_the_golden_bits():
    # The golden file's mission figures, through Vehicle.fly rather than the renderer:
    # a float from tailless is the f32's shortest decimal, numpy.float32 of it the bits.
    gold = committed()
    r = tailless.Vehicle(BUNDLE).fly(tailless.Mission(MISSION))
    assert bits(r.total_time_s) == gold["itu_mission_total_time_s[0]"].split()[0]
    assert bits(r.energy_wh) == gold["itu_mission_energy_wh[0]"].split()[0]
    assert bits(r.min_cell_voltage_v) == gold["itu_mission_min_cell_voltage_v[0]"].split()[0]
    h = tailless.Vehicle(BUNDLE).headline()
    assert bits(h.mass_kg) == gold["itu_bundle_mass_kg[0]"].split()[0]
    assert bits(h.mac_m) == gold["itu_bundle_mac_m[0]"].split()[0]
