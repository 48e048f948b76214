#!/usr/bin/env python3
"""Independent reference values for otg-servo's model, computed with Pinocchio.

Writes tests/fixtures/pinocchio_<robot>.json for the project's LWR IV URDF and the branched test
robot: for N seeded random states, M (both triangles), nle, gravity, tau = rnea(q, v, a), the frame
placement, the frame Jacobian in LOCAL_WORLD_ALIGNED, LOCAL and WORLD, the classical J̇q̇
(getFrameClassicalAcceleration with a = 0, LOCAL_WORLD_ALIGNED), ddq = aba(q, v, tau_in) and M⁻¹.

Usage (from the repository root):
    pip install pin        # Pinocchio 4.1 was used for the committed fixtures
    python3 tests/pinocchio_fixture.py [--states 60] [--seed 20261214]
"""

import argparse
import json
import os

import numpy as np
import pinocchio as pin

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROBOTS = [
    ("lwr", "robots/kuka_lwr4/kuka_lwr4.urdf", "lwr_flange"),
    ("two_arm_torso", "robots/test/two_arm_torso.urdf", "left_tool"),
]


def sym(upper):
    """Pinocchio fills only the upper triangle of M and M⁻¹."""
    return np.triu(upper) + np.triu(upper, 1).T


def rows(mat):
    return [list(map(float, r)) for r in np.asarray(mat)]


def vec(x):
    return list(map(float, np.asarray(x).ravel()))


def state_values(model, data, fid, rng):
    lo = np.maximum(model.lowerPositionLimit, -np.pi)
    hi = np.minimum(model.upperPositionLimit, np.pi)
    q = rng.uniform(lo, hi)
    v = rng.uniform(-2.0, 2.0, model.nv)
    a = rng.uniform(-5.0, 5.0, model.nv)
    tau_in = rng.uniform(-20.0, 20.0, model.nv)
    out = {"q": vec(q), "v": vec(v), "a": vec(a), "tau_in": vec(tau_in)}
    out["M"] = rows(sym(pin.crba(model, data, q)))
    out["nle"] = vec(pin.nonLinearEffects(model, data, q, v))
    out["gravity"] = vec(pin.computeGeneralizedGravity(model, data, q))
    out["tau"] = vec(pin.rnea(model, data, q, v, a))
    out["ddq"] = vec(pin.aba(model, data, q, v, tau_in))
    out["Minv"] = rows(sym(pin.computeMinverse(model, data, q)))
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    x = data.oMf[fid]
    out["frame"] = {"translation": vec(x.translation), "rotation": rows(x.rotation)}
    for key, rf in [
        ("jacobian", pin.LOCAL_WORLD_ALIGNED),
        ("jacobian_local", pin.LOCAL),
        ("jacobian_world", pin.WORLD),
    ]:
        out[key] = rows(pin.computeFrameJacobian(model, data, q, fid, rf))
    # computeFrameJacobian re-ran position kinematics only; redo the velocity pass for J̇q̇.
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    out["jdot_qdot"] = vec(acc.linear) + vec(acc.angular)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--states", type=int, default=60)
    ap.add_argument("--seed", type=int, default=20261214)
    args = ap.parse_args()
    for i, (name, urdf, frame) in enumerate(ROBOTS):
        model = pin.buildModelFromUrdf(os.path.join(ROOT, urdf))
        assert model.nq == model.nv, "fixture robots use revolute/prismatic joints only"
        data = model.createData()
        fid = model.getFrameId(frame)
        rng = np.random.default_rng(args.seed + i)
        fixture = {
            "generator": "tests/pinocchio_fixture.py",
            "pinocchio_version": pin.__version__,
            "seed": args.seed + i,
            "urdf": urdf,
            "frame": frame,
            "joint_names": [model.names[j] for j in range(1, model.njoints)],
            "gravity": vec(model.gravity.linear),
            "states": [state_values(model, data, fid, rng) for _ in range(args.states)],
        }
        path = os.path.join(ROOT, "tests", "fixtures", f"pinocchio_{name}.json")
        with open(path, "w") as f:
            json.dump(fixture, f, indent=None, separators=(",", ":"))
            f.write("\n")
        print(f"wrote {path}: {args.states} states, nv = {model.nv}, frame {frame}")


if __name__ == "__main__":
    main()
