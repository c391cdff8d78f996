#!/usr/bin/env python3
"""Check that Pinocchio and dynsimp agree on M, H, G, forward dynamics and the regressor's
torque, and print the timing table.

Inputs (all in BUILD_DIR, written by run.sh):
  dynsimp_eval.json   `dynsimp eval ROBOT --states states.json --fields all` (exact model; the
                      states carry a torque, so it has `forward_dynamics` besides M, H, G; and
                      the regressor W with its parameter values W_values)
  states.json         those states (their qdd: forward dynamics at tau = M qdd + H gives it back)
  pin_check.json      M, H, tau, G, forward_dynamics (aba at the state's torque) and Y_pi
                      (computeJointTorqueRegressor times the bodies' dynamic parameters) from
                      Pinocchio C++ at the same states (timing.cpp)
  casadi_check.json   the same from the CasADi-generated C (optional)
  pin_timing.json     Pinocchio C++ ns per call (timing.cpp)
  casadi_timing.json  CasADi-generated C ns per call (optional)
  casadi_ops.json     its operation counts (optional)
and criterion's results under CRITERION_DIR (target/criterion): every
<dir>/new/benchmark.json + estimates.json newer than --since (the stamp run.sh touched
before `cargo bench`), whose group starts with the robot's name.

Writes BUILD_DIR/results.json and BUILD_DIR/table.md, prints the table. Exits 1 if the
agreement check fails (after printing everything).
"""
import argparse
import json
import os
import re
import sys


def load(path):
    with open(path) as f:
        return json.load(f)


def flat(x):
    return [v for row in x for v in (row if isinstance(row, list) else [row])]


def max_rel_diff(ref, other, keys=("M", "H")):
    """Largest |a - b| / max|ref| over states (per state and quantity), and largest |a - b|."""
    worst_rel, worst_abs = 0.0, 0.0
    for key in keys:
        for r, o in zip(ref, other):
            a, b = flat(r[key]), flat(o[key])
            if len(a) != len(b):
                raise SystemExit(f"compare.py: {key} sizes differ ({len(a)} vs {len(b)})")
            scale = max(abs(x) for x in a) or 1.0
            d = max(abs(x - y) for x, y in zip(a, b))
            worst_abs = max(worst_abs, d)
            worst_rel = max(worst_rel, d / scale)
    return worst_rel, worst_abs


def criterion_results(root, robot, since):
    """{(function, form): ns} of the benches run after `since` for this robot."""
    found = {}
    others = []
    if not os.path.isdir(root):
        return found, others
    for dirpath, _dirs, files in os.walk(root):
        if os.path.basename(dirpath) != "new" or "estimates.json" not in files:
            continue
        est_path = os.path.join(dirpath, "estimates.json")
        if since is not None and os.path.getmtime(est_path) < since:
            continue
        # the median, like the C++ side's median of rounds: robust to the bursts of other
        # jobs on a shared machine, which pull a mean up
        ns = load(est_path)["median"]["point_estimate"]
        bench_json = os.path.join(dirpath, "benchmark.json")
        if os.path.exists(bench_json):
            b = load(bench_json)
            group, func = b.get("group_id") or "", b.get("function_id") or ""
            full_id = b.get("full_id") or f"{group}/{func}"
        else:
            rel = os.path.relpath(os.path.dirname(dirpath), root)
            group, _, func = rel.rpartition(os.sep)
            full_id = rel
        if group.startswith(robot + "/") and func:
            found[(group[len(robot) + 1:], func)] = ns
        else:
            others.append((full_id, ns))
    return found, others


def parse_header_ops(path):
    """Operation counts stated in the generated module's header comment (tolerant)."""
    ops = {}
    if not os.path.exists(path):
        return ops
    label = None
    with open(path) as f:
        for line in f:
            if not line.startswith("//"):
                break
            m = re.match(r"//\s*(?:([A-Za-z][\w ]*?)\s+)?ops:\s*(.*)", line)
            if m:
                label = m.group(1).strip().lower() if m.group(1) else "simplified"
                rest = m.group(2)
            elif label is not None and re.match(r"//\s{4,}\w", line):
                rest = line[2:]
            else:
                label = None
                continue
            # one function a line, or several on one line ("regressor ops: regressor 433 mul,
            # ..., regressor_reduced 345 mul, ...")
            for m2 in re.finditer(r"(\w+)\s+(\d+)\s*mul,\s*(\d+)\s*add(?:\s*\((\d+) pairs as fma\))?"
                                  r"(?:,\s*(\d+)\s*sincos)?", rest):
                ops[(label, m2.group(1))] = (int(m2.group(2)), int(m2.group(3)), int(m2.group(5) or 0),
                                             int(m2.group(4) or 0))
    return ops


def fmt(x, digits=0):
    if x is None:
        return "—"
    return f"{x:.{digits}f}"


def md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    for r in rows:
        out.append("| " + " | ".join(r) + " |")
    return "\n".join(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", required=True)
    ap.add_argument("--robot", required=True, help="robot name (criterion group prefix)")
    ap.add_argument("--criterion-dir", required=True)
    ap.add_argument("--since", help="stamp file: only criterion results newer than it")
    ap.add_argument("--no-criterion", action="store_true", help="Pinocchio only")
    ap.add_argument("--generated", help="the checked-in generated module (for its operation counts)")
    ap.add_argument("--tolerance", type=float, default=1e-9)
    ap.add_argument("--machine", default="")
    args = ap.parse_args()
    b = args.build_dir
    ok = True
    results = {"machine": args.machine}

    # --- 1. agreement -------------------------------------------------------------------
    dyn = load(os.path.join(b, "dynsimp_eval.json"))
    checks = [("Pinocchio C++", "pin_check.json")]
    if os.path.exists(os.path.join(b, "casadi_check.json")):
        checks.append(("Pinocchio via CasADi C", "casadi_check.json"))
    print(f"\n== Agreement with `dynsimp eval` (exact model) at {len(dyn)} states, tolerance {args.tolerance:g} relative ==")
    # Pinocchio's aba knows no friction: with friction, dynsimp's forward dynamics
    # M⁻¹ (tau − H − F_fr) is not what aba(q, q̇, tau) computes, so it is not compared.
    friction = any(any(x != 0.0 for x in st.get("friction") or []) for st in dyn)
    quantities = [("M and H", ("M", "H"), "M+H"), ("G", ("G",), "G"),
                  ("forward dynamics vs aba", ("forward_dynamics",), "forward_dynamics")]
    results["agreement"] = {}
    for name, file in checks:
        other = load(os.path.join(b, file))
        n = min(len(dyn), len(other))
        entry = {"states": n}
        for label, keys, tag in quantities:
            missing = [k for k in keys if any(k not in st for st in dyn[:n] + other[:n])]
            if tag == "forward_dynamics" and friction:
                print(f"  {name:24s} {label}: not compared (the robot has friction, aba has none)")
                entry[tag] = {"skipped": "friction"}
                continue
            if missing or n == 0:
                why = f"no {', '.join(missing)} in {file} or dynsimp_eval.json" if missing else "no state"
                print(f"  {name:24s} {label}: not compared ({why})")
                entry[tag] = {"skipped": why}
                if tag == "M+H":
                    ok = False  # M and H were always checked: their absence is a failure
                continue
            rel, ab = max_rel_diff(dyn[:n], other[:n], keys)
            passed = rel <= args.tolerance
            ok &= passed
            entry[tag] = {"max_rel": rel, "max_abs": ab, "passed": passed}
            if tag == "M+H":  # the keys of earlier results.json files
                entry.update({"max_rel": rel, "max_abs": ab, "passed": passed})
            print(f"  {name:24s} {label + ':':25s} max |diff| / max|entry| {rel:.3e}   (max |diff| {ab:.3e})   "
                  f"{'OK' if passed else 'FAILED'}")
        results["agreement"][name] = entry
    # The regressors' torques: Pinocchio C++'s Y pi against rnea + friction of dynsimp (its
    # `tau`), and dynsimp's W chi against Pinocchio C++'s rnea + dynsimp's friction. (Their
    # column spaces are compared in eq1.py, with numpy.)
    pin_check = load(os.path.join(b, "pin_check.json"))
    n = min(len(dyn), len(pin_check))

    def fric(st):
        return st.get("friction") or [0.0] * len(st["tau"])

    def rel_vec(ref, got):
        scale = max(abs(x) for x in ref) or 1.0
        d = max(abs(x - y) for x, y in zip(ref, got))
        return d / scale, d

    regressor_checks = []
    if n and all("Y_pi" in st for st in pin_check[:n]):
        regressor_checks.append((
            "Pinocchio C++", "regressor Y pi vs tau:",
            [(rel_vec([t - f for t, f in zip(d["tau"], fric(d))], p["Y_pi"])) for d, p in zip(dyn, pin_check)]))
    else:
        print(f"  {'Pinocchio C++':24s} regressor: not compared (no Y_pi in pin_check.json)")
    if n and all("W" in st and "W_values" in st for st in dyn[:n]):
        def w_chi(d):
            return [sum(w * c for w, c in zip(row, d["W_values"])) for row in d["W"]]
        regressor_checks.append((
            "dynsimp eval", "W chi vs rnea + friction:",
            [rel_vec([t + f for t, f in zip(p["tau"], fric(d))], w_chi(d)) for d, p in zip(dyn, pin_check)]))
    else:
        print(f"  {'dynsimp eval':24s} regressor: not compared (no W, W_values in dynsimp_eval.json)")
        ok = False
    for name, label, per_state in regressor_checks:
        rel = max(r for r, _ in per_state[:n])
        ab = max(a for _, a in per_state[:n])
        passed = rel <= args.tolerance
        ok &= passed
        results["agreement"].setdefault(name, {})["regressor"] = {"max_rel": rel, "max_abs": ab, "passed": passed}
        print(f"  {name:24s} {label:25s} max |diff| / max|entry| {rel:.3e}   (max |diff| {ab:.3e})   "
              f"{'OK' if passed else 'FAILED'}")

    # Not a check, a reading aid: the torque of each state is M qdd + H of the same exact
    # model, so its forward dynamics should give the state's qdd back.
    states_json = os.path.join(b, "states.json")
    if os.path.exists(states_json) and not friction and all("forward_dynamics" in st for st in dyn):
        sts = load(states_json)[: len(dyn)]
        rel = max((max(abs(x - y) for x, y in zip(st["qdd"], d["forward_dynamics"]))
                   / (max(abs(x) for x in st["qdd"]) or 1.0)) for st, d in zip(sts, dyn)) if sts else 0.0
        results["agreement"]["dynsimp forward_dynamics vs the states' qdd"] = {"max_rel": rel}
        print(f"  (dynsimp eval's forward_dynamics at tau = M qdd + H gives qdd back to {rel:.1e} relative)")

    # --- 2. timings ---------------------------------------------------------------------
    pin = load(os.path.join(b, "pin_timing.json"))["ns_per_call"]
    cas = {}
    if os.path.exists(os.path.join(b, "casadi_timing.json")):
        cas = load(os.path.join(b, "casadi_timing.json"))["ns_per_call"]
    cas_ops = {}
    if os.path.exists(os.path.join(b, "casadi_ops.json")):
        cas_ops = load(os.path.join(b, "casadi_ops.json"))["functions"]
    since = os.path.getmtime(args.since) if args.since and os.path.exists(args.since) else None
    crit, others = ({}, []) if args.no_criterion else criterion_results(args.criterion_dir, args.robot, since)
    hdr_ops = parse_header_ops(args.generated) if args.generated else {}
    results.update({"pinocchio": pin, "casadi": cas, "casadi_ops": cas_ops,
                    "dynsimp": {f"{f}/{form}": ns for (f, form), ns in crit.items()}})

    lines = []
    # dynsimp
    forms = []
    for (_f, form) in crit:
        if form not in forms:
            forms.append(form)
    order = {"simplified": 0, "simplified_f32": 1, "with_params": 2, "full": 9, "reduced": 10}
    forms.sort(key=lambda f: (order.get(f, 5) if not f.startswith("numeric") else 20, f))
    funcs = ["mass_matrix", "h_vector", "mass_matrix+h_vector", "torque", "gravity", "forward_dynamics",
             "regressor"]
    extra_funcs = sorted({f for (f, _form) in crit} - set(funcs))
    funcs += extra_funcs

    def mh(form):
        v = crit.get(("mass_matrix+h_vector", form))
        if v is None and ("mass_matrix", form) in crit and ("h_vector", form) in crit:
            v = crit[("mass_matrix", form)] + crit[("h_vector", form)]
        return v

    if crit:
        lines.append("dynsimp, criterion (median ns per call):")
        lines.append("")
        rows = []
        for form in forms:
            row = [form]
            for f in funcs:
                v = crit.get((f, form))
                if v is None and f == "mass_matrix+h_vector" and mh(form) is not None:
                    row.append(f"{mh(form):.1f} (sum)")
                else:
                    row.append(fmt(v, 1))
            rows.append(row)
        lines.append(md_table(["form"] + funcs, rows))
    elif args.no_criterion:
        lines.append("dynsimp: criterion benchmark skipped (NO_CRITERION).")
    else:
        lines.append("dynsimp: no criterion result for this run under "
                     f"{args.criterion_dir} (group prefix `{args.robot}/`).")
        if others:
            lines.append("Found instead: " + ", ".join(f"{i} {ns:.1f} ns" for i, ns in sorted(others)))
    lines.append("")

    # Pinocchio
    lines.append("Pinocchio (median ns per call over rounds; min in parentheses):")
    lines.append("")

    def t(d, k):
        return f"{d[k]['median']:.1f} ({d[k]['min']:.1f})" if k in d else "—"

    def ops(name):
        o = cas_ops.get(name)
        return f"{o['operations']} ({o['sin_cos']} sin/cos)" if o else "—"

    rows = [["C++ (`crba`, `aba` LOCAL convention)", t(pin, "crba"), t(pin, "nle"), t(pin, "crba+nle"),
             t(pin, "rnea"), t(pin, "aba"), t(pin, "gravity"), t(pin, "regressor"), "—"],
            ["C++ (`crba`, `aba` WORLD convention)", t(pin, "crba_world"), "—", "—", "—", t(pin, "aba_world"),
             "—", "—", "—"]]
    if cas:
        rows.append(["CasADi-generated C (`crba`+`nle` in one function; `aba` LOCAL)", t(cas, "casadi_crba"), "—",
                     t(cas, "casadi_crba+nle"), t(cas, "casadi_rnea"), t(cas, "casadi_aba"),
                     t(cas, "casadi_gravity"), "—",
                     f"crba {ops('pin_crba')}; crba+nle {ops('pin_crba_nle')}; rnea {ops('pin_rnea')}; "
                     f"aba {ops('pin_aba')}; gravity {ops('pin_gravity')}"])
    lines.append(md_table(["variant", "crba", "nle", "crba+nle", "rnea", "aba", "computeGeneralizedGravity",
                           "computeJointTorqueRegressor", "operations"], rows))
    lines.append("")

    # operations of dynsimp's generated code (its header)
    if hdr_ops:
        lines.append("dynsimp generated code, operations (from the generated module's header):")
        lines.append("")
        rows = [[lab, fn, str(m), str(a), str(s), str(m + a), str(f), str(m + a - f)]
                for (lab, fn), (m, a, s, f) in hdr_ops.items()]
        lines.append(md_table(["header line", "function", "mul", "add", "sincos", "mul+add", "as fma",
                               "instructions (fma build)"], rows))
        lines.append("")

    # ratios
    if crit:
        lines.append("Ratios, Pinocchio / dynsimp (> 1: dynsimp faster):")
        lines.append("")
        header = ["dynsimp form", "C++ crba+nle / M+H", "C++ rnea / torque", "C++ crba / M", "C++ nle / H",
                  "C++ aba / forward_dynamics", "C++ gravity / gravity", "C++ regressor / regressor"]
        if cas:
            header += ["CasADi crba+nle / M+H", "CasADi rnea / torque", "CasADi aba / forward_dynamics",
                       "CasADi gravity / gravity"]
        rows = []
        ratios = {}

        def ratio(p, d):
            return p / d if (p is not None and d) else None

        pm = lambda d, k: d[k]["median"] if k in d else None
        for form in forms:
            r = {
                "cpp_crba+nle/M+H": ratio(pm(pin, "crba+nle"), mh(form)),
                "cpp_rnea/torque": ratio(pm(pin, "rnea"), crit.get(("torque", form))),
                "cpp_crba/M": ratio(pm(pin, "crba"), crit.get(("mass_matrix", form))),
                "cpp_nle/H": ratio(pm(pin, "nle"), crit.get(("h_vector", form))),
                "cpp_aba/forward_dynamics": ratio(pm(pin, "aba"), crit.get(("forward_dynamics", form))),
                "cpp_gravity/gravity": ratio(pm(pin, "gravity"), crit.get(("gravity", form))),
                "cpp_regressor/regressor": ratio(pm(pin, "regressor"), crit.get(("regressor", form))),
            }
            if cas:
                r["casadi_crba+nle/M+H"] = ratio(pm(cas, "casadi_crba+nle"), mh(form))
                r["casadi_rnea/torque"] = ratio(pm(cas, "casadi_rnea"), crit.get(("torque", form)))
                r["casadi_aba/forward_dynamics"] = ratio(pm(cas, "casadi_aba"), crit.get(("forward_dynamics", form)))
                r["casadi_gravity/gravity"] = ratio(pm(cas, "casadi_gravity"), crit.get(("gravity", form)))
            ratios[form] = r
            rows.append([form] + [fmt(v, 2) for v in r.values()])
        results["ratios"] = ratios
        lines.append(md_table(header, rows))
        lines.append("")

        # The regressor's target, against Pinocchio C++ (medians; a reading, not a check):
        # `regressor` (every column) at least 5x computeJointTorqueRegressor
        rows = []
        results["targets"] = {}
        for label, form, want in [("regressor (exact, every column)", "exact", 5.0),
                                  ("regressor_reduced", "reduced", None)]:
            v = ratios.get(form, {}).get("cpp_regressor/regressor")
            met = None if (v is None or want is None) else v >= want
            verdict = "—" if met is None else ("met" if met else f"NOT met ({v / want:.2f} of it)")
            results["targets"][label] = {"ratio": v, "wanted": want, "met": met}
            rows.append([label, f"≥ {want:g}×" if want else "(reading)", fmt(v, 2), verdict])
        lines.append("Target, Pinocchio C++ computeJointTorqueRegressor / dynsimp (medians):")
        lines.append("")
        lines.append(md_table(["dynsimp function", "wanted", "ratio", "verdict"], rows))
        lines.append("")

        # The speed targets against the CasADi-generated C (medians; a reading, not a check)
        if cas:
            targets = [("forward dynamics, simplified (top level)", "simplified", "casadi_aba/forward_dynamics", 2.0),
                       ("forward dynamics, exact", "exact", "casadi_aba/forward_dynamics", 1.0),
                       ("gravity, simplified (top level)", "simplified", "casadi_gravity/gravity", 2.0)]
            rows = []
            for label, form, key, want in targets:
                v = ratios.get(form, {}).get(key)
                verdict = "—" if v is None else ("met" if v >= want else "NOT met")
                results["targets"][label] = {"ratio": v, "wanted": want, "met": None if v is None else v >= want}
                rows.append([label, f"≥ {want:g}×", fmt(v, 2), verdict])
            lines.append("Targets, CasADi-generated C / dynsimp (medians):")
            lines.append("")
            lines.append(md_table(["dynsimp function", "wanted", "ratio", "verdict"], rows))
            lines.append("")

    table = "\n".join(lines)
    print("\n== Timings ==" + (f" ({args.machine})" if args.machine else "") + "\n")
    print(table)
    with open(os.path.join(b, "table.md"), "w") as f:
        f.write(table + "\n")
    with open(os.path.join(b, "results.json"), "w") as f:
        json.dump(results, f, indent=2)
    print(f"(written: {os.path.join(b, 'table.md')}, {os.path.join(b, 'results.json')})")
    if not ok:
        print("compare.py: Pinocchio and dynsimp DISAGREE beyond the tolerance (or M, H were not compared)",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
