"""The demonstrated joint path retimed by TOPP-RA (toppra) under a torque limit, torques by
Pinocchio's RNEA on the repository's URDF with the payload held: time-optimal, and never faster
than the demonstration (each joint's speed bounded by the demonstration's at the same point of the
path, so the path speed ds/dt <= 1 with s the demonstration's time).

usage: toppra_retime.py Q_CSV URDF ARM PAYLOAD_KG LIMIT_NM GRIDPOINTS OUT_CSV

Q_CSV: `correspond`'s q.csv (t, q1..q7 in our kinematic order). OUT_CSV: a reference file for
`validate --reference` (t, q1..q7, qd1..qd7, qdd1..qdd7 at 1 ms). Prints one JSON line: the
retimed duration and the largest |tau| of the retimed path sampled at 1 ms (TOPP-RA imposes the
limit at its grid points only).
"""
import json
import sys

from importlib.metadata import version

import numpy as np
import pinocchio as pin
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

# Our kinematic order of a YuMi arm's joints (psm::robot::model::Arm::joint_names).
ORDER = ["1", "2", "7", "3", "4", "5", "6"]
# The payload: a solid sphere of this radius at the payload frame (psm::robot::Payload).
PAYLOAD_RADIUS_M = 0.03
TOPPRA_VERSION = version("toppra")


def arm_model(urdf, arm, payload_kg):
    """Pinocchio's model of one arm (the other arm and every joint not of this arm locked at 0),
    the payload added to the body its frame is fixed to; and the joint indices in our order."""
    full = pin.buildModelFromUrdf(urdf)
    suffix = "_r" if arm == "right" else "_l"
    names = [f"yumi_joint_{k}{suffix}" for k in ORDER]
    lock = [full.getJointId(n) for n in full.names[1:] if n not in names]
    model = pin.buildReducedModel(full, lock, pin.neutral(full))
    frame = model.frames[model.getFrameId(f"payload{suffix}")]
    sphere = pin.Inertia.FromSphere(payload_kg, PAYLOAD_RADIUS_M) if payload_kg > 0 else pin.Inertia.Zero()
    model.inertias[frame.parentJoint] += frame.placement.act(sphere)
    idx = [model.idx_vs[model.getJointId(n)] for n in names]
    efforts = np.array([model.effortLimit[i] for i in idx])
    return model, idx, efforts


def main():
    q_csv, urdf, arm, payload_kg, limit_nm, grid, out = sys.argv[1:8]
    payload_kg, limit_nm, grid = float(payload_kg), float(limit_nm), int(grid)
    data = np.loadtxt(q_csv, delimiter=",", skiprows=1)
    t, q = data[:, 0] - data[0, 0], data[:, 1:8]
    model, idx, efforts = arm_model(urdf, arm, payload_kg)
    pdata = model.createData()

    def tau_of(qs, qds, qdds):
        """RNEA in our order."""
        def to_pin(v):
            w = np.zeros(model.nv)
            w[idx] = v
            return w
        return pin.rnea(model, pdata, to_pin(qs), to_pin(qds), to_pin(qdds))[idx]

    path = ta.SplineInterpolator(t, q)
    lim = np.minimum(efforts, limit_nm)
    tau_lim = np.column_stack([-lim, lim])
    torque = constraint.JointTorqueConstraint(tau_of, tau_lim, np.zeros(7), discretization_scheme=constraint.DiscretizationType.Collocation)
    # Never faster than the demonstration: |qd_i| <= |q_i'(s)| (the path speed at most 1).
    speed = constraint.JointVelocityConstraintVarying(
        lambda s: np.column_stack([-np.abs(path(s, 1)) - 1e-9, np.abs(path(s, 1)) + 1e-9])
    )
    gridpoints = np.linspace(0.0, t[-1], grid)
    instance = algo.TOPPRA([speed, torque], path, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel")
    traj = instance.compute_trajectory(0, 0)
    if traj is None:
        print(json.dumps({"feasible": False, "limit_nm": limit_nm}))
        sys.exit(3)
    duration = float(traj.duration)
    ts = np.arange(0.0, duration + 1e-12, 0.001)
    qs, qds, qdds = traj(ts), traj(ts, 1), traj(ts, 2)
    peak_between = max(float(np.max(np.abs(tau_of(a, b, c)))) for a, b, c in zip(qs, qds, qdds))
    with open(out, "w") as f:
        f.write(f"# TOPP-RA (toppra {TOPPRA_VERSION}) retiming of {q_csv} under {limit_nm} N m at {payload_kg} kg, {grid} grid points\n")
        f.write("t," + ",".join(f"q{k}" for k in range(1, 8)) + "," + ",".join(f"qd{k}" for k in range(1, 8)) + "," + ",".join(f"qdd{k}" for k in range(1, 8)) + "\n")
        for row in zip(ts, qs, qds, qdds):
            f.write(",".join(repr(float(x)) for x in np.concatenate([[row[0]], row[1], row[2], row[3]])) + "\n")
    print(json.dumps({
        "feasible": True,
        "limit_nm": limit_nm,
        "payload_kg": payload_kg,
        "gridpoints": grid,
        "duration_s": duration,
        "demo_duration_s": float(t[-1]),
        "planned_peak_1ms_nm": peak_between,
        "toppra": TOPPRA_VERSION,
        "pinocchio": pin.__version__,
    }))


if __name__ == "__main__":
    main()
