#!/usr/bin/env python3
"""Prints the file table of data/ui-prmd/README.md from the recordings themselves (frames counted,
100 Hz), so that the table is never typed by hand: python3 scripts/ui-prmd-table.py"""
import gzip
import os
import re

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "ui-prmd", "vicon")
exercise = {"m07": "shoulder abduction", "m09": "shoulder internal-external rotation", "m10": "shoulder scaption"}
left_arm_subjects = {7, 10}  # UI-PRMD: subjects s07 and s10 move the left arm
# The declared split (README "Tuning and evaluation"; src/demo/corpus.rs `part_of` holds the same rule,
# tests/standalone.rs checks the table against it): scaption of subjects s01-s04 tunes the method.
tuning_subjects = {1, 2, 3, 4}

print("| file | movement | subject | episode | performed | moving arm | frames | duration [s] | part |")
print("|---|---|---|---|---|---|---|---|---|")
for name in sorted(os.listdir(root)):
    m = re.fullmatch(r"(m\d\d)_s(\d\d)_e(\d\d)_positions(_inc)?\.txt\.gz", name)
    if m is None:
        continue
    with gzip.open(os.path.join(root, name), "rt") as f:
        frames = sum(1 for _ in f)
    subject = int(m.group(2))
    performed = "incorrectly, on purpose" if m.group(4) else "correctly"
    arm = "left" if subject in left_arm_subjects else "right"
    part = "tuning" if m.group(1) == "m10" and subject in tuning_subjects else "evaluation"
    print(f"| `{name}` | {m.group(1)} {exercise[m.group(1)]} | s{m.group(2)} | e{m.group(3)} | {performed} | {arm} | {frames} | {frames / 100:.2f} | {part} |")
