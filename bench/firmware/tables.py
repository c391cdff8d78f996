#!/usr/bin/env python3
"""The tables of bench/firmware/run.sh (markdown), from count.py's results.

    tables.py --m4 rust-m4.json --m7 rust-m7.json --c-m4 casadi-m4.json --c-m7 casadi-m7.json

and, as its first step, `tables.py --states-header rust-m7.json OUT.h`: the KR500 states the
Rust image printed, as the C image's states.h (bit for bit).

Checks first that the CasADi C and dynsimp agree at the images' states (exit status 1 if
not): the C in double against `exact` on the Cortex-M7 (relative 1e-9), the C in float against
the C in double (f32 rounding: relative 1e-4 of the largest entry), dynsimp's simplified
functions against the C in double within their error bounds.
"""

import argparse
import json
import struct
import sys

CLOCK_MHZ = {"m4": 168, "m7": 480}
PAPER_PERIOD_US = 1200.0
FP_ARITHMETIC = ("vadd", "vmul", "vfma", "vmla", "vdiv", "vdiv_f64", "vsqrt", "vsqrt_f64", "vabs_vneg")


def words(tokens):
    values = []
    for t in tokens:
        if t == "none":
            values.append(None)
        elif t.startswith("f:"):
            values.append(struct.unpack(">f", bytes.fromhex(t[2:]))[0])
        elif t.startswith("d:"):
            values.append(struct.unpack(">d", bytes.fromhex(t[2:]))[0])
    return values


def outputs(result):
    """(function, state) -> values; function -> bound values; robot -> states."""
    outs, bounds, states = {}, {}, {}
    for line in result["lines"]:
        parts = line.split()
        if parts[0] == "out":
            outs[(parts[1], int(parts[2]))] = words(parts[3:])
        elif parts[0] == "bound":
            bounds[parts[1]] = words(parts[2:])
        elif parts[0] == "state":
            states.setdefault(parts[1], []).append(parts[3:])
    return outs, bounds, states


def states_header(result, path):
    _, _, states = outputs(result)
    kr500 = states["kr500"]
    rows = []
    for s in kr500:
        groups = [s[6 * g:6 * g + 6] for g in range(4)]
        rows.append("  {" + ", ".join("{" + ", ".join(f"0x{w[2:]}ull" for w in g) + "}" for g in groups) + "}")
    text = ("/* written by bench/firmware/tables.py: the KR500 states of the Rust image (q, qd, qdd,\n"
            " * tau), as the bits of doubles */\n#include <stdint.h>\n"
            f"#define KR500_STATES {len(kr500)}\n"
            "static const uint64_t KR500_STATE_BITS[KR500_STATES][4][6] = {\n" + ",\n".join(rows) + "\n};\n")
    with open(path, "w") as f:
        f.write(text)


# ---- agreement ------------------------------------------------------------------------------


class Checks:
    def __init__(self):
        self.rows = []
        self.failed = False

    def add(self, what, value, limit, unit):
        ok = value is not None and value <= limit
        self.failed |= not ok
        self.rows.append((what, value, limit, unit, ok))


def relative(a, b):
    if a is None or b is None or None in a or None in b:
        return None
    scale = max(abs(x) for x in b) or 1.0
    return max(abs(x - y) for x, y in zip(a, b)) / scale


def within_bound(a, b, bound):
    """Largest |a - b| / bound over the entries (bound 0: |a - b| must be tiny)."""
    if a is None or b is None or None in a or None in b:
        return None
    worst = 0.0
    for x, y, e in zip(a, b, bound):
        d = abs(x - y)
        scale = max(abs(y), 1.0)
        worst = max(worst, d / e if e > 0 else d / (1e-6 * scale) * 1e-3)
    return worst


def transpose6(m):
    return [m[6 * j + i] for i in range(6) for j in range(6)]


def agreement(rust4, rust7, c4, c7):
    r4, b4, _ = outputs(rust4)
    r7, b7, _ = outputs(rust7)
    o4, _, _ = outputs(c4)
    o7, _, _ = outputs(c7)
    checks = Checks()
    nstates = max(k for (_, k) in o7) + 1
    worst = {}

    def track(name, value):
        worst[name] = None if value is None or worst.get(name, 0.0) is None else max(worst.get(name, 0.0), value)

    for k in range(nstates):
        c_tau, c_mh, c_m = o7[("casadi::rnea", k)], o7[("casadi::crba_nle", k)], o7[("casadi::crba", k)]
        c_m_rows = transpose6(c_mh[:36]) + c_mh[36:]
        track("C double rnea vs exact::torque (M7), relative", relative(c_tau, r7[("kr500_exact_f64::torque", k)]))
        mh = r7[("kr500_exact_f64::mass_matrix_and_h_vector", k)]
        track("C double crba+nle vs exact::mass_matrix_and_h_vector (M7), relative", relative(c_m_rows, mh))
        track("C double aba vs exact::forward_dynamics (M7), relative",
              relative(o7[("casadi::aba", k)], r7[("kr500_exact_f64::forward_dynamics", k)]))
        track("C double gravity vs exact::gravity (M7), relative",
              relative(o7[("casadi::gravity", k)], r7[("kr500_exact_f64::gravity", k)]))
        track("C float rnea vs C double rnea, relative", relative(o4[("casadi::rnea", k)], c_tau))
        track("C float crba+nle vs C double, relative", relative(o4[("casadi::crba_nle", k)], c_mh))
        track("C float crba vs C double, relative", relative(o4[("casadi::crba", k)], c_m))
        track("f32::torque (M4F) vs C double rnea, in units of its bound",
              within_bound(r4[("kr500_f32::torque", k)], c_tau, b4["kr500_f32::torque"]))
        track("f32::mass_matrix (M4F) vs C double crba, in units of its bound",
              within_bound(sum(map(list, [r4[("kr500_f32::mass_matrix", k)]]), []), transpose6(c_m),
                           b4["kr500_f32::mass_matrix"]))
        track("f32::gravity (M4F) vs C double gravity, in units of its bound",
              within_bound(r4[("kr500_f32::gravity", k)], o7[("casadi::gravity", k)], b4["kr500_f32::gravity"]))
        track("torque (f64, M7) vs C double rnea, in units of its bound",
              within_bound(r7[("kr500_f64::torque", k)], c_tau, b7["kr500_f64::torque"]))
    limits = {"relative": 1e-9, "bound": 1.0}
    for name, value in worst.items():
        if name.startswith("C float"):
            checks.add(name, value, 1e-4, "")
        elif name.endswith("bound"):
            checks.add(name, value, limits["bound"], "")
        else:
            checks.add(name, value, limits["relative"], "")
    return checks, nstates


# ---- tables -----------------------------------------------------------------------------------


def index(result):
    return {(c["function"], c["input"]): c for c in result["cases"]}


def static_of(result, case):
    return result["static"].get(case["symbol"], {}) if case else {}


def fmt(x, digits=0):
    if x is None:
        return "—"
    if isinstance(x, float):
        return f"{x:,.{digits}f}".replace(",", " ")
    return f"{x:,}".replace(",", " ")


def kib(b):
    return "—" if b is None else f"{b / 1024:.1f} KiB"


def mix(case):
    c = case["classes"]
    g = lambda *k: sum(c.get(x, 0) for x in k)
    return (g(*FP_ARITHMETIC), g("vldr", "vldm"), g("vstr", "vstm"), g("vmov", "vmov_pair"),
            g("alu", "mul", "mla", "div"), g("load", "load_pair", "store", "store_pair"),
            g("load_multiple", "store_multiple", "pop_pc"), g("branch", "table_branch"))


def function_table(result, core, prefixes, title):
    idx = index(result)
    lines = [f"### {title}", "",
             "| function | instructions | cycles (model) | flash: code + kernel | flash with libm, soft float | stack: hot path | stack: worst path | FP arith | vldr/vldm | vstr/vstm | vmov | int ALU | ldr/str | ldm/stm/push/pop | branches |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for c in result["cases"]:
        if c["input"] != "box" or not c["function"].startswith(prefixes):
            continue
        s = static_of(result, c)
        lines.append(f"| `{c['function']}` | {fmt(c['instructions'])} | {fmt(c['cycles'][core])} | "
                     f"{fmt(s.get('flash_without_library'))} B | {fmt(s.get('flash'))} B | "
                     f"{fmt(s.get('stack_without_library'))} B | {fmt(s.get('stack'))} B | "
                     + " | ".join(fmt(x) for x in mix(c)) + " |")
    return lines


def side_by_side(rust, c, core, precision):
    idx, cidx = index(rust), index(c)
    p = f"kr500_{precision}"
    exact = "kr500_unsimplified_f32" if precision == "f32" else "kr500_exact_f64"
    rows = [
        ("rnea / torque", "casadi::rnea", [("simplified", f"{p}::torque"), ("exact", f"{exact}::torque"),
                                             ("harmonic (paper)", "kr500_harmonic_f64::torque"),
                                             ("budget 0.1 %", f"kr500_budget_0_1_{precision}::torque"),
                                             ("budget 1 %", f"kr500_budget_1_{precision}::torque"),
                                             ("budget 5 %", f"kr500_budget_5_{precision}::torque")]),
        ("crba / mass_matrix", "casadi::crba", [("simplified", f"{p}::mass_matrix"), ("exact", f"{exact}::mass_matrix"),
                                                ("harmonic (paper)", "kr500_harmonic_f64::mass_matrix")]),
        ("crba+nle / mass_matrix_and_h_vector", "casadi::crba_nle",
         [("simplified", f"{p}::mass_matrix_and_h_vector"), ("exact", f"{exact}::mass_matrix_and_h_vector"),
          ("harmonic (paper)", "kr500_harmonic_f64::mass_matrix_and_h_vector")]),
        ("aba / forward_dynamics", "casadi::aba", [("simplified", f"{p}::forward_dynamics"),
                                                   ("exact", "kr500_exact_f64::forward_dynamics")]),
        ("gravity", "casadi::gravity", [("simplified", f"{p}::gravity"), ("exact", "kr500_exact_f64::gravity"),
                                        ("harmonic (paper)", "kr500_harmonic_f64::gravity")]),
    ]
    lines = ["| function | code | instructions | cycles (model) | flash (with libm) | stack (worst path) | CasADi C / this (instructions) | instructions / exact's (saving) |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for what, cname, forms in rows:
        cc = cidx.get((cname, "box"))
        if cc:
            s = static_of(c, cc)
            lines.append(f"| {what} | CasADi C (`{cname[8:]}`) | {fmt(cc['instructions'])} | {fmt(cc['cycles'][core])} | "
                         f"{fmt(s.get('flash'))} B | {fmt(s.get('stack'))} B | 1.00× | |")
        ex = None
        for label, fname in forms:
            if label == "exact":
                ex = idx.get((fname, "box"))
        for label, fname in forms:
            r = idx.get((fname, "box"))
            if not r:
                continue
            s = static_of(rust, r)
            ratio = f"{cc['instructions'] / r['instructions']:.2f}×" if cc else "—"
            saving = ""
            if ex and r is not ex:
                ratio_ex = r["instructions"] / ex["instructions"]
                saving = f"{ratio_ex:.2f}× ({100 * (1 - ratio_ex):+.0f} %)"
            lines.append(f"| {what} | dynsimp {label} (`{fname}`) | {fmt(r['instructions'])} | {fmt(r['cycles'][core])} | "
                         f"{fmt(s.get('flash'))} B | {fmt(s.get('stack'))} B | {ratio} | {saving} |")
    return lines


def control_table(m4, m7):
    lines = ["| robot | core, precision | instructions | cycles (model) | time at clock | loop rate it allows | share of a 1.2 ms period |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: |"]
    for robot in ("kr500", "panda"):
        for result, core, prec in ((m4, "m4", "f32"), (m7, "m7", "f32"), (m7, "m7", "f64")):
            c = index(result).get((f"{robot}_{prec}::computed_torque", "box"))
            if not c:
                continue
            cyc = c["cycles"][core]
            us = cyc / CLOCK_MHZ[core]
            name = {"m4": "Cortex-M4F 168 MHz", "m7": "Cortex-M7 480 MHz"}[core]
            lines.append(f"| {robot} | {name}, {prec} | {fmt(c['instructions'])} | {fmt(cyc)} | {us:.2f} µs | "
                         f"{1000 / us:.0f} kHz | {100 * us / PAPER_PERIOD_US:.2f} % |")
    return lines


def worst_case_table(m4):
    idx = index(m4)
    lines = ["| f32 function (Cortex-M4F) | in the box | worst input | worst | worst / in box | soft double linked |",
             "| --- | ---: | --- | ---: | ---: | --- |"]
    worst_ratio = 0.0
    for c in m4["cases"]:
        if c["input"] != "box" or not c["function"].startswith("kr500_f32::") or c["function"].endswith("computed_torque"):
            continue
        others = [o for o in m4["cases"] if o["function"] == c["function"] and o["input"] != "box"]
        if not others:
            continue
        w = max(others, key=lambda o: o["instructions"])
        ratio = w["instructions"] / c["instructions"]
        worst_ratio = max(worst_ratio, ratio)
        soft = static_of(m4, c).get("soft_double_linked", [])
        lines.append(f"| `{c['function']}` | {fmt(c['instructions'])} | {w['input']} | {fmt(w['instructions'])} | "
                     f"{ratio:.2f}× | {', '.join(soft) if soft else 'none'} |")
    return lines, worst_ratio


def targets(m4, m7, c4, worst_ratio):
    i4, i7, ic = index(m4), index(m7), index(c4)
    t = i4[("kr500_f32::torque", "box")]
    s = static_of(m4, t)
    soft = s.get("soft_double_linked", [])
    rnea = ic[("casadi::rnea", "box")]["instructions"]
    crba_nle = ic[("casadi::crba_nle", "box")]["instructions"]
    mh = i4[("kr500_f32::mass_matrix_and_h_vector", "box")]["instructions"]
    b1 = i7[("kr500_budget_1_f64::torque", "box")]["instructions"]
    ex = i7[("kr500_exact_f64::torque", "box")]["instructions"]
    b1_32 = i4[("kr500_budget_1_f32::torque", "box")]["instructions"]
    ex_32 = i4[("kr500_unsimplified_f32::torque", "box")]["instructions"]
    t7 = i7[("kr500_f64::torque", "box")]["cycles"]["m7"]
    rows = [
        ("KR500 `f32::torque` on the M4F ≤ 800 cycles (model)", f"{fmt(t['cycles']['m4'])} cycles", t["cycles"]["m4"] <= 800),
        ("`torque` + kernel ≤ 3 KiB flash (libm's cold path aside)", f"{fmt(s['flash_without_library'])} B", s["flash_without_library"] <= 3072),
        ("`torque` stack ≤ 256 B (worst path, libm's cold path included)", f"{fmt(s['stack'])} B", s["stack"] <= 256),
        ("`torque` stack ≤ 256 B (hot path: libm's cold path aside)", f"{fmt(s['stack_without_library'])} B", s["stack_without_library"] <= 256),
        ("worst case ≤ 1.25× the in-box instructions (every KR500 f32 function)", f"{worst_ratio:.2f}×", worst_ratio <= 1.25),
        ("no soft double linked into `f32::torque`", ", ".join(soft) if soft else "none", not soft),
        ("≥ 2× fewer instructions than CasADi C `rnea` (M4F, f32)", f"{rnea / t['instructions']:.2f}×", rnea / t["instructions"] >= 2),
        ("≥ 2× fewer instructions than CasADi C `crba`+`nle` (M4F, f32)", f"{crba_nle / mh:.2f}×", crba_nle / mh >= 2),
        ("1 % budget's `torque` ≤ 0.85× `exact::torque` (M7, f64)", f"{b1 / ex:.2f}×", b1 / ex <= 0.85),
        ("the same in f32 on the M4F (against the unsimplified f32 `torque`)", f"{b1_32 / ex_32:.2f}×", b1_32 / ex_32 <= 0.85),
        ("M7 `f64` `torque` ≤ 1 500 cycles (model)", f"{fmt(t7)} cycles", t7 <= 1500),
    ]
    lines = ["| target | measured | |", "| --- | ---: | --- |"]
    for what, value, ok in rows:
        lines.append(f"| {what} | {value} | {'met' if ok else '**not met**'} |")
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--states-header", nargs=2, metavar=("RESULT", "OUT"))
    ap.add_argument("--m4")
    ap.add_argument("--m7")
    ap.add_argument("--c-m4")
    ap.add_argument("--c-m7")
    args = ap.parse_args()
    if args.states_header:
        states_header(json.load(open(args.states_header[0])), args.states_header[1])
        return
    m4, m7 = json.load(open(args.m4)), json.load(open(args.m7))
    c4, c7 = json.load(open(args.c_m4)), json.load(open(args.c_m7))
    checks, nstates = agreement(m4, m7, c4, c7)
    out = [f"## Agreement at the images' {nstates} KR500 states (before timing)", "",
           "| check | worst | limit | |", "| --- | ---: | ---: | --- |"]
    for what, value, limit, _, ok in checks.rows:
        out.append(f"| {what} | {'—' if value is None else f'{value:.2e}'} | {limit:g} | {'ok' if ok else '**FAILED**'} |")
    out += ["", "## Targets", ""]
    wc, worst_ratio = worst_case_table(m4)
    out += targets(m4, m7, c4, worst_ratio)
    out += ["", "## KR500 side by side with Pinocchio's CasADi-generated C", "",
            "### Cortex-M4F (mps2-an386), f32 (CasADi C: `casadi_real` float)", ""]
    out += side_by_side(m4, c4, "m4", "f32")
    out += ["", "### Cortex-M7 (mps2-an500), f64 (CasADi C: `casadi_real` double)", ""]
    out += side_by_side(m7, c7, "m7", "f64")
    out += ["", "## One computed-torque step: `mass_matrix_and_h_vector` + τ = M (q̈_d + Kp e + Kd ė) + H", ""]
    out += control_table(m4, m7)
    out += ["", "## Worst case (every joint angle NaN, ±inf, f32::MAX, 2^14, -2^20)", ""] + wc
    out += [""] + function_table(m4, "m4", ("kr500_f32::", "panda_f32::"), "Every function, Cortex-M4F, f32")
    out += [""] + function_table(m7, "m7", ("kr500_f64::", "kr500_exact_f64::", "kr500_harmonic_f64::", "panda_f64::"),
                                 "Every function, Cortex-M7, f64")
    out += [""] + function_table(m7, "m7", ("kr500_f32::", "panda_f32::"), "Every function, Cortex-M7, f32")
    print("\n".join(out))
    if checks.failed:
        print("\ntables.py: the CasADi C and dynsimp disagree (see the agreement table)", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
