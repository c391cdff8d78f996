#!/usr/bin/env python3
"""Eq. (1) beyond M and H: dynsimp's `eval` against Pinocchio's Python bindings.

    python eq1.py --dynsimp PATH/TO/dynsimp --robot robots/puma560.toml [--n 50]
                  [--seed 20140708] [--work-dir DIR] [--no-snap]

(`python` with the `pin` package, e.g. bench/pinocchio/.venv/bin/python after run.sh, or a
venv made with `python3 -m venv V && V/bin/pip install pin==4.1.0`; Python >= 3.11.)

1. `dynsimp model ROBOT --json` gives the parsed robot. A DH robot's Pinocchio model is built
   from it alone, as model.hpp builds it: one z-axis joint per moving frame, placed at
   RotX(alpha) TransX(d) RotZ(theta) TransZ(r) (fixed frames folded into what follows), the
   Khalil standard parameters (about O_j, frame j, XY = -int xy dm) moved to the centre of
   mass, the rotor inertias Ia as Pinocchio's `armature` (M_jj += Ia_j: what Ia does in
   dynsimp's kinetic energy). The chain's last frame is the tool frame: an OP_FRAME on its
   joint (identity placement when the last frame is a moving one).
   A URDF robot's frames have no DH row in that JSON (alpha, d, theta, r are null), and the
   JSON carries no friction, so the geometry comes from Pinocchio's own URDF parser; the
   bodies' inertias are then replaced by the JSON's standard parameters (turned from
   dynsimp's joint frame, whose z is the joint axis, into the URDF link frame; the check
   "body inertias" says how far they were from Pinocchio's own). Placement rotations within
   1e-9 of a quarter turn are snapped to it, as dynsimp's loader snaps `1.57079632679` to
   pi/2 (its notes list each one); --no-snap keeps them as written (the UR5 then differs by
   about 1e-11 relative, 1e-10 in forward dynamics). The tool frame is the tip link's frame.
   Friction F = FV qd + FS sign(qd) + OFF (sign(0) = 0) is read from the robot file's
   [friction] (for a URDF, <dynamics damping friction>, replaced per coefficient by the TOML).
2. N states are drawn uniformly from the [workspace] box (as prepare.py reads it; for a URDF
   the position and velocity ranges default to its <limit>s), each with torques
   tau = rnea(q, qd, qdd') + F(qd) for a second random qdd' of the box, written to
   WORK_DIR/states.json, and `dynsimp eval ROBOT --states` is run on them.
3. At each state, with rel(a, b) = max|a - b| / max|a| (a = Pinocchio):
     M         pin.crba (symmetrised)           H     pin.nonLinearEffects
     friction  F(qd) by hand                    tau   pin.rnea(q, qd, qdd) + F(qd)
     G         pin.computeGeneralizedGravity    C     pin.computeCoriolisMatrix
     C         Christoffel symbols from Pinocchio's dM/dq (computeRNEADerivatives, g = 0)
     J         pin.computeFrameJacobian(..., LOCAL_WORLD_ALIGNED), 6 x n, linear rows first
     J_tool    the same, LOCAL
     forward_dynamics  pin.aba(q, qd, tau - F(qd))
     W         the regressor of `eval` (columns W_columns, values W_values): W chi against
               pin.rnea + F(qd); its friction columns against qd_j, sign(qd_j), 1 in row j (and
               times their chi against F(qd) when the robot has friction)
   and, over all states stacked, the column spaces of W's inertial columns (W_rigid) and of
   Y = pin.computeJointTorqueRegressor (plus a column qdd_j e_j per joint with armature,
   which rnea adds and Y leaves out): least squares Y ~ W_rigid K and W_rigid ~ Y L, the
   residual of each column relative to its norm (zero columns of Y skipped), and the ranks of
   Y, W_rigid and [Y W_rigid], which must agree. Frames need not match: a change of frame
   only regroups the parameters. Pinocchio alone: Y pi = rnea, pi = toDynamicParameters of
   every body (+ armature qdd). Further properties: C qd + G = H (dynsimp), Mdot - 2C
   skew-symmetric for both C's (Mdot = sum_k dM/dq_k qd_k from Pinocchio's derivatives;
   measure max|N + N^T| / max|Mdot|),
   aba(q, qd, tau - F) = qdd' (Pinocchio alone). Prints one row per check with the worst
   state; exits 1 if any exceeds 1e-9 (2 on a usage or setup error). For a failed check it
   tries the usual convention slips (rows swapped, other reference frame, transpose, sign)
   and says which one, if any, matches. WORK_DIR also gets model.json, eval.json and
   eq1.json (the table as JSON).
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
TOL = 1e-9


class SetupError(Exception):
    pass


# ------------------------------------------------------------------------------------------
# Geometry helpers

def snapped_cos_sin(a):
    """cos, sin of a DH angle, exact 0 / +-1 at multiples of pi/2 (as model.hpp does)."""
    c, s = math.cos(a), math.sin(a)
    vals = []
    for v in (c, s):
        if abs(v) < 1e-12:
            v = 0.0
        elif abs(abs(v) - 1.0) < 1e-12:
            v = math.copysign(1.0, v)
        vals.append(v)
    return vals


def rot_x(a):
    c, s = snapped_cos_sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a):
    c, s = snapped_cos_sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a):
    c, s = snapped_cos_sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def khalil_placement(alpha, d, theta, r):
    """RotX(alpha) TransX(d) RotZ(theta) TransZ(r) as an SE3 (the joint motion comes after:
    RotZ(q) or TransZ(q) commutes with RotZ(theta) TransZ(r))."""
    ra, rt = rot_x(alpha), rot_z(theta)
    rot = ra @ rt
    trans = np.array([d, 0.0, 0.0]) + ra @ np.array([0.0, 0.0, r])
    return pin.SE3(rot, trans)


def axis_alignment(axis):
    """dynsimp's rotation taking local z to a URDF joint axis (docs/robot-format.md, Frames):
    none for +z, RotX(pi) for -z, RotY(+-pi/2) for +-x, RotX(-+pi/2) for +-y, else
    RotZ(azimuth) RotY(angle from z). Axes within 1e-5 rad of a coordinate axis count as it
    (dynsimp's quarter-turn snapping)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    for k in range(3):
        for sign in (1.0, -1.0):
            e = np.zeros(3)
            e[k] = sign
            if math.acos(max(-1.0, min(1.0, float(a @ e)))) < 1e-5:
                if k == 2:
                    return np.eye(3) if sign > 0 else rot_x(math.pi)
                if k == 0:
                    return rot_y(sign * math.pi / 2)
                return rot_x(-sign * math.pi / 2)
    theta = math.acos(max(-1.0, min(1.0, a[2])))
    phi = math.atan2(a[1], a[0])
    return rot_z(phi) @ rot_y(theta)


# ------------------------------------------------------------------------------------------
# Inertia

def standard_link(sp, i):
    """Khalil's standard parameters of moving link i (1-based) from the JSON:
    (mass, first moment m c, tensor about O_i, Ia)."""
    def p(name):
        return float(sp.get(f"{name}{i}", 0.0))
    m = p("M")
    mc = np.array([p("MX"), p("MY"), p("MZ")])
    xx, xy, xz, yy, yz, zz = (p(k) for k in ("XX", "XY", "XZ", "YY", "YZ", "ZZ"))
    io = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return m, mc, io, p("Ia")


def spatial_inertia(m, mc, io):
    """Pinocchio's Inertia (mass, centre of mass, tensor about it) from the parameters about
    the frame origin: parallel-axis theorem back to the centre of mass."""
    if m == 0.0:
        if np.any(mc != 0.0):
            raise SetupError("a link with zero mass and a non-zero first moment")
        return pin.Inertia(0.0, np.zeros(3), io)
    c = mc / m
    ic = io - m * ((c @ c) * np.eye(3) - np.outer(c, c))
    return pin.Inertia(m, c, ic)


def inertia_about_origin(inertia):
    """(m, m c, I_O) of a Pinocchio Inertia, for comparing two bodies."""
    m = inertia.mass
    c = np.array(inertia.lever)
    io = np.array(inertia.inertia) + m * ((c @ c) * np.eye(3) - np.outer(c, c))
    return m, m * c, io


# ------------------------------------------------------------------------------------------
# The robot file: workspace box, friction

def box_ranges(spec, kinds, urdf_limits=None):
    """Position, velocity, acceleration ranges in SI, one (lo, hi) per joint."""
    ws = spec["workspace"]
    unit = ws.get("angle_unit", spec.get("angle_unit", "rad"))
    ascale = math.pi / 180.0 if unit == "deg" else 1.0
    lscale = 1e-3 if spec.get("length_unit", "m") == "mm" else 1.0
    scales = [ascale if k == 0 else lscale for k in kinds]
    n = len(kinds)

    def ranges(key, symmetric_ok):
        if key not in ws:
            if urdf_limits is None:
                raise SetupError(f"[workspace].{key} is missing")
            return urdf_limits[key]
        v = ws[key]
        if len(v) != n:
            raise SetupError(f"[workspace].{key} has {len(v)} entries, want {n}")
        out = []
        for x, s in zip(v, scales):
            if isinstance(x, list):
                out.append((x[0] * s, x[1] * s))
            elif symmetric_ok:
                out.append((-x * s, x * s))
            else:
                raise SetupError(f"[workspace].{key}: want [lo, hi] pairs")
        return out

    return ranges("position", False), ranges("velocity", True), ranges("acceleration", True)


def friction_coefficients(spec, n, urdf_defaults=None):
    """(FV, FS, OFF) arrays; None if all zero (dynsimp then has no friction)."""
    fv, fs, off = (np.zeros(n) for _ in range(3))
    if urdf_defaults is not None:
        fv = np.array([d[0] for d in urdf_defaults], float)
        fs = np.array([d[1] for d in urdf_defaults], float)
    table = spec.get("friction", {})
    out = {"FV": fv, "FS": fs, "OFF": off}
    for key in out:
        if key in table:
            if len(table[key]) != n:
                raise SetupError(f"[friction].{key} has {len(table[key])} values, want {n}")
            out[key] = np.array(table[key], float)
    bp = spec.get("base_parameters", {})
    for key in out:
        for j in range(n):
            if f"{key}{j + 1}" in bp:
                out[key][j] = float(bp[f"{key}{j + 1}"])
    if not any(np.any(v != 0.0) for v in out.values()):
        return None
    return out["FV"], out["FS"], out["OFF"]


def friction_torque(coeffs, qd):
    if coeffs is None:
        return np.zeros(len(qd))
    fv, fs, off = coeffs
    return fv * qd + fs * np.sign(qd) + off


# ------------------------------------------------------------------------------------------
# The Pinocchio model

class Robot:
    """The Pinocchio model, the tool frame's id, the box and the friction of one robot."""

    def __init__(self, model, tool_frame, tool_name, kinds, box, friction, how, extra_checks):
        self.model = model
        self.tool_frame = tool_frame
        self.tool_name = tool_name
        self.kinds = kinds
        self.box = box
        self.friction = friction
        self.how = how
        self.extra_checks = extra_checks  # [(name, what, worst rel, None)] from building the model

    def pin_q(self, q):
        """Joint coordinates as Pinocchio's configuration vector (cos, sin for a continuous
        joint, whose Pinocchio joint has nq = 2)."""
        out = []
        for jid in range(1, self.model.njoints):
            jm = self.model.joints[jid]
            x = q[jm.idx_v]
            if jm.nq == 1:
                out.append(x)
            elif jm.nq == 2 and jm.nv == 1:
                out.extend([math.cos(x), math.sin(x)])
            else:
                raise SetupError(f"joint {self.model.names[jid]}: unsupported ({jm.shortname()})")
        return np.array(out)


def build_dh(mj, spec):
    sp = mj.get("standard_parameters")
    if sp is None:
        raise SetupError("the robot gives [base_parameters] only: no standard parameters to build a Pinocchio model from")
    model = pin.Model()
    model.name = mj["robot"]
    model.gravity = pin.Motion(np.array(mj["gravity"], float), np.zeros(3))
    parent = 0
    pending = pin.SE3.Identity()
    kinds, armature = [], []
    for fr in mj["joints"]:
        row = [fr[k] for k in ("alpha", "d", "theta", "r")]
        if any(v is None for v in row):
            raise SetupError(f"frame {fr['name']}: no DH row in the JSON")
        placement = pending * khalil_placement(*row)
        if fr["sigma"] == 2:
            pending = placement
            continue
        if fr["sigma"] == 0:
            joint = pin.JointModelRZ()
        elif fr["sigma"] == 1:
            joint = pin.JointModelPZ()
        else:
            raise SetupError(f"frame {fr['name']}: sigma = {fr['sigma']}")
        parent = model.addJoint(parent, joint, placement, f"joint_{fr['name']}")
        kinds.append(fr["sigma"])
        m, mc, io, ia = standard_link(sp, len(kinds))
        model.appendBodyToJoint(parent, spatial_inertia(m, mc, io), pin.SE3.Identity())
        armature.append(ia)
        pending = pin.SE3.Identity()
    model.armature = np.array(armature)
    last = mj["joints"][-1]
    # the tool frame: the chain's last frame, fixed (pending) or the last moving frame itself
    tool = model.addFrame(pin.Frame(f"tool_{last['name']}", parent, pending, pin.FrameType.OP_FRAME))
    box = box_ranges(spec, kinds)
    friction = friction_coefficients(spec, len(kinds))
    return Robot(model, tool, last["name"], kinds, box, friction,
                 "DH rows and standard parameters of the JSON", [])


def snap_quarter_turn_rotation(se3):
    """The placement with its rotation made an exact signed permutation when every entry is
    within 1e-9 of 0 or +-1 (a quarter-turn rpy written as 1.57079632679); else unchanged.
    Returns (placement, changed)."""
    r = np.array(se3.rotation)
    near = np.round(r)
    if np.abs(r - near).max() < 1e-9 and np.any(r != near):
        return pin.SE3(near, np.array(se3.translation)), True
    return se3, False


def build_urdf(mj, spec, robot_path, snap=True):
    u = spec["urdf"]
    if u.get("freeze") or u.get("lock"):
        raise SetupError("[urdf] freeze/lock: not supported here (see reduced.py for that check)")
    sp = mj.get("standard_parameters")
    if sp is None:
        raise SetupError("no standard parameters in the JSON")
    urdf = os.path.join(os.path.dirname(os.path.abspath(robot_path)), u["file"])
    model = pin.buildModelFromUrdf(urdf)
    # dynsimp snaps quarter turns (its notes list each one) unless the file says not to; do
    # the same to the joint and frame placements, so that both models are the same numbers
    snapped = 0
    if snap and u.get("snap_quarter_turns", True):
        for j in range(1, model.njoints):
            model.jointPlacements[j], changed = snap_quarter_turn_rotation(model.jointPlacements[j])
            snapped += changed
        for i in range(len(model.frames)):
            f = model.frames[i]
            f.placement, changed = snap_quarter_turn_rotation(f.placement)
            model.frames[i] = f
            snapped += changed
    model.gravity = pin.Motion(np.array(mj["gravity"], float), np.zeros(3))
    moving = [fr for fr in mj["joints"] if fr["sigma"] != 2]
    names = [model.names[j] for j in range(1, model.njoints)]
    if names != [fr["name"] for fr in moving]:
        raise SetupError(f"Pinocchio's URDF joints {names} are not dynsimp's chain {[fr['name'] for fr in moving]}")
    xml_joints = {j.get("name"): j for j in ET.parse(urdf).getroot().iter("joint")}
    kinds, limits_q, limits_v, fric = [], [], [], []
    worst = 0.0
    for i, fr in enumerate(moving, start=1):
        xj = xml_joints[fr["name"]]
        kind = xj.get("type")
        kinds.append(1 if kind == "prismatic" else 0)
        ax = xj.find("axis")
        axis = [float(x) for x in ax.get("xyz").split()] if ax is not None else [1.0, 0.0, 0.0]
        lim = xj.find("limit")
        if kind == "continuous":
            limits_q.append((-math.pi, math.pi))
        else:
            limits_q.append((float(lim.get("lower", "0")), float(lim.get("upper", "0"))))
        v = float(lim.get("velocity")) if lim is not None and lim.get("velocity") else 0.0
        limits_v.append((-v, v))
        dyn = xj.find("dynamics")
        fric.append((float(dyn.get("damping", "0")) if dyn is not None else 0.0,
                     float(dyn.get("friction", "0")) if dyn is not None else 0.0))
        # dynsimp's frame i is the URDF link frame turned by the axis alignment R: the same
        # origin, so the JSON's parameters go into the link frame as R I R^T, R m c
        r = axis_alignment(axis)
        m, mc, io, ia = standard_link(sp, i)
        mine = spatial_inertia(m, r @ mc, r @ io @ r.T)
        theirs = model.inertias[i]
        a, b = inertia_about_origin(theirs), inertia_about_origin(mine)
        scale = max(abs(a[0]), np.abs(a[1]).max(), np.abs(a[2]).max(), 1e-300)
        worst = max(worst, max(abs(a[0] - b[0]), np.abs(a[1] - b[1]).max(), np.abs(a[2] - b[2]).max()) / scale)
        model.inertias[i] = mine
        model.armature[i - 1] = ia
    last = mj["joints"][-1]
    if last["sigma"] == 2:
        if not model.existFrame(last["name"]):
            raise SetupError(f"no Pinocchio frame for the tip link {last['name']}")
        tool = model.getFrameId(last["name"])
    else:
        # the tip is the last moving joint's child link: dynsimp's last frame is that joint's
        # frame after the axis alignment
        r = axis_alignment(axis)
        tool = model.addFrame(pin.Frame(f"tool_{last['name']}", model.njoints - 1,
                                        pin.SE3(r, np.zeros(3)), pin.FrameType.OP_FRAME))
    box = box_ranges(spec, kinds, {"position": limits_q, "velocity": limits_v})
    friction = friction_coefficients(spec, len(kinds), fric)
    extra = [("body inertias", "URDF (Pinocchio's parser) vs JSON standard parameters", worst, None)]
    how = ("geometry from Pinocchio's URDF parser (the JSON has no DH rows for a URDF), "
           f"{snapped} placement rotations snapped to quarter turns as dynsimp's loader does, "
           "inertias from the JSON")
    return Robot(model, tool, last["name"], kinds, box, friction, how, extra)


# ------------------------------------------------------------------------------------------
# Comparison

def rel(ref, got):
    ref, got = np.asarray(ref, float), np.asarray(got, float)
    if ref.shape != got.shape:
        return math.inf
    d = np.abs(ref - got).max()
    s = np.abs(ref).max()
    if s == 0.0:
        return 0.0 if d == 0.0 else math.inf
    return d / s


def slips(ref, got, alt):
    """Convention slips that would explain a mismatch: the first that matches, or None."""
    ref, got = np.asarray(ref, float), np.asarray(got, float)
    tries = [("sign flipped", -ref)]
    if ref.ndim == 2 and ref.shape[0] == ref.shape[1]:
        tries.append(("transposed", ref.T))
    if ref.ndim == 2 and ref.shape[0] == 6:
        tries.append(("angular rows first", np.vstack([ref[3:], ref[:3]])))
    tries += [(f"matches {label} instead", other) for label, other in alt.items()]
    for label, candidate in tries:
        if rel(candidate, got) < TOL:
            return label
    return None


# ------------------------------------------------------------------------------------------
# The regressor

FRICTION_COLUMN = re.compile(r"^(FV|FS|OFF)([0-9]+)$")


def pinocchio_parameters(model):
    """Pinocchio's standard dynamic parameters, 10 per body in its order (m, m c, I about
    the joint frame's origin: xx, xy, yy, xz, yz, zz): Y pi = rnea without armature."""
    return np.concatenate([np.array(model.inertias[i].toDynamicParameters())
                           for i in range(1, model.njoints)])


def pinocchio_regressor(model, data, qp, qd, qdd):
    """computeJointTorqueRegressor (a copy: it returns data's matrix), with one column
    qdd_j e_j per joint of non-zero armature (rotor inertia), which rnea adds and the
    regressor leaves out."""
    y = np.array(pin.computeJointTorqueRegressor(model, data, qp, qd, qdd), copy=True)
    arm = np.array(model.armature, float)
    extra = [np.eye(len(qdd))[:, j] * qdd[j] for j in range(len(qdd)) if arm[j] != 0.0]
    return np.column_stack([y] + extra) if extra else y


def normalised_columns(a):
    """The non-zero columns of a, each scaled to unit norm (zero: below 1e-12 of the largest
    column's norm), and their norms."""
    norms = np.linalg.norm(a, axis=0)
    keep = norms > 1e-12 * max(norms.max(initial=0.0), 1e-300)
    return a[:, keep] / norms[keep], norms


def span_residual(a, b):
    """How far the columns of a are from the span of b's: least squares a ~ b X (b's columns
    normalised first, so that their scales do not matter), and per column of a,
    |a_c - b X_c| / |a_c|. Returns (worst over a's non-zero columns, that column,
    number of zero columns of a)."""
    bn, _ = normalised_columns(b)
    x, *_ = np.linalg.lstsq(bn, a, rcond=None)
    r = np.linalg.norm(a - bn @ x, axis=0)
    norms = np.linalg.norm(a, axis=0)
    nonzero = norms > 1e-12 * max(norms.max(initial=0.0), 1e-300)
    if not np.any(nonzero):
        return 0.0, None, int(len(norms))
    ratio = np.where(nonzero, r / np.where(nonzero, norms, 1.0), 0.0)
    worst = int(np.argmax(ratio))
    return float(ratio[worst]), worst, int(np.sum(~nonzero))


def numeric_rank(a, tol=1e-10):
    """Rank of a with its columns normalised: singular values above tol of the largest."""
    an, _ = normalised_columns(a)
    if an.size == 0:
        return 0
    sv = np.linalg.svd(an, compute_uv=False)
    return int(np.sum(sv > tol * sv[0]))


def friction_block(names, qd):
    """What W's friction columns should be at q_dot: row j has q_dot_j, sign(q_dot_j), 1 in
    joint j's FV, FS, OFF columns, zeros elsewhere."""
    out = np.zeros((len(qd), len(names)))
    for c, name in enumerate(names):
        m = FRICTION_COLUMN.match(name)
        j = int(m.group(2)) - 1
        out[j, c] = {"FV": qd[j], "FS": np.sign(qd[j]), "OFF": 1.0}[m.group(1)]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dynsimp", required=True, help="the dynsimp binary")
    ap.add_argument("--robot", required=True, help="the robot TOML")
    ap.add_argument("--n", type=int, default=50, help="number of random states (default 50)")
    ap.add_argument("--seed", type=int, default=20140708)
    ap.add_argument("--no-snap", action="store_true",
                    help="URDF robots: keep Pinocchio's placements as the URDF writes them "
                    "(quarter turns such as 1.57079632679 not snapped)")
    ap.add_argument("--work-dir", help="where states.json, eval.json, ... go "
                    "(default bench/pinocchio/build/eq1/ROBOT)")
    args = ap.parse_args()

    try:
        return run(args)
    except SetupError as e:
        print(f"eq1.py: {args.robot}: {e}", file=sys.stderr)
        return 2
    except subprocess.CalledProcessError as e:
        print(f"eq1.py: {' '.join(e.cmd)} failed (exit {e.returncode}):\n{e.stderr}", file=sys.stderr)
        return 2


def run(args):
    exe = os.path.abspath(args.dynsimp)
    if not (os.path.isfile(exe) and os.access(exe, os.X_OK)):
        raise SetupError(f"no executable {exe}")
    with open(args.robot, "rb") as f:
        spec = tomllib.load(f)
    stem = os.path.splitext(os.path.basename(args.robot))[0]
    work = args.work_dir or os.path.join(HERE, "build", "eq1", stem)
    os.makedirs(work, exist_ok=True)

    def dynsimp(*a):
        p = subprocess.run([exe, *a], check=True, capture_output=True, text=True)
        if p.stderr.strip():
            sys.stderr.write(p.stderr)
        return p.stdout

    text = dynsimp("model", args.robot, "--json")
    with open(os.path.join(work, "model.json"), "w") as f:
        f.write(text)
    mj = json.loads(text)
    robot = build_urdf(mj, spec, args.robot, not args.no_snap) if "urdf" in spec else build_dh(mj, spec)
    model = robot.model
    n = model.nv
    if n != mj["dof"] or len(robot.kinds) != n:
        raise SetupError(f"Pinocchio has {n} joints, dynsimp {mj['dof']}")
    if any(fr.get("mu", 1) == 0 for fr in mj["joints"] if fr["sigma"] != 2):
        raise SetupError("a passive (mu = 0) joint: not handled")
    data = model.createData()
    no_gravity = pin.Model(model)
    no_gravity.gravity = pin.Motion.Zero()
    data0 = no_gravity.createData()

    # --- states
    rng = np.random.default_rng(args.seed)
    qbox, vbox, abox = (np.array(b, float) for b in robot.box)
    states = []
    for _ in range(args.n):
        q = rng.uniform(qbox[:, 0], qbox[:, 1])
        qd = rng.uniform(vbox[:, 0], vbox[:, 1])
        qdd = rng.uniform(abox[:, 0], abox[:, 1])
        qdd2 = rng.uniform(abox[:, 0], abox[:, 1])
        tau = pin.rnea(model, data, robot.pin_q(q), qd, qdd2) + friction_torque(robot.friction, qd)
        states.append({"q": q, "qd": qd, "qdd": qdd, "tau": np.array(tau), "qdd2": qdd2})
    path = os.path.join(work, "states.json")
    with open(path, "w") as f:
        json.dump([{k: s[k].tolist() for k in ("q", "qd", "qdd", "tau")} for s in states], f)
    text = dynsimp("eval", args.robot, "--states", path)
    with open(os.path.join(work, "eval.json"), "w") as f:
        f.write(text)
    results = json.loads(text)
    if len(results) != len(states):
        raise SetupError(f"dynsimp eval gave {len(results)} results for {len(states)} states")

    # --- comparisons: name -> [worst rel, state, max|ref|, max|diff|, what, slip]
    rows = {}
    order = []

    def record(name, what, k, value, scale=None, diff=None, slip=None):
        if name not in rows:
            rows[name] = [-1.0, None, None, None, what, None]
            order.append(name)
        r = rows[name]
        if value > r[0]:
            r[:4] = [float(value), k, scale, diff]
            r[5] = slip

    def compare(name, what, k, ref, got, alt=None):
        if got is None:
            record(name, what + " (absent in dynsimp's output)", k, math.inf)
            return
        value = rel(ref, got)
        ref_a, got_a = np.asarray(ref, float), np.asarray(got, float)
        same = ref_a.shape == got_a.shape
        record(name, what, k, value, float(np.abs(ref_a).max()),
               float(np.abs(ref_a - got_a).max()) if same else math.inf,
               slips(ref_a, got_a, alt or {}) if same and value >= TOL else None)

    def skew(name, what, k, mdot, c):
        n_ = mdot - 2.0 * c
        sym = float(np.abs(n_ + n_.T).max())
        scale = float(np.abs(mdot).max())
        record(name, what, k, sym / scale if scale > 0 else (0.0 if sym == 0 else math.inf),
               scale, sym)

    has_friction = robot.friction is not None
    # the regressor: Pinocchio's Y and dynsimp's W of every state, stacked
    pi_pin = pinocchio_parameters(model)
    armature = np.array(model.armature, float)
    y_rows, w_rows = [], []
    regressor_shapes = None
    w_names = results[0].get("W_columns") if results else None
    w_missing = w_names is None or any("W" not in e or e.get("W_columns") != w_names for e in results)
    if not w_missing:
        fric_cols = [c for c, nm in enumerate(w_names) if FRICTION_COLUMN.match(nm)]
        rigid_cols = [c for c, nm in enumerate(w_names) if not FRICTION_COLUMN.match(nm)]
        fric_names = [w_names[c] for c in fric_cols]
        if len(fric_cols) != 3 * n:
            raise SetupError(f"dynsimp's W has {len(fric_cols)} friction columns, want 3 x {n}")
    for k, (s, e) in enumerate(zip(states, results)):
        q, qd, qdd, tau = s["q"], s["qd"], s["qdd"], s["tau"]
        qp = robot.pin_q(q)
        fr = friction_torque(robot.friction, qd)
        m = pin.crba(model, data, qp)
        m = np.triu(m) + np.triu(m, 1).T
        nle = np.array(pin.nonLinearEffects(model, data, qp, qd))
        g = np.array(pin.computeGeneralizedGravity(model, data, qp))
        c_pin = np.array(pin.computeCoriolisMatrix(model, data, qp, qd))
        tau_ref = np.array(pin.rnea(model, data, qp, qd, qdd)) + fr
        j_world = np.array(pin.computeFrameJacobian(model, data, qp, robot.tool_frame, pin.LOCAL_WORLD_ALIGNED))
        j_local = np.array(pin.computeFrameJacobian(model, data, qp, robot.tool_frame, pin.LOCAL))
        j_worldframe = np.array(pin.computeFrameJacobian(model, data, qp, robot.tool_frame, pin.WORLD))
        fd = np.array(pin.aba(model, data, qp, qd, tau - fr))
        # dM/dq_k from the RNEA derivatives at v = 0, a = e_j, without gravity:
        # d tau / d q = d(M e_j)/dq, column k = dM[:, j]/dq_k
        dm = np.zeros((n, n, n))  # dm[i, j, k] = dM_ij / dq_k
        for j in range(n):
            a = np.zeros(n)
            a[j] = 1.0
            dtau_dq = pin.computeRNEADerivatives(no_gravity, data0, qp, np.zeros(n), a)[0]
            dm[:, j, :] = np.array(dtau_dq)
        mdot = np.einsum("ijk,k->ij", dm, qd)
        c_chr = 0.5 * (np.einsum("ijk,k->ij", dm, qd) + np.einsum("ikj,k->ij", dm, qd)
                       - np.einsum("jki,k->ij", dm, qd))

        def arr(key):
            return None if key not in e else np.array(e[key], float)

        compare("M", "pin.crba", k, m, arr("M"))
        compare("H", "pin.nonLinearEffects", k, nle, arr("H"))
        if has_friction:
            compare("friction", "FV qd + FS sign(qd) + OFF by hand", k, fr, arr("friction"))
        elif "friction" in e:
            record("friction", "dynsimp has friction, the robot file none", k, math.inf)
        compare("tau", "pin.rnea(q, qd, qdd) + friction", k, tau_ref, arr("tau"))
        compare("G", "pin.computeGeneralizedGravity", k, g, arr("G"))
        compare("C", "pin.computeCoriolisMatrix", k, c_pin, arr("C"), {"Christoffel": c_chr})
        compare("C (Christoffel)", "Christoffel symbols of Pinocchio's dM/dq", k, c_chr, arr("C"))
        compare("J", "computeFrameJacobian LOCAL_WORLD_ALIGNED", k, j_world, arr("J"),
                {"LOCAL": j_local, "WORLD": j_worldframe})
        compare("J_tool", "computeFrameJacobian LOCAL", k, j_local, arr("J_tool"),
                {"LOCAL_WORLD_ALIGNED": j_world, "WORLD": j_worldframe})
        compare("forward_dynamics", "pin.aba(q, qd, tau - friction)", k, fd, arr("forward_dynamics"))
        # properties
        if arr("C") is not None and arr("G") is not None and arr("H") is not None:
            compare("C qd + G = H", "dynsimp's own C, G against its H", k, arr("H"),
                    arr("C") @ qd + arr("G"))
            skew("Mdot - 2C skew (dynsimp)", "max|N + N^T| / max|Mdot|, Mdot from Pinocchio",
                 k, mdot, arr("C"))
        skew("Mdot - 2C skew (Pinocchio)", "the same for computeCoriolisMatrix", k, mdot, c_pin)
        compare("aba = qdd'", "Pinocchio alone: aba(q, qd, rnea(q, qd, qdd')) = qdd'", k, s["qdd2"], fd)
        # the regressor
        y = pinocchio_regressor(model, data, qp, qd, qdd)
        rnea = np.array(pin.rnea(model, data, qp, qd, qdd))
        compare("Y pi = rnea (Pinocchio)", "computeJointTorqueRegressor x pi"
                + (" + armature qdd" if np.any(armature != 0) else " (toDynamicParameters)"), k, rnea,
                y[:, :len(pi_pin)] @ pi_pin + armature * qdd)
        if w_missing:
            continue
        w = np.array(e["W"], float)
        chi = np.array(e["W_values"], float)
        if w.shape != (n, len(w_names)) or chi.shape != (len(w_names),):
            raise SetupError(f"state {k}: W is {w.shape}, W_values {chi.shape}, for {len(w_names)} columns")
        compare("W chi = tau", "dynsimp's W x W_values vs pin.rnea + friction", k, tau_ref, w @ chi)
        compare("W friction columns", "d_ij (qd_j, sign qd_j, 1) in FVj, FSj, OFFj", k,
                friction_block(fric_names, qd), w[:, fric_cols])
        if has_friction:
            compare("W friction x chi", "W's friction columns x W_values vs F(qd) by hand", k, fr,
                    w[:, fric_cols] @ chi[fric_cols])
        y_rows.append(y)
        w_rows.append(w[:, rigid_cols])

    # the column spaces of the stacked regressors: Y ~ W_rigid K and W_rigid ~ Y L
    if w_missing:
        record("Y in span(W_rigid)", "W, W_columns absent in dynsimp's output", None, math.inf)
    elif y_rows:
        y_all, w_all = np.vstack(y_rows), np.vstack(w_rows)
        ry, rw, rboth = numeric_rank(y_all), numeric_rank(w_all), numeric_rank(np.hstack([y_all, w_all]))
        regressor_shapes = {"Y": list(y_all.shape), "W_rigid": list(w_all.shape),
                            "rank_Y": ry, "rank_W_rigid": rw, "rank_Y_W": rboth}
        v, c, zeros = span_residual(y_all, w_all)
        record("Y in span(W_rigid)", f"{y_all.shape[0]}x{y_all.shape[1]} Y = W K; worst of "
               f"{y_all.shape[1] - zeros} cols ({zeros} zero)", None, v)
        v, c, zeros = span_residual(w_all, y_all)
        worst_name = "" if c is None else f", worst {w_names[rigid_cols[c]]}"
        record("W_rigid in span(Y)", f"{w_all.shape[0]}x{w_all.shape[1]} W_rigid = Y L{worst_name}",
               None, v)
        # equal column spaces: rank Y = rank W_rigid = rank [Y W_rigid] (information only)
        rank_ok = ry == rw == rboth
        record("ranks Y, W_rigid, [Y W]", f"{ry}, {rw} (of {w_all.shape[1]} columns), {rboth}",
               None, 0.0 if rank_ok else math.inf)

    for name, what, value, _ in robot.extra_checks:
        rows[name] = [float(value), None, None, None, what, None]
        order.append(name)

    # --- report
    print(f"{mj['robot']} ({args.robot}): {n} joints, {args.n} states (seed {args.seed}), "
          f"tool frame \"{robot.tool_name}\", friction {'yes' if has_friction else 'no'}, "
          f"rotor inertia {'yes' if np.any(model.armature != 0) else 'no'}")
    print(f"  Pinocchio {pin.__version__} model: {robot.how}")
    for note in mj.get("notes", []):
        print(f"  dynsimp note: {note if isinstance(note, str) else json.dumps(note)}")
    print(f"  {'check':<28} {'reference':<56} {'worst rel':>10} {'state':>5} "
          f"{'max|ref|':>10} {'max|diff|':>10}")
    failed = []
    out = []
    for name in order:
        value, k, scale, diff, what, slip = rows[name]
        ok = bool(value < TOL)
        if not ok:
            failed.append(name)
        state = "" if k is None else str(k)
        line = (f"  {name:<28} {what:<56} {value:>10.2e} {state:>5} "
                f"{(f'{scale:.3g}' if scale is not None else ''):>10} "
                f"{(f'{diff:.2e}' if diff is not None else ''):>10}  {'ok' if ok else 'FAIL'}")
        if slip:
            line += f"  ({slip})"
        print(line)
        out.append({"check": name, "reference": what, "worst_relative": value, "state": k,
                    "max_abs_reference": scale, "max_abs_difference": diff, "ok": ok,
                    "slip": slip})
    with open(os.path.join(work, "eq1.json"), "w") as f:
        json.dump({"robot": mj["robot"], "file": args.robot, "n": args.n, "seed": args.seed,
                   "tolerance": TOL, "rows": out,
                   "regressor": regressor_shapes}, f, indent=1)
    if failed:
        print(f"  FAILED beyond {TOL:g}: {', '.join(failed)} (states and outputs in {work})")
        return 1
    print(f"  all within {TOL:g} relative")
    return 0


if __name__ == "__main__":
    sys.exit(main())
