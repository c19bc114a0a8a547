"""The ITU aircraft's endurance mission (hand launch, climb to 1000 ft, loiter at 65 ft/s
until the cells reach 1.05 × cutoff) from its committed bundle, and its plot.

    python python/examples/itu_mission.py [OUT.png]

The same figures as `tailless mission --vehicle tables/itu-tailless/bundle.bin --mission
tables/itu-tailless/mission.toml --json`. matplotlib draws the plot when it is installed;
without it the example says so and prints the figures alone."""

import sys
from pathlib import Path

import tailless

ITU = Path(__file__).resolve().parents[2] / "tables" / "itu-tailless"


def main(out: str = "itu_mission.png") -> None:
    vehicle = tailless.Vehicle(ITU / "bundle.bin")
    result = vehicle.fly(tailless.Mission(ITU / "mission.toml"))
    print(vehicle)
    print(f"endurance {result.total_time_s:.1f} s ({result.total_time_s / 3600:.3f} h), "
          f"energy {result.energy_wh:.2f} Wh, climb {result.time_to_climb_s:.1f} s, "
          f"lowest cell {result.min_cell_voltage_v:.4f} V, highest pack current {result.max_pack_current_a:.3f} A, "
          f"{result.steps} steps")
    for s in result.segments:
        print(f"  {s.kind:<24} {s.duration_s:>10.1f} s  ends at {s.altitude_end_m:7.1f} m, {s.end_reason}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib, or tailless[plot])")
        return
    series = result.series
    hours = series.time_s / 3600.0
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 5.5))
    top.plot(hours, series.altitude_m / tailless.units.FT, color="#1f77b4")
    top.set_ylabel("altitude (ft)")
    top.set_title("ITU tailless: endurance mission")
    dense = series.cell_voltage_dense
    bottom.plot(dense.time_s / 3600.0, dense.cell_voltage_v, color="#d62728")
    bottom.set_ylabel("cell voltage (V)")
    bottom.set_xlabel("time (h)")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
