"""The ITU drive swept over airspeed and throttle: thrust, pack current and electrical
power at each point, a table without pandas (printed, and written as CSV).

    python python/examples/drive_sweep.py [OUT.csv]

Each row is `tailless propulsion --drive tables/itu-tailless/drive.toml --throttle T
--airspeed V --json`'s figures; the whole grid is one call, the loop in Rust."""

import csv
import sys
from pathlib import Path

import numpy as np

import tailless

ITU = Path(__file__).resolve().parents[2] / "tables" / "itu-tailless"


def main(out: str = "itu_drive_sweep.csv") -> None:
    vehicle = tailless.Vehicle(ITU / "bundle.bin")
    speeds = np.arange(10.0, 30.1, 5.0)
    throttles = np.array([0.4, 0.6, 0.8, 1.0])
    v, t = np.meshgrid(speeds, throttles, indexing="ij")
    s = vehicle.circuit_sweep(v.ravel(), throttle=t.ravel(), altitude_m=1000 * tailless.units.FT)
    columns = ["airspeed_m_s", "throttle", "thrust_n", "pack_current_a", "electrical_power_w", "prop_efficiency"]
    rows = [[s[c][k] for c in columns] for k in range(len(s.ok))]
    print(f"{'airspeed m/s':>12} {'throttle':>8} {'thrust N':>9} {'current A':>9} {'power W':>8} {'prop eff':>8}")
    for r in rows:
        print(f"{r[0]:>12.1f} {r[1]:>8.2f} {r[2]:>9.3f} {r[3]:>9.3f} {r[4]:>8.1f} {r[5]:>8.3f}")
    for k, reason in s.skipped:
        print(f"  not reached: {v.ravel()[k]:.1f} m/s at {t.ravel()[k]:.2f}: {reason}")
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        w.writerows(rows)
    print(f"wrote {out} ({len(rows)} points, {int(np.sum(s.ok))} reached)")


if __name__ == "__main__":
    main(*sys.argv[1:2])
