"""movement_primitives 0.9.1's DMP rollout on a joint trajectory, as a CSV `validate --reference` reads.

Reads q.csv (t,q1..q7, written by `correspond`), fits `DMP(n_dims=7, execution_time=tau,
dt=0.001, int_dt=0.001, n_weights_per_dim=50)` with `imitate` (the settings of
scripts/compare_dmp.py and of our DMP: 50 basis functions per joint), configures the start and
goal at the first and last frames, rolls it out with `open_loop` over tau + 3 s and writes
t,q1..q7 (positions only: `validate` differentiates them) to the output path.
Run by scripts/compare-dmp-mujoco.sh, which installs the package into a scratch virtual environment.
"""
import sys

import numpy as np
from movement_primitives.dmp import DMP

SETTLE_S = 3.0


def main(q_csv, out_csv):
    data = np.loadtxt(q_csv, delimiter=",", skiprows=1)
    t, y = data[:, 0] - data[0, 0], data[:, 1:8]
    tau = float(t[-1])
    dmp = DMP(n_dims=7, execution_time=tau, dt=0.001, int_dt=0.001, n_weights_per_dim=50)
    dmp.imitate(t, y)
    dmp.configure(start_y=y[0], goal_y=y[-1])
    tt, yy = dmp.open_loop(run_t=tau + SETTLE_S)
    header = "t," + ",".join(f"q{j}" for j in range(1, 8))
    comment = f"movement_primitives 0.9.1 DMP open_loop rollout of {q_csv}: 50 weights per joint, dt 0.001 s, tau {tau} s + {SETTLE_S} s"
    np.savetxt(out_csv, np.column_stack([tt, yy]), delimiter=",", header=f"# {comment}\n{header}", comments="", fmt="%.12g")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
