"""The estimator from Python is the autopilot's (the C ABI's), estimate for estimate, on
the samples of a real ArduPilot log; stepping one sample at a time and running the arrays
give the same answers."""

import struct
import subprocess

import numpy as np

import tailless
from conftest import BUNDLE, ROOT

SAMPLES = ROOT / "firmware" / "data" / "ardupilot_copter_bat.csv"


def f32(x: float) -> str:
    return struct.pack(">f", np.float32(x)).hex()


def f64(x: float) -> str:
    return struct.pack(">d", x).hex()


def samples():
    data = np.loadtxt(SAMPLES, delimiter=",", skiprows=1)
    return data[:, 0], data[:, 1], data[:, 2], data[:, 3]


def test_the_estimates_are_the_c_abis_bit_for_bit():
    t, v, i, k = samples()
    e = tailless.Vehicle(BUNDLE).estimator(series=6, parallel=1)
    out = e.run(t, v, i, k)
    replay = subprocess.run(
        ["cargo", "run", "--release", "-q", "--locked", "-p", "tailless-capi", "--example", "replay", "--",
         str(BUNDLE), str(SAMPLES), "6", "1"],
        cwd=ROOT, capture_output=True, text=True, check=True, timeout=900,
    ).stdout.splitlines()
    assert len(replay) == len(t) > 300
    for n, line in enumerate(replay):
        fields = line.split()
        mine = [
            str(n),
            f64(out.time_s[n]),
            f64(out.charge_used_ah[n]),
            f32(out.state_of_charge[n]),
            f32(out.remaining_ah[n]),
            f32(out.remaining_s[n]),
            f32(out.resistance_scale[n]),
            f32(out.loiter_remaining_s[n]),
            f32(out.range_m[n]),
            f"{int(out.flags[n]):04x}",
        ]
        assert mine == fields, n


def test_stepping_is_running():
    t, v, i, k = samples()
    vehicle = tailless.Vehicle(BUNDLE)
    whole = vehicle.estimator(6, 1).run(t[:50], v[:50], i[:50], k[:50])
    one = vehicle.estimator(6, 1)
    for n in range(50):
        e = one.update(t[n], v[n], i[n], k[n])
        assert e.remaining_s == whole.remaining_s[n] or (np.isinf(e.remaining_s) and np.isinf(whole.remaining_s[n]))
        assert e.flags == whole.flags[n]
    # And it carries on from where it was.
    rest = one.run(t[50:60], v[50:60], i[50:60], k[50:60])
    again = vehicle.estimator(6, 1).run(t[:60], v[:60], i[:60], k[:60])
    assert np.array_equal(rest.charge_used_ah, again.charge_used_ah[50:])
