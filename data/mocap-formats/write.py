"""Writes one UI-PRMD recording as C3D (ezc3d) and as TRC (OpenSim's TRCFileAdapter): fixtures
written by programs other than ours, for the C3D and TRC readers' tests.

    python3 -m venv /tmp/mocap && /tmp/mocap/bin/pip install ezc3d==1.7.2 opensim==4.6 numpy
    /tmp/mocap/bin/python data/mocap-formats/write.py

The UI-PRMD file (39 Plug-in-Gait markers, mm, 100 Hz, a lost marker written as 0,0,0) is copied
value for value: every marker under its Plug-in-Gait label, in millimetres, at 100 Hz. A lost
marker is written the way each format marks one: in C3D as NaN, which ezc3d stores with residual
-1 (the C3D standard's "invalid point"); in TRC as an empty cell (OpenSim's NaN).
"""
import gzip
import os
import pathlib

import ezc3d
import numpy as np
import opensim

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = HERE.parent / "ui-prmd" / "vicon" / "m10_s05_e01_positions.txt.gz"
STEM = "m10_s05_e01"
RATE_HZ = 100.0
LABELS = (
    "LFHD RFHD LBHD RBHD C7 T10 CLAV STRN RBAK LSHO LUPA LELB LFRM LWRA LWRB LFIN "
    "RSHO RUPA RELB RFRM RWRA RWRB RFIN LASI RASI LPSI RPSI LTHI LKNE LTIB LANK LHEE LTOE "
    "RTHI RKNE RTIB RANK RHEE RTOE"
).split()


def markers():
    """Frames x markers x 3 [mm], NaN where the UI-PRMD file has 0,0,0."""
    rows = [
        [float(v) for v in line.split(",")]
        for line in gzip.open(SOURCE, "rt").read().splitlines()
        if line.strip()
    ]
    xyz = np.array(rows).reshape(len(rows), len(LABELS), 3)
    xyz[np.all(xyz == 0.0, axis=2)] = np.nan
    return xyz


def write_c3d(xyz):
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [RATE_HZ]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = LABELS
    c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    points = np.ones((4, len(LABELS), xyz.shape[0]))
    points[:3] = xyz.transpose(2, 1, 0)
    c3d["data"]["points"] = points
    c3d.write(f"{STEM}.c3d")


def write_trc(xyz):
    times = [k / RATE_HZ for k in range(xyz.shape[0])]
    table = opensim.TimeSeriesTableVec3()
    table.setColumnLabels(LABELS)
    for k, t in enumerate(times):
        row = opensim.RowVectorVec3(len(LABELS))
        for j in range(len(LABELS)):
            row[j] = opensim.Vec3(*xyz[k, j])
        table.appendRow(t, row)
    table.addTableMetaDataString("DataRate", str(RATE_HZ))
    table.addTableMetaDataString("CameraRate", str(RATE_HZ))
    table.addTableMetaDataString("Units", "mm")
    opensim.TRCFileAdapter().write(table, f"{STEM}.trc")


if __name__ == "__main__":
    data = markers()
    os.chdir(HERE)  # the TRC header names the file as written: no absolute path
    write_c3d(data)
    write_trc(data)
