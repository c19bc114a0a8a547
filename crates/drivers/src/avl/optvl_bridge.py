"""tailless's bridge to AVL through optvl (the real AVL Fortran with a Python API).

Reads one JSON request on stdin, runs every case in this one process on the same .avl
and .mass files an `avl` executable would read, and prints one JSON object on stdout.
A case that fails says why in its "error" field; the others still run.

With --serve it stays open for many designs: one request per line (with "dir", the
directory its files are in), one reply per line, until stdin closes. Each design gets a
fresh solver: optvl loads a private copy of AVL's library per solver and never unloads
it (about 7 MB each), so the caller restarts the server every so many designs.

Forces on the trailing legs of the horseshoe vortices are included, as the stock AVL 3.40
executable's defaults have it (LTRFORCE = .TRUE.); optvl would leave them out, which
changes the lateral derivatives (Clb) and the Dutch roll.
"""
import json
import math
import sys


def finite(x):
    x = float(x)
    if not math.isfinite(x):
        raise ValueError("non-finite result (not converged)")
    return x


def strip_spans(solver, get):
    """Index ranges of the strips of each surface that is not a YDUPLICATE image.

    They are fixed by the geometry, so they are found once per solver: optvl's
    get_strip_forces finds them again for each of its 25 arrays, which took longer
    than the solve itself (half the bridge's time on a 6 x 12 lattice).
    """
    names = solver.surface_names
    counts = get("SURF_I", "NJ")[: len(names)]
    spans, start = [], 0
    for name, n in zip(names, counts):
        if "YDUP" not in name:
            spans.append((start, start + int(n)))
        start += int(n)
    return spans


def strip_rows(get, spans):
    """[y of the leading edge (m), chord (m), cl, width (m)] of each strip."""
    y = get("STRP_R", "RLE")[:, 1]
    chord = get("STRP_R", "CHORD")
    cl = get("STRP_R", "CLSTRP")
    width = get("STRP_R", "WSTRIP")
    return [
        [float(y[j]), float(chord[j]), float(cl[j]), float(width[j])]
        for a, b in spans
        for j in range(a, b)
    ]


def fortran_reader(solver):
    """optvl's get_avl_fort_arr, with the common blocks looked up once.

    The result getters (get_variable, get_control_deflection, get_control_stab_derivs)
    re-read the reference data and decode the control names from Fortran characters on
    every call; every read of the bridge goes through this, so each case reads each
    value it sends once.
    """
    blocks = {}

    def get(block, var, slicer=None):
        b = blocks.get(block)
        if b is None:
            b = blocks[block] = getattr(solver.avl, block.upper())
        val = getattr(b, var.upper())
        val = val.ravel(order="F").reshape(val.shape[::-1], order="C")
        if slicer is not None:
            val = val[slicer]
        if val.size == 1 and val.shape == ():
            val = val.flatten()[0]
        return val

    return get


def results(solver, get, controls):
    """What get_total_forces, get_stab_derivs, get_control_stab_derivs, the controls'
    deflections and α and β (degrees) give, by the same reads."""
    forces = {k: get(*a)[()] for k, a in solver.case_var_to_fort_var.items()}
    derivs = {k: get(*a)[()] for k, a in solver.case_stab_derivs_to_fort_var.items()}
    span = slice(0, len(controls))
    for key, a in solver.case_derivs_to_fort_var.items():
        for name, v in zip(controls, get(*a, slicer=span)):
            derivs[f"d{key}/d{name}"] = v[()]
    dtr = get("CASE_R", "DTR")
    delcon = get("CASE_R", "DELCON")
    angles = (get("CASE_R", "ALFA") / dtr, get("CASE_R", "BETA") / dtr)
    return forces, derivs, {n: delcon[i] for i, n in enumerate(controls)}, angles


def solve(req):
    import optvl
    from optvl import OVLSolver

    solver = OVLSolver(geo_file=req["geometry"], mass_file=req.get("mass"))
    solver.set_avl_fort_arr("PLOT_L", "LTRFORCE", True)
    controls = list(solver.get_control_names())
    get = fortran_reader(solver)
    spans = strip_spans(solver, get)
    out = {
        "optvl_version": getattr(optvl, "__version__", "unknown"),
        "trailing_legs": bool(get("PLOT_L", "LTRFORCE")),
        "controls": controls,
        "cases": [],
    }
    for case in req["cases"]:
        try:
            solver.set_trim_condition("velocity", float(case["velocity"]))
            solver.set_trim_condition("dens", float(case["density"]))
            if case["kind"] == "trim":
                bank = float(case.get("bank_deg", 0.0))
                # AVL's C1: level flight, banked; its rates follow from bank, V and g.
                solver.set_trim_condition("bankAng", bank)
                solver.set_constraint("alpha", "CL", float(case["cl"]))
                if bank != 0.0:
                    # No rudder on a flying wing: yaw is balanced by sideslip.
                    solver.set_constraint("beta", "Cn", 0.0)
                if "elevon" in controls:
                    solver.set_constraint("elevon", "Cm", 0.0)
                if "aileron" in controls:
                    solver.set_constraint("aileron", "Cl", 0.0)
            else:
                solver.set_constraint("alpha", "alpha", float(case["alpha_deg"]))
                for name in controls:
                    solver.set_constraint(name, name, float(case.get("controls", {}).get(name, 0.0)))
            solver.execute_run()
            f, d, deflections, (alpha, beta) = results(solver, get, controls)
            strips = strip_rows(get, spans)
            res = {
                "name": case.get("name", ""),
                "beta_deg": finite(beta),
                "alpha_deg": finite(alpha),
                "cl": finite(f["CL"]),
                "cdi": finite(f["CDi"]),
                "cdff": finite(f["CDff"]),
                "cm": finite(f["Cm"]),
                "e": finite(f.get("e", 0.0)) if math.isfinite(float(f.get("e", 0.0))) else 0.0,
                "controls": {n: finite(v) for n, v in deflections.items()},
                "xnp_m": finite(d["neutral point"]),
                "static_margin": finite(d["static margin"]),
                "derivatives": {k: float(v) for k, v in d.items() if math.isfinite(float(v))},
                "strips": strips,
            }
            if case.get("eigen"):
                solver.execute_eigen_mode_calc()
                # Each eigenvalue with its vector's magnitudes (AVL's state order
                # u w q theta v p r phi x y z psi), so modes can be named by their states.
                vals = solver.get_eigenvalues()
                vecs = solver.get_eigenvectors()
                res["eigen"] = [
                    [float(z.real), float(z.imag), [float(abs(c)) for c in v]]
                    for z, v in zip(vals, vecs)
                ]
            out["cases"].append(res)
        except Exception as e:  # one case's failure is reported, not fatal
            out["cases"].append({"name": case.get("name", ""), "error": str(e)})
    return out


def main():
    json.dump(solve(json.load(sys.stdin)), sys.stdout)


def serve():
    import os

    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            req = json.loads(line)
            os.chdir(req["dir"])
            out = solve(req)
        except Exception as e:  # the design fails, the server goes on
            out = {"error": f"{type(e).__name__}: {e}"}
        sys.stdout.write(json.dumps(out) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    if sys.argv[1:] == ["--serve"]:
        serve()
    else:
        main()
