#!/usr/bin/env python3
"""The derivative rows of the comparison: agreement of the derivatives and their timing.

Inputs (in BUILD_DIR, written by run.sh):
  derivatives_check.json         Pinocchio C++ (derivatives.cpp) at the first NCHECK states:
                                 computeRNEADerivatives' dtau_dq, dtau_dv,
                                 computeGeneralizedGravityDerivatives' dg_dq, and
                                 computeABADerivatives' ddq_dq, ddq_dv, Minv (at the state's tau)
  casadi_derivatives_check.json  the same from the CasADi-generated C of the Jacobians of the
                                 traced rnea, gravity and aba (optional)
  derivatives_timing.json, casadi_derivatives_timing.json, casadi_derivatives_ops.json
and, with --dynsimp FILE, dynsimp's values at the same states: a JSON list, one object a
state, as `dynsimp eval --fields all` prints them: `dtau_dq`, `dtau_dqd`, `dG_dq`, `dqdd_dq`,
`dqdd_dqd`, `M_inv`, every matrix row-major with row = output and column = input. dynsimp's ∂Γ/∂q̇ includes the viscous friction FV (on the
diagonal); Pinocchio has no friction, so FV (read from the robot file) is subtracted before
the comparison, and for a robot with friction the forward dynamics is not compared.

The measure is max |Δ| / max |entry| per state and matrix; the script exits 1 above
--tolerance (1e-12). With criterion results (as compare.py reads them) for the groups
`torque_derivatives`, `forward_dynamics_derivatives` and `gravity_derivative`, it prints
dynsimp's times beside Pinocchio's and the CasADi C's, and the ratios. Writes
BUILD_DIR/derivatives_results.json and BUILD_DIR/derivatives_table.md.
"""
import argparse
import json
import os
import sys
import tomllib

from compare import criterion_results, fmt, load, md_table

# (key in the C++ / CasADi checks, what it is, dynsimp's (field, index))
MATRICES = [
    ("dtau_dq", "∂Γ/∂q", ("dtau_dq", None)),
    ("dtau_dv", "∂Γ/∂q̇", ("dtau_dqd", None)),
    ("dg_dq", "∂G/∂q", ("dG_dq", None)),
    ("ddq_dq", "∂q̈/∂q", ("dqdd_dq", None)),
    ("ddq_dv", "∂q̈/∂q̇", ("dqdd_dqd", None)),
    ("Minv", "M⁻¹", ("M_inv", None)),
]
FORWARD = {"ddq_dq", "ddq_dv", "Minv"}


def viscous_friction(robot_file, n):
    """FV of the robot file's [friction] table (zeros without one), and whether it has any."""
    with open(robot_file, "rb") as f:
        table = tomllib.load(f).get("friction") or {}
    fv = list(table.get("FV") or [0.0] * n)
    has = any(any(x != 0.0 for x in table.get(k) or []) for k in ("FV", "FS", "OFF"))
    return fv, has


def dynsimp_matrix(state, field, index):
    value = state[field]
    return value if index is None else value[index]


def rel_diff(a, b):
    fa = [x for row in a for x in row]
    fb = [x for row in b for x in row]
    if len(fa) != len(fb):
        raise SystemExit(f"derivatives.py: sizes differ ({len(fa)} vs {len(fb)})")
    scale = max(max(abs(x) for x in fa), max(abs(x) for x in fb)) or 1.0
    return max(abs(x - y) for x, y in zip(fa, fb)) / scale


def compare(name_a, a_states, name_b, b_states, keys, tolerance, b_of=None):
    """Worst relative difference per matrix; prints a line per matrix."""
    out, ok = {}, True
    for key, label, dyn in MATRICES:
        if key not in keys:
            continue
        worst = 0.0
        for sa, sb in zip(a_states, b_states):
            mb = b_of(sb, key, dyn) if b_of else sb[key]
            worst = max(worst, rel_diff(sa[key], mb))
        good = worst <= tolerance
        ok &= good
        out[key] = worst
        print(f"  {name_a} vs {name_b} {label:8s}: max relative difference {worst:.2e}"
              f"{'' if good else '  ** above ' + format(tolerance, '.0e') + ' **'}")
    return out, ok


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", required=True)
    ap.add_argument("--robot", required=True, help="robot name (criterion group prefix)")
    ap.add_argument("--robot-file", required=True, help="the robot's TOML (for its friction)")
    ap.add_argument("--dynsimp", help="dynsimp's derivatives at the checked states (JSON, see above)")
    ap.add_argument("--criterion-dir")
    ap.add_argument("--since", help="stamp file: only criterion results newer than it")
    ap.add_argument("--tolerance", type=float, default=1e-12)
    ap.add_argument("--machine", default="")
    args = ap.parse_args()
    b = args.build_dir
    pin = load(os.path.join(b, "derivatives_check.json"))
    n = len(pin[0]["dtau_dq"])
    fv, has_friction = viscous_friction(args.robot_file, n)
    keys = [k for k, _, _ in MATRICES if not (has_friction and k in FORWARD)]
    results = {"machine": args.machine, "robot": args.robot, "agreement": {}, "ns_per_call": {}}
    ok = True

    print(f"Agreement of the derivatives at {len(pin)} states (max |Δ| / max |entry|, per state and matrix)")
    if has_friction:
        print("  the robot has friction: FV is taken off dynsimp's ∂Γ/∂q̇, and the forward dynamics' "
              "derivatives are not compared (aba has no friction)")
    cas_path = os.path.join(b, "casadi_derivatives_check.json")
    cas = load(cas_path) if os.path.exists(cas_path) else None
    if cas is not None:
        r, good = compare("Pinocchio C++", pin, "CasADi C", cas, keys, args.tolerance)
        results["agreement"]["pinocchio_vs_casadi"] = r
        ok &= good

    def without_friction(state, key, dyn):
        m = [row[:] for row in dynsimp_matrix(state, *dyn)]
        if key == "dtau_dv":
            for i in range(n):
                m[i][i] -= fv[i]
        return m

    if args.dynsimp:
        dyn = load(args.dynsimp)
        if len(dyn) < len(pin):
            raise SystemExit(f"derivatives.py: {args.dynsimp} has {len(dyn)} states, {len(pin)} are checked")
        for other, states in [("Pinocchio C++", pin), ("CasADi C", cas)]:
            if states is None:
                continue
            r, good = compare(other, states, "dynsimp", dyn, keys, args.tolerance, without_friction)
            results["agreement"][f"{other.split()[0].lower()}_vs_dynsimp"] = r
            ok &= good
    else:
        print("  dynsimp: no --dynsimp values given, compared Pinocchio's two evaluations only")

    # timing, in ns per call (medians; minima in parentheses for the C/C++ sides)
    rows = []
    pin_t = load(os.path.join(b, "derivatives_timing.json"))["ns_per_call"]
    cas_t_path = os.path.join(b, "casadi_derivatives_timing.json")
    cas_t = load(cas_t_path)["ns_per_call"] if os.path.exists(cas_t_path) else {}
    found = {}
    if args.criterion_dir:
        since = os.path.getmtime(args.since) if args.since and os.path.exists(args.since) else None
        found, _ = criterion_results(args.criterion_dir, args.robot, since)
    for function, pin_key, cas_key in [
        ("torque_derivatives", "rnea_derivatives", "casadi_rnea_derivatives"),
        ("forward_dynamics_derivatives", "aba_derivatives", "casadi_aba_derivatives"),
        ("gravity_derivative", "gravity_derivatives", "casadi_gravity_derivatives"),
    ]:
        p, c = pin_t.get(pin_key), cas_t.get(cas_key)
        forms = sorted((form, ns) for (group, form), ns in found.items() if group == function)
        results["ns_per_call"][function] = {"pinocchio": p, "casadi": c, "dynsimp": dict(forms)}
        cell = lambda t: f"{t['median']:.1f} ({t['min']:.1f})" if t else "—"
        for form, ns in forms or [("—", None)]:
            rows.append([function, cell(p), cell(c), form, fmt(ns, 1),
                         fmt(p["median"] / ns, 1) + "×" if p and ns else "—",
                         fmt(c["median"] / ns, 1) + "×" if c and ns else "—"])
    header = ["function", "Pinocchio C++", "CasADi C", "dynsimp form", "dynsimp", "Pinocchio / dynsimp",
              "CasADi / dynsimp"]
    table = md_table(header, rows)
    print("\nDerivatives, ns per call (median, minimum in parentheses)")
    print(table)
    ops_path = os.path.join(b, "casadi_derivatives_ops.json")
    if os.path.exists(ops_path):
        ops = load(ops_path)["functions"]
        print("CasADi operations: " + ", ".join(f"{k} {v['operations']}" for k, v in ops.items()))
        results["casadi_operations"] = ops
    with open(os.path.join(b, "derivatives_table.md"), "w") as f:
        f.write(table + "\n")
    with open(os.path.join(b, "derivatives_results.json"), "w") as f:
        json.dump(results, f, indent=2)
    if not ok:
        print(f"derivatives.py: the derivatives disagree above {args.tolerance:.0e}", file=sys.stderr)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
