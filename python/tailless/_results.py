"""Results: the core's answers as objects whose fields are attributes (and keys), with
`to_dict()` and a short `repr`. Field names carry their unit (`thrust_n`, `time_s`,
`cell_voltage_v`, …), as in the CLI's `--json`; arrays of numbers are numpy float64."""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any, ClassVar, Iterator

import numpy as np

__all__ = [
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


def _wrap(v: Any) -> Any:
    if isinstance(v, dict):
        return Result(v)
    if isinstance(v, list):
        return [_wrap(x) for x in v]
    return v


def _short(v: Any) -> str | None:
    if isinstance(v, bool) or v is None:
        return repr(v)
    if isinstance(v, (int, np.integer)):
        return str(v)
    if isinstance(v, (float, np.floating)):
        return f"{v:.6g}"
    if isinstance(v, str):
        return repr(v) if len(v) <= 40 else repr(v[:37] + "...")
    if isinstance(v, np.ndarray):
        return f"<{v.size} values>"
    if isinstance(v, list):
        return f"[{len(v)} items]"
    if isinstance(v, dict):
        return "{…}"
    return None


class Result(Mapping):
    """One answer: `r.thrust_n`, `r["thrust_n"]`, `r.to_dict()`. Nested objects are
    Results too; `list(r)` names the fields."""

    #: Fields shown first by `repr` (the rest follow, as many as fit).
    _headline: ClassVar[tuple[str, ...]] = ()

    def __init__(self, data: dict):
        object.__setattr__(self, "_data", data)

    def __getitem__(self, key: str) -> Any:
        return _wrap(self._data[key])

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self[name]
        except KeyError:
            raise AttributeError(
                f"{type(self).__name__} has no field {name!r}; it has: {', '.join(self._data)}"
            ) from None

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._data))

    def to_dict(self) -> dict:
        """A deep copy as plain dicts and lists (number arrays stay numpy arrays)."""
        return copy.deepcopy(self._data)

    def __repr__(self) -> str:
        keys = list(self._headline) + [k for k in self._data if k not in self._headline]
        parts = []
        for k in keys:
            if k not in self._data:
                continue
            s = _short(self._data[k])
            if s is not None:
                parts.append(f"{k}={s}")
            if len(parts) == 8:
                break
        more = len(self._data) - len(parts)
        tail = f", … {more} more" if more > 0 else ""
        return f"{type(self).__name__}({', '.join(parts)}{tail})"


class Headline(Result):
    """A vehicle at a glance: `mass_kg`, `span_m`, `reference_area_m2`, `mac_m`,
    `aspect_ratio`, `pack`, `drive`, `static_full_throttle`, `sea_level`."""

    _headline = ("name", "mass_kg", "span_m", "reference_area_m2", "aspect_ratio")


class CircuitPoint(Result):
    """The circuit at one operating point, every stage (`tailless propulsion --json`):
    `thrust_n`, `throttle`, `pack_current_a`, `pack_voltage_v`, `cell_voltage_v`,
    `motor_rpm`, `prop_rpm`, `electrical_power_w`, `shaft_power_w`, the losses, the
    efficiencies, `warnings`."""

    _headline = ("thrust_n", "throttle", "pack_current_a", "pack_voltage_v", "prop_rpm", "electrical_power_w")


class Sweep(Result):
    """The circuit over arrays: each stage's field an array, one entry a point; `ok`
    (bool array) marks the points solved, `skipped` lists (index, reason) of the others
    (their entries NaN)."""

    _headline = ()

    def __repr__(self) -> str:
        n = len(self._data["ok"])
        return f"Sweep({n} points, {int(np.sum(self._data['ok']))} solved; fields {', '.join(list(self._data)[:6])}, …)"


class Performance(Result):
    """Point performance (`tailless performance … --json`): `max_speed`, `stall`,
    `climb`, `ceiling`, `breguet`; each a Result (or one with `error`)."""


class MissionResult(Result):
    """A mission flown (`tailless mission --json`): `total_time_s`, `energy_wh`,
    `min_cell_voltage_v`, `max_pack_current_a`, `time_to_climb_s`, `steps`, `segments`,
    and `series` (each quantity an array over the recorded steps)."""

    _headline = ("total_time_s", "energy_wh", "min_cell_voltage_v", "max_pack_current_a", "time_to_climb_s", "steps")


class Progress(Result):
    """How far a flight has come: `finished`, `time_s`, `segment`, `segments`, `steps`."""

    _headline = ("finished", "time_s", "segment", "segments", "steps")


class Estimate(Result):
    """What the estimator knows after a sample: `state_of_charge`, `remaining_s`,
    `remaining_ah`, `remaining_wh`, the loiter and cruise times, `flags`, …"""

    _headline = ("time_s", "state_of_charge", "remaining_s", "remaining_ah", "loiter_remaining_s", "flags")


class Estimates(Result):
    """The estimator over many samples: each `Estimate` field an array, one entry a
    sample."""

    def __repr__(self) -> str:
        n = len(self._data["time_s"])
        return f"Estimates({n} samples; fields {', '.join(list(self._data)[:5])}, …)"


class Curve(Result):
    """A constant-current discharge: `current_a`, `capacity_ah` and `voltage_v` (arrays),
    `capacity_to_cutoff_ah`, `energy_wh`."""

    _headline = ("current_a", "capacity_to_cutoff_ah", "energy_wh")


class ChargeToCutoff(Result):
    """What a cell delivers to its cutoff: `charge_ah`, `energy_wh`, `time_s`, `note`."""

    _headline = ("current_a", "temperature_c", "charge_ah", "energy_wh", "time_s")


class PropellerMap(Result):
    """A propeller's map from its geometry (`tailless prop map --json`), with its `csv`."""


class StudyRecord(Result):
    """One case of a study (`tailless explore`'s record): `inputs`, `responses` (SI),
    `failure` (None, or the stage and reason), `seconds` by stage."""

    _headline = ("case",)

    @property
    def ok(self) -> bool:
        """Whether the whole chain ran."""
        return self._data.get("failure") is None
