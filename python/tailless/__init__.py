"""tailless in Python: design and fly small electric flying wings with the same core the
CLI, the browser calculator and the autopilot run, bit for bit.

    import tailless
    v = tailless.Vehicle("tables/itu-tailless/bundle.bin")
    v.headline().mass_kg
    v.circuit(19.8, thrust_n=6.5, altitude_m=1000 * tailless.units.FT).pack_current_a
    r = v.fly(tailless.Mission("tables/itu-tailless/mission.toml"))
    r.total_time_s, r.series.time_s, r.series.cell_voltage_v

Everything is SI, the unit in each name (`airspeed_m_s`, `thrust_n`, `capacity_used_ah`);
`tailless.units` converts from what you think in (ft, kt, in, mAh, °C, lb, g). Arrays in,
arrays out where you sweep (`Vehicle.circuit_sweep`, `Cell.voltage`, `Estimator.run`): the
loop runs in Rust. A refusal is a `tailless.TaillessError` (a `ValueError`) with the core's
message: the field, the value and the allowed range.
"""

from __future__ import annotations

import os
from typing import Optional, Sequence, Union

import numpy as np

from . import _native, units
from ._native import TaillessError
from ._results import (
    ChargeToCutoff,
    CircuitPoint,
    Curve,
    Estimate,
    Estimates,
    Headline,
    MissionResult,
    Performance,
    Progress,
    PropellerMap,
    Result,
    StudyRecord,
    Sweep,
)

__version__ = "0.1.0"

__all__ = [
    "TaillessError",
    "Vehicle",
    "Cell",
    "Mission",
    "Flight",
    "Estimator",
    "Study",
    "propeller_map",
    "read_drive",
    "read_aircraft",
    "read_mission",
    "read_bench",
    "read_flight_log",
    "golden_vectors",
    "units",
    "Result",
    "Headline",
    "CircuitPoint",
    "Sweep",
    "Performance",
    "MissionResult",
    "Progress",
    "Estimate",
    "Estimates",
    "Curve",
    "ChargeToCutoff",
    "PropellerMap",
    "StudyRecord",
]

PathLike = Union[str, "os.PathLike[str]"]
ArrayLike = Union[float, Sequence[float], np.ndarray]


def _column(x: ArrayLike, n: int, name: str) -> np.ndarray:
    a = np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=np.float64), (n,)))
    if a.ndim != 1:
        raise TaillessError(f"{name}: one value, or one per point")
    return a


def _columns(**named: Optional[ArrayLike]) -> dict:
    """Broadcasts the given arrays (scalars too) to one length, as float64."""
    given = {k: np.asarray(v, dtype=np.float64) for k, v in named.items() if v is not None}
    try:
        shape = np.broadcast_shapes(*(a.shape for a in given.values()))
    except ValueError as e:
        sizes = ", ".join(f"{k} {a.shape}" for k, a in given.items())
        raise TaillessError(f"the arrays' lengths do not match ({sizes}): {e}") from None
    if len(shape) > 1:
        raise TaillessError(f"one-dimensional arrays please, not shape {shape}")
    n = shape[0] if shape else 1
    return {k: _column(a, n, k) for k, a in given.items()}


def golden_vectors() -> list[str]:
    """The golden vectors computed here (the lines of tests/golden/core-f32.txt): the same
    bits as on x86_64, wasm32 and the Cortex-M4F."""
    return [line for line in _native.golden_vectors().splitlines() if line and not line.startswith("#")]


class Mission:
    """A mission: a mission file's segments and settings, checked (the file's units as
    typed; the errors name the line, field, value and range)."""

    def __init__(self, source: PathLike, *, text: Optional[str] = None):
        if text is not None:
            self._m = _native.Mission.from_text(text, os.fspath(source))
        else:
            self._m = _native.Mission.from_path(os.fspath(source))

    @classmethod
    def from_text(cls, text: str, origin: str = "mission") -> "Mission":
        """A mission file's text; `origin` names it in errors."""
        return cls(origin, text=text)

    @classmethod
    def from_bundle(cls, data: bytes) -> "Mission":
        """A mission bundle (the core's format, as `bundle()` gives it)."""
        m = cls.__new__(cls)
        m._m = _native.Mission.from_bundle(bytes(data))
        return m

    @property
    def segments(self) -> int:
        """How many segments it flies."""
        return self._m.segments

    def bundle(self) -> bytes:
        """The mission as the core's bundle (checksummed, versioned)."""
        return self._m.bundle()

    def to_dict(self) -> dict:
        """Its segments and settings as the core holds them (SI)."""
        return Result(self._m.spec()).to_dict()

    def __repr__(self) -> str:
        return f"Mission({self.segments} segments)"


class Flight:
    """A mission in flight, a few steps at a time (the resumable runner): for drawing it
    as it goes, or stopping at a condition of your own."""

    def __init__(self, native):
        self._f = native

    def advance(self, max_steps: int = 1000) -> Progress:
        """Flies at most `max_steps` more steps; where it is now. A failure raises
        TaillessError with the segment and the reason, and ends the flight."""
        return Progress(self._f.advance(max_steps))

    def run(self, chunk: int = 1000):
        """Yields the progress after each `chunk` steps until the mission ends."""
        while True:
            p = self.advance(chunk)
            yield p
            if p.finished:
                return

    def result(self) -> MissionResult:
        """The summary so far (the mission's once finished) and the series."""
        return MissionResult(self._f.result())


class Vehicle:
    """A vehicle bundle (`tailless tables` writes one): its version, checksum and every
    table checked as it is read."""

    def __init__(self, source: Union[PathLike, bytes], name: Optional[str] = None):
        if isinstance(source, (bytes, bytearray, memoryview)):
            self._v = _native.Vehicle.from_bytes(bytes(source), name or "bundle")
        else:
            self._v = _native.Vehicle.from_path(os.fspath(source))

    def headline(self) -> Headline:
        """Mass, geometry, pack and drive, full throttle standing still, sea-level stall,
        maximum speed and climb."""
        return Headline(self._v.headline())

    def bundle(self) -> bytes:
        """The bundle's bytes."""
        return self._v.bundle()

    def circuit(
        self,
        airspeed_m_s: float,
        *,
        thrust_n: Optional[float] = None,
        throttle: Optional[float] = None,
        altitude_m: float = 0.0,
        temperature_offset_k: float = 0.0,
        capacity_used_ah: float = 0.0,
    ) -> CircuitPoint:
        """The circuit (pack → wires → ESC → motor → gearbox → propeller) at a total
        thrust (N) or a throttle (0–1), every stage: `tailless propulsion --json`."""
        return CircuitPoint(
            self._v.propulsion(
                float(airspeed_m_s),
                None if thrust_n is None else float(thrust_n),
                None if throttle is None else float(throttle),
                float(altitude_m),
                float(temperature_offset_k),
                float(capacity_used_ah),
            )
        )

    def circuit_sweep(
        self,
        airspeed_m_s: ArrayLike,
        *,
        throttle: Optional[ArrayLike] = None,
        thrust_n: Optional[ArrayLike] = None,
        altitude_m: float = 0.0,
        temperature_offset_k: float = 0.0,
        capacity_used_ah: float = 0.0,
    ) -> Sweep:
        """The circuit at every point of the arrays (scalars broadcast): airspeed with a
        throttle or a thrust each. The loop runs in Rust; a point the drive cannot reach
        is NaN, with its reason in `skipped`."""
        if (throttle is None) == (thrust_n is None):
            raise TaillessError("give a throttle or a thrust_n, not both")
        c = _columns(airspeed_m_s=airspeed_m_s, throttle=throttle, thrust_n=thrust_n)
        return Sweep(
            _native.circuit_sweep(
                self._v,
                c["airspeed_m_s"],
                c.get("throttle"),
                c.get("thrust_n"),
                float(altitude_m),
                float(temperature_offset_k),
                float(capacity_used_ah),
            )
        )

    def performance(
        self,
        throttle: float = 1.0,
        *,
        climb_speed_m_s: Optional[float] = None,
        altitude_m: float = 0.0,
        temperature_offset_k: float = 0.0,
        capacity_used_ah: float = 0.0,
    ) -> Performance:
        """Stall and the best speeds, a steady climb (at `climb_speed_m_s` or the
        minimum-power speed), the ceiling, Breguet's endurance and range, the maximum
        speed, at a throttle: `tailless performance … --json`."""
        return Performance(
            self._v.performance(
                float(throttle), climb_speed_m_s, float(altitude_m), float(temperature_offset_k), float(capacity_used_ah)
            )
        )

    def thrust_curve(
        self,
        airspeed_m_s: ArrayLike,
        *,
        throttle: float = 1.0,
        altitude_m: float = 0.0,
        temperature_offset_k: float = 0.0,
        capacity_used_ah: float = 0.0,
    ) -> Result:
        """Thrust required and available at each airspeed (m/s)."""
        speeds = [float(s) for s in np.atleast_1d(np.asarray(airspeed_m_s, dtype=float))]
        return Result(
            self._v.thrust_curve(speeds, float(throttle), float(altitude_m), float(temperature_offset_k), float(capacity_used_ah))
        )

    def discharge(self, current_a: ArrayLike, *, temperature_k: float = 298.15, points: int = 50) -> list:
        """One cell of the pack at constant cell currents (A), each to its cutoff."""
        currents = [float(i) for i in np.atleast_1d(np.asarray(current_a, dtype=float))]
        r = self._v.discharge(currents, float(temperature_k), int(points))
        return [Curve(c) for c in r["curves"]]

    def charge_to_cutoff(
        self, current_a: ArrayLike, *, temperature_k: float = 298.15, from_soc: float = 1.0
    ) -> list:
        """What one cell of the pack delivers to its cutoff from `from_soc`, rested, at
        each cell current (A)."""
        currents = [float(i) for i in np.atleast_1d(np.asarray(current_a, dtype=float))]
        r = self._v.charge_to_cutoff(currents, float(temperature_k), float(from_soc))
        return [ChargeToCutoff(a) for a in r["answers"]]

    def fly(self, mission: Union[Mission, PathLike]) -> MissionResult:
        """The mission flown to its end (`tailless mission --json`): the summary and each
        recorded step's series."""
        m = mission if isinstance(mission, Mission) else Mission(mission)
        return MissionResult(self._v.fly(m._m))

    def start(self, mission: Union[Mission, PathLike]) -> Flight:
        """The mission ready to fly a few steps at a time."""
        m = mission if isinstance(mission, Mission) else Mission(mission)
        return Flight(self._v.start(m._m))

    def estimator(self, series: int = 0, parallel: int = 0) -> "Estimator":
        """The on-board estimator for this vehicle's cells (0, 0: wired as the bundle)."""
        return Estimator(self, series, parallel)

    def __repr__(self) -> str:
        h = self._v.headline()
        return (
            f"Vehicle({h['name']!r}, {h['mass_kg']:.4g} kg, span {h['span_m']:.4g} m, "
            f"{h['pack']['series']}S{h['pack']['parallel']}P {h['pack']['cell_model']})"
        )


class Cell:
    """One battery cell: a shipped one by name (`Cell.builtins()`) or a cell file, on its
    model (`auto`: the tabulated equivalent circuit where the file has one, else
    Tremblay–Dessaint's) or the one `model` names (`tremblay`, `ecm`)."""

    def __init__(self, spec: PathLike = "lipo-enertech-2280", *, model: str = "auto"):
        self._c = _native.Cell.load(os.fspath(spec), model)

    @classmethod
    def from_text(cls, text: str, origin: str = "cell", *, model: str = "auto") -> "Cell":
        """A cell file's text (TOML)."""
        c = cls.__new__(cls)
        c._c = _native.Cell.from_text(text, origin, model)
        return c

    @staticmethod
    def builtins() -> list:
        """The shipped cells' names."""
        return _native.Cell.builtins()

    @property
    def name(self) -> str:
        return self._c.name

    @property
    def model(self) -> str:
        """`tremblay` or `ecm`: the model it flies."""
        return self._c.model

    def file(self) -> Result:
        """The cell file as read: `params`, `dynamics`, `ecm`, `source`."""
        return Result(self._c.file())

    def to_toml(self) -> str:
        """The cell file's text."""
        return self._c.to_toml()

    def voltage(self, capacity_used_ah: ArrayLike, current_a: ArrayLike, temperature_k: ArrayLike = 298.15) -> np.ndarray:
        """Terminal voltage (V) at each capacity used (A·h), current (A) and temperature
        (K), rested; NaN where the cell refuses the point (past its capacity)."""
        c = _columns(capacity_used_ah=capacity_used_ah, current_a=current_a, temperature_k=temperature_k)
        return self._c.voltage(c["capacity_used_ah"], c["current_a"], c["temperature_k"])

    def curve(self, current_a: float, *, temperature_k: float = 298.15, points: int = 50) -> Curve:
        """A constant-current discharge to the cutoff (`tailless battery curve --json`)."""
        return Curve(self._c.curve(float(current_a), float(temperature_k), int(points)))

    def charge_to_cutoff(self, current_a: float, *, temperature_k: float = 298.15, from_soc: float = 1.0) -> ChargeToCutoff:
        """Charge, energy and time to the cutoff from `from_soc`, rested, at a constant
        current (`tailless battery capacity --json`)."""
        return ChargeToCutoff(self._c.charge_to_cutoff(float(current_a), float(temperature_k), float(from_soc)))

    def __repr__(self) -> str:
        return f"Cell({self.name!r}, {self.model})"


class Estimator:
    """The on-board remaining-endurance estimator an autopilot runs (the C ABI's
    `tailless_estimator_init`), for a vehicle's cells."""

    def __init__(self, vehicle: Vehicle, series: int = 0, parallel: int = 0):
        self._e = _native.Estimator(vehicle._v, int(series), int(parallel))

    def update(
        self,
        time_s: float,
        pack_voltage_v: float,
        pack_current_a: float,
        temperature_k: float,
        *,
        cell_temperature_k: float = float("nan"),
        airspeed_m_s: float = float("nan"),
        altitude_m: float = float("nan"),
        throttle: float = float("nan"),
    ) -> Estimate:
        """One sample (the optional sensors NaN where absent)."""
        return Estimate(
            self._e.update(
                float(time_s), float(pack_voltage_v), float(pack_current_a), float(temperature_k),
                float(cell_temperature_k), float(airspeed_m_s), float(altitude_m), float(throttle),
            )
        )

    def run(
        self,
        time_s: ArrayLike,
        pack_voltage_v: ArrayLike,
        pack_current_a: ArrayLike,
        temperature_k: ArrayLike,
        *,
        cell_temperature_k: Optional[ArrayLike] = None,
        airspeed_m_s: Optional[ArrayLike] = None,
        altitude_m: Optional[ArrayLike] = None,
        throttle: Optional[ArrayLike] = None,
    ) -> Estimates:
        """Every sample in turn (the loop in Rust), continuing from the last: each
        estimate field as an array."""
        c = _columns(
            time_s=time_s, pack_voltage_v=pack_voltage_v, pack_current_a=pack_current_a, temperature_k=temperature_k,
            cell_temperature_k=cell_temperature_k, airspeed_m_s=airspeed_m_s, altitude_m=altitude_m, throttle=throttle,
        )
        return Estimates(
            self._e.run(
                c["time_s"], c["pack_voltage_v"], c["pack_current_a"], c["temperature_k"],
                c.get("cell_temperature_k"), c.get("airspeed_m_s"), c.get("altitude_m"), c.get("throttle"),
            )
        )


class Study:
    """A design study's cases one at a time (a `tailless explore` study file): each case
    through the whole chain with real Xfoil and AVL, for your own optimiser."""

    def __init__(self, path: PathLike, out: PathLike, *, cache: Optional[PathLike] = None, timeout_s: float = 300.0):
        self._s = _native.Study(os.fspath(path), os.fspath(out), None if cache is None else os.fspath(cache), float(timeout_s))

    def variables(self) -> list:
        """Each variable's `name`, `low`, `high`, `unit`."""
        return [Result(v) for v in self._s.variables()]

    def baseline(self) -> list:
        """The baseline aircraft's value of each variable."""
        return self._s.baseline()

    def evaluate(self, values: Sequence[float]) -> StudyRecord:
        """One case at `values` (one per variable, in its unit). A case the chain cannot
        finish comes back with `failure` set, not as an error."""
        return StudyRecord(self._s.evaluate([float(x) for x in values]))


def propeller_map(
    diameter_m: float,
    pitch_m: float,
    *,
    rpm: Sequence[float],
    advance_ratio: Sequence[float],
    blades: int = 2,
    style: str = "apce",
    altitude_m: float = 0.0,
    temperature_offset_k: float = 0.0,
) -> PropellerMap:
    """A propeller's map from its geometry: the parametric blade of `diameter_m` ×
    `pitch_m` by the native blade-element/vortex solver (`tailless prop map --json`),
    its CSV in `csv`."""
    return PropellerMap(
        _native.propeller_map(
            float(diameter_m), float(pitch_m), [float(r) for r in rpm], [float(j) for j in advance_ratio],
            int(blades), style, float(altitude_m), float(temperature_offset_k),
        )
    )


def read_drive(path: PathLike) -> Result:
    """A drive file as the CLI builds it: the cell, each part (SI), the notes."""
    return Result(_native.read_drive(os.fspath(path)))


def read_aircraft(path: PathLike) -> Result:
    """An aircraft file: planform (`tailless geometry`), mass table and totals
    (`tailless mass`), the drive and mission it names."""
    return Result(_native.read_aircraft(os.fspath(path)))


def read_mission(path: PathLike) -> Result:
    """A mission file's segments and settings as the core holds them (SI)."""
    return Result(_native.read_mission(os.fspath(path)))


def read_bench(path: PathLike) -> Result:
    """A thrust-stand run (CSV), every row in SI, and what was kept and left out."""
    return Result(_native.read_bench(os.fspath(path)))


def read_flight_log(path: PathLike) -> Result:
    """A PX4 ULog or ArduPilot DataFlash log's pack samples, as arrays."""
    return Result(_native.read_flight_log(os.fspath(path)))
