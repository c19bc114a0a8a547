"""A short design study driven by scipy's optimiser: the ITU wing's aspect ratio and
sweep for the longest endurance with a static margin of at least 6 %, each design
through the whole table pipeline (geometry, packing, mass, real Xfoil and AVL, the
propeller map, the bundle, the endurance mission), as `tailless explore` runs a case.

    python python/examples/study_optimise.py [OUT_DIR] [--cli PATH_TO_TAILLESS]

With `--cli`, the best design is run again by `tailless explore` (a one-case study
around it) and both endurances are printed side by side: the same number."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

import tailless

ROOT = Path(__file__).resolve().parents[2]
AIRCRAFT = ROOT / "tables" / "itu-tailless" / "aircraft.toml"

STUDY = """name = "ITU aspect ratio and sweep (Python optimiser)"
aircraft = "{aircraft}"
[sampling]
method = "factorial"
levels = 1
[avl]
chordwise = 6
spanwise = 12
[tables]
polars = "to_stall"
[propeller]
diameter = "12 in"
pitch = "8 in"
[[variable]]
path = "aircraft.wing.target_aspect_ratio"
name = "aspect_ratio"
range = [{ar_lo}, {ar_hi}]
[[variable]]
path = "aircraft.wing.section[0].sweep"
name = "sweep"
range = [{sw_lo}, {sw_hi}]
unit = "deg"
"""


def study_file(path: Path, ar=(7.0, 10.0), sweep=(12.0, 20.0)) -> Path:
    path.write_text(STUDY.format(aircraft=AIRCRAFT, ar_lo=ar[0], ar_hi=ar[1], sw_lo=sweep[0], sw_hi=sweep[1]))
    return path


def main(out: str = "itu-study", cli: str = "") -> None:
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    study = tailless.Study(study_file(out_dir / "study.toml"), out_dir / "python", cache=out_dir / "cache")
    lows = np.array([v.low for v in study.variables()])
    highs = np.array([v.high for v in study.variables()])
    evaluations = []
    seen = {}

    def objective(x):
        # The optimiser comes back to a corner it was clipped to: each design runs once.
        key = tuple(np.round(x, 9))
        if key in seen:
            return seen[key]
        r = study.evaluate(list(x))
        endurance = r.responses.get("endurance_s", 0.0) if r.ok else 0.0
        margin = r.responses.get("static_margin", 0.0) if r.ok else 0.0
        # A design that fails, or is too little stable, is pushed away from.
        penalty = 0.0 if r.ok and margin >= 0.06 else 1e4 * (1.0 + max(0.0, 0.06 - margin))
        evaluations.append((x.copy(), endurance, margin, r.ok))
        print(f"  aspect ratio {x[0]:6.3f}  sweep {x[1]:6.3f}°  endurance {endurance:8.1f} s  "
              f"static margin {margin:6.4f}  {'ok' if r.ok else 'failed: ' + r.failure.stage}")
        seen[key] = -endurance + penalty
        return seen[key]

    baseline = np.clip(np.array(study.baseline()), lows, highs)
    print(f"start at the baseline: aspect ratio {baseline[0]:.3f}, sweep {baseline[1]:.3f}°")
    best = minimize(objective, baseline, method="Nelder-Mead", bounds=list(zip(lows, highs)),
                    options={"maxfev": 10, "xatol": 0.05, "fatol": 5.0,
                             "initial_simplex": [baseline, baseline + [0.8, 0.0], baseline + [0.0, 2.0]]})
    x, endurance, margin, _ = max((e for e in evaluations if e[3] and e[2] >= 0.06), key=lambda e: e[1])
    print(f"best of {len(evaluations)} designs: aspect ratio {x[0]:.3f}, sweep {x[1]:.3f}°: "
          f"endurance {endurance:.1f} s, static margin {margin:.4f} ({best.message})")
    if cli:
        # The CLI on a one-case study centred on the best design; Python evaluates the
        # very inputs the CLI's record gives.
        one = study_file(out_dir / "best.toml", ar=(x[0] - 0.25, x[0] + 0.25), sweep=(x[1] - 0.5, x[1] + 0.5))
        subprocess.run([cli, "explore", str(one), "-o", str(out_dir / "cli"), "--cache", str(out_dir / "cache"), "--json"],
                       check=True, capture_output=True, text=True)
        record = json.loads((out_dir / "cli" / "records.jsonl").read_text().splitlines()[0])
        inputs = [record["inputs"]["aspect_ratio"], record["inputs"]["sweep"]]
        mine = study.evaluate(inputs)
        print(f"at aspect ratio {inputs[0]:.4f}, sweep {inputs[1]:.4f}°: endurance "
              f"tailless explore {record['responses']['endurance_s']:.6f} s, Python {mine.responses['endurance_s']:.6f} s")
        if mine.responses.to_dict() != record["responses"]:
            sys.exit("the CLI and Python disagree")
        print("every response the same as the CLI's")


if __name__ == "__main__":
    args = sys.argv[1:]
    cli = ""
    if "--cli" in args:
        k = args.index("--cli")
        cli = args[k + 1]
        del args[k : k + 2]
    main(*args[:1], cli=cli)
