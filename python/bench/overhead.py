"""What a call from Python costs: one circuit point, a 10 000-point vectorised sweep, the
ITU mission, the estimator over 1000 samples, and the import. The Rust side of the sweep
is criterion's (`cargo bench -p tailless-flight --bench sweep`): the same function.

    python python/bench/overhead.py [--json]"""

import json
import subprocess
import sys
import timeit
from pathlib import Path

import numpy as np

import tailless

ITU = Path(__file__).resolve().parents[2] / "tables" / "itu-tailless"


def best(f, number: int, repeat: int = 7) -> float:
    """The fastest of `repeat` runs of `number` calls, s a call."""
    return min(timeit.repeat(f, number=number, repeat=repeat)) / number


def main() -> None:
    v = tailless.Vehicle(ITU / "bundle.bin")
    m = tailless.Mission(ITU / "mission.toml")
    speeds = np.linspace(12.0, 28.0, 10_000)
    t = np.arange(1000) * 0.1
    volts = np.linspace(20.5, 18.5, 1000)
    amps = np.full(1000, 9.0)
    out = {
        "point_us": 1e6 * best(lambda: v.circuit(19.812, thrust_n=6.5, altitude_m=304.8, capacity_used_ah=2.0), 2000),
        "point_native_us": 1e6 * best(lambda: v._v.propulsion(19.812, 6.5, None, 304.8, 0.0, 2.0), 2000),
        "sweep_10000_ms": 1e3 * best(lambda: v.circuit_sweep(speeds, throttle=0.8, altitude_m=304.8, capacity_used_ah=2.0), 3),
        "mission_ms": 1e3 * best(lambda: v.fly(m), 5),
        "estimator_1000_ms": 1e3 * best(lambda: v.estimator().run(t, volts, amps, 288.15), 3),
        "import_ms": 1e3 * min(
            float(subprocess.run([sys.executable, "-c", "import time; t = time.perf_counter(); import tailless; print(time.perf_counter() - t)"],
                                 capture_output=True, text=True, check=True).stdout)
            for _ in range(5)
        ),
    }
    if "--json" in sys.argv:
        print(json.dumps(out))
        return
    print(f"one circuit point: {out['point_us']:.1f} µs ({out['point_native_us']:.1f} µs in the native call alone)")
    print(f"10 000-point sweep: {out['sweep_10000_ms']:.1f} ms ({1e3 * out['sweep_10000_ms'] / 10_000:.2f} µs a point)")
    print(f"ITU mission with its series: {out['mission_ms']:.1f} ms")
    print(f"estimator over 1000 samples: {out['estimator_1000_ms']:.2f} ms")
    print(f"import tailless: {out['import_ms']:.1f} ms")


if __name__ == "__main__":
    main()
