"""Times movement_primitives 0.9.1's DMP (the field's reference implementation) on the Q our DMP bench uses.

Reads q.csv (t,q1..q7, written by `correspond`), fits `DMP(n_dims=7, execution_time=tau,
dt=0.001, int_dt=0.001, n_weights_per_dim=50)` with `imitate`, rolls it out with `open_loop`
over tau + 3 s, and prints one JSON object: the median of `repeats` timings of each [s].
Run by scripts/compare-dmp.sh, which installs the package into a scratch virtual environment.
"""
import json
import sys
import timeit

import numpy as np
from movement_primitives.dmp import DMP

SETTLE_S = 3.0


def main(path, repeats):
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    t, y = data[:, 0] - data[0, 0], data[:, 1:]
    tau = float(t[-1])
    dmp = DMP(n_dims=y.shape[1], execution_time=tau, dt=0.001, int_dt=0.001, n_weights_per_dim=50)
    fit = timeit.repeat(lambda: dmp.imitate(t, y), repeat=repeats, number=1)
    dmp.configure(start_y=y[0], goal_y=y[-1])
    steps = {}

    def roll():
        tt, _ = dmp.open_loop(run_t=tau + SETTLE_S)
        steps["n"] = len(tt)

    rollout = timeit.repeat(roll, repeat=repeats, number=1)
    print(json.dumps({"frames": len(t), "joints": int(y.shape[1]), "tau_s": tau, "rollout_samples": steps["n"], "imitate_s": float(np.median(fit)), "open_loop_s": float(np.median(rollout))}))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 20)
