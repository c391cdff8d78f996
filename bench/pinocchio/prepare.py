#!/usr/bin/env python3
"""Write the inputs of the Pinocchio timing program from dynsimp's parsed robot model.

Reads the JSON of `dynsimp model ROBOT --json` (joints in radians/metres, gravity, Khalil
standard inertial parameters) and the robot file's [workspace] box, and writes into OUT_DIR:

  model.txt         the robot as plain numbers, read by timing.cpp:
                      line 1: nq gx gy gz
                      then one line per moving joint j:
                      alpha d theta_offset r  M MX MY MZ  XX XY XZ YY YZ ZZ
                    (Khalil modified DH; standard parameters about O_j in frame j,
                    XY = -int xy dm, i.e. tensor entries)
  states.txt        N states drawn uniformly from the workspace box, one per line:
                    q[nq] qd[nq] qdd[nq] tau[nq]   (radians, rad/s, rad/s^2, N m)
  states.json       the same states in dynsimp's `eval --states` format (first NCHECK only),
                    with their `tau`, so that `eval` prints `forward_dynamics` as well

The torque of each state is the inverse dynamics of the state, tau = M(q) qdd + H(q, qd), of
dynsimp's exact model (`dynsimp eval` on all N states, the `tau` it prints): a
torque the robot actually needs, so forward dynamics at (q, qd, tau) gives back about qdd.
The same numbers (repr, round-tripping) go to states.txt, which the timing programs read,
and to states.json, which `dynsimp eval` reads for the agreement check: both sides solve
for the same tau.

Only the standard library is used (tomllib needs Python >= 3.11).
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tomllib


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model-json", required=True, help="output of `dynsimp model ROBOT --json`")
    ap.add_argument("--robot", required=True, help="the robot TOML (for its [workspace] box)")
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--n", type=int, default=1024, help="number of timing states")
    ap.add_argument("--ncheck", type=int, default=16, help="states checked against dynsimp eval")
    ap.add_argument("--seed", type=int, default=20140708)
    ap.add_argument("--dynsimp", required=True,
                    help="the dynsimp binary: its `eval` gives each state's torque M qdd + H")
    args = ap.parse_args()

    with open(args.model_json) as f:
        model = json.load(f)
    with open(args.robot, "rb") as f:
        robot = tomllib.load(f)

    joints = model["joints"]
    sp = model["standard_parameters"]
    moving = []
    for j in joints:
        if j["sigma"] == 2:
            continue  # fixed (tool) frame: no inertia of its own in the robot file, no joint
        if j["sigma"] != 0:
            sys.exit(f"prepare.py: joint {j['name']}: only revolute joints are supported (sigma = {j['sigma']})")
        moving.append(j)
    nq = len(moving)
    if nq != model["dof"]:
        sys.exit(f"prepare.py: {nq} revolute joints but dof = {model['dof']}")
    # A moving frame is a link only if its parent is the previous moving frame: the KR500 is
    # a simple open chain (no fixed frame between two moving ones); refuse anything else.
    names = [j["name"] for j in joints]
    if any(j["sigma"] == 2 for j in joints[: names.index(moving[-1]["name"])]):
        sys.exit("prepare.py: a fixed frame between moving joints is not supported")

    g = model["gravity"]
    lines = [f"{nq} {g[0]!r} {g[1]!r} {g[2]!r}"]
    for i, j in enumerate(moving, start=1):
        p = lambda k: float(sp.get(f"{k}{i}", 0.0))
        vals = [j["alpha"], j["d"], j["theta"], j["r"],
                p("M"), p("MX"), p("MY"), p("MZ"),
                p("XX"), p("XY"), p("XZ"), p("YY"), p("YZ"), p("ZZ")]
        lines.append(" ".join(repr(float(v)) for v in vals))
        if float(sp.get(f"Ia{i}", 0.0)) != 0.0:
            sys.exit(f"prepare.py: rotor inertia Ia{i} is not modelled here")
    with open(f"{args.out_dir}/model.txt", "w") as f:
        f.write("\n".join(lines) + "\n")

    # The workspace box: angles in the robot file's unit; velocity/acceleration [-v, v].
    ws = robot["workspace"]
    unit = ws.get("angle_unit", robot.get("angle_unit", "rad"))
    scale = math.pi / 180.0 if unit == "deg" else 1.0

    def sym(v):
        return [(-x * scale, x * scale) if not isinstance(x, list) else (x[0] * scale, x[1] * scale) for x in v]

    qbox = [(a * scale, b * scale) for a, b in ws["position"]]
    vbox = sym(ws["velocity"])
    abox = sym(ws["acceleration"])
    for name, box in (("position", qbox), ("velocity", vbox), ("acceleration", abox)):
        if len(box) != nq:
            sys.exit(f"prepare.py: [workspace].{name} has {len(box)} entries, want {nq}")

    rng = random.Random(args.seed)
    states = []
    for _ in range(args.n):
        q = [rng.uniform(a, b) for a, b in qbox]
        qd = [rng.uniform(a, b) for a, b in vbox]
        qdd = [rng.uniform(a, b) for a, b in abox]
        states.append((q, qd, qdd))
    taus = inverse_dynamics(args.dynsimp, args.robot, args.out_dir, states, nq)
    with open(f"{args.out_dir}/states.txt", "w") as f:
        for (q, qd, qdd), tau in zip(states, taus):
            f.write(" ".join(repr(x) for x in q + qd + qdd + tau) + "\n")
    with open(f"{args.out_dir}/states.json", "w") as f:
        json.dump([{"q": q, "qd": qd, "qdd": qdd, "tau": tau}
                   for (q, qd, qdd), tau in zip(states[: args.ncheck], taus)], f)
    print(f"prepare.py: {nq} joints, {args.n} states ({args.ncheck} checked) -> {args.out_dir}")
    return 0


def inverse_dynamics(dynsimp, robot, out_dir, states, nq):
    """tau = M qdd + H of dynsimp's exact model at every state (`dynsimp eval`), as floats."""
    path = os.path.join(out_dir, "states_all.json")
    with open(path, "w") as f:
        json.dump([{"q": q, "qd": qd, "qdd": qdd} for q, qd, qdd in states], f)
    run = subprocess.run([dynsimp, "eval", robot, "--states", path], capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"prepare.py: `{dynsimp} eval` failed (exit {run.returncode}):\n{run.stderr}")
    out = json.loads(run.stdout)
    if len(out) != len(states):
        sys.exit(f"prepare.py: `dynsimp eval` returned {len(out)} results for {len(states)} states")
    taus = [[float(x) for x in r["tau"]] for r in out]
    bad = [k for k, t in enumerate(taus) if len(t) != nq or not all(math.isfinite(x) for x in t)]
    if bad:
        sys.exit(f"prepare.py: `dynsimp eval` gave no finite torque of {nq} joints at state {bad[0]}")
    os.remove(path)
    return taus


if __name__ == "__main__":
    sys.exit(main())
