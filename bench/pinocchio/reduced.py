#!/usr/bin/env python3
"""By hand: dynsimp's frozen-joint import against Pinocchio's reduced model of the same URDF.

    bench/pinocchio/.venv/bin/python bench/pinocchio/reduced.py [codegen/tests/data/two_arms_gripper.toml]

(the virtual environment is the one run.sh sets up, with the `pin` package). Reads the robot
TOML's [urdf] file, freeze and lock (angle_unit "rad", length_unit "m"), locks the same
joints in Pinocchio (`buildReducedModel`, the mimic finger at its mimic position, as the TOML
documents), evaluates M and H = nonLinearEffects at random states of the chain, and compares
them with `dynsimp eval` at the same states. Exits 1 beyond 1e-9 relative.
"""
import json
import os
import subprocess
import sys
import tempfile
import tomllib

import numpy as np
import pinocchio as pin

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def pinocchio_urdf(urdf):
    """The URDF with each link that shares a joint's name renamed (`l1` -> `l1_link`):
    legal URDF, but buildReducedModel then finds two frames of that name and stops. Link
    names do not enter the dynamics."""
    import re
    text = open(urdf).read()
    joints = set(re.findall(r'<joint\s+name="([^"]+)"', text))
    links = set(re.findall(r'<link\s+name="([^"]+)"', text))
    for name in sorted(joints & links):
        text = re.sub(r'(<link\s+name=|link=)"%s"' % re.escape(name), r'\1"%s_link"' % name, text)
    fd, path = tempfile.mkstemp(suffix=".urdf")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    return path


def main():
    robot_toml = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        ROOT, "codegen", "tests", "data", "two_arms_gripper.toml")
    with open(robot_toml, "rb") as f:
        spec = tomllib.load(f)
    assert spec["angle_unit"] == "rad" and spec["length_unit"] == "m", "SI files only"
    urdf = os.path.join(os.path.dirname(robot_toml), spec["urdf"]["file"])
    locks = {name: 0.0 for name in spec["urdf"].get("freeze", [])}
    locks.update(spec["urdf"].get("lock", {}))

    model = pin.buildModelFromUrdf(pinocchio_urdf(urdf))
    # Pinocchio's URDF parser treats a mimic joint as an independent one: lock it at
    # multiplier * leader + offset, as dynsimp does
    import xml.etree.ElementTree as ET
    for joint in ET.parse(urdf).getroot().iter("joint"):
        mimic = joint.find("mimic")
        if mimic is not None and joint.get("name") in locks:
            leader = locks.get(mimic.get("joint"), 0.0)
            locks[joint.get("name")] = (float(mimic.get("multiplier", "1")) * leader
                                        + float(mimic.get("offset", "0")))
    q0 = pin.neutral(model)
    ids = []
    for name, value in locks.items():
        jid = model.getJointId(name)
        ids.append(jid)
        q0[model.joints[jid].idx_q] = value
    reduced = pin.buildReducedModel(model, ids, q0)
    data = reduced.createData()

    rng = np.random.default_rng(18)
    states = []
    for _ in range(100):
        q = rng.uniform(-2.0, 2.0, reduced.nq)
        qd = rng.uniform(-2.0, 2.0, reduced.nv)
        states.append({"q": q.tolist(), "qd": qd.tolist()})
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "states.json")
        with open(path, "w") as f:
            json.dump(states, f)
        out = subprocess.run(
            ["cargo", "run", "--release", "-q", "-p", "dynsimp-codegen", "--bin", "dynsimp",
             "--", "eval", robot_toml, "--states", path],
            cwd=ROOT, check=True, capture_output=True, text=True).stdout
    ours = json.loads(out)
    worst = 0.0
    for s, e in zip(states, ours):
        q, qd = np.array(s["q"]), np.array(s["qd"])
        m = pin.crba(reduced, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        h = pin.nonLinearEffects(reduced, data, q, qd)
        for ref, got in ((m, np.array(e["M"])), (h, np.array(e["H"]))):
            worst = max(worst, np.abs(ref - got).max() / max(np.abs(ref).max(), 1.0))
    print(f"{robot_toml}: {reduced.nq} joints, largest relative difference {worst:.2e}")
    sys.exit(0 if worst < 1e-9 else 1)


if __name__ == "__main__":
    main()
