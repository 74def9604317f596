"""Writes task.toml: the UR5 pick-and-place sweep of examples/search-ur5 as a motion.

    .venv/bin/python examples/search-ur5-motion/make_task.py

Every joint moves rest to rest on a cosine profile in 1.2 s (the shoulder pan by 2 rad: peak
2.6 rad/s, below the UR5's 3.14 rad/s), then the arm holds the place pose for 0.6 s; 41 samples.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

START = np.array([-1.0, -1.2, 1.4, -2.0, -1.57, 0.0])
END = np.array([1.0, -0.8, 1.0, -1.6, -1.0, 1.5])
T, N = 1.2, 41

HEAD = """# Search: drives for the UR5 (example-robot-data's URDF) moving 1 kg from pick to place:
# the sweep of examples/search-ur5 as a motion (written by make_task.py). The search sizes every
# joint for the whole motion (inverse dynamics, rotor inertia through the ratio, RMS torque
# against the continuous rating), not for frozen poses, so no torque reserves are guessed.
[robot]
example_robot_data = "ur_description/urdf/ur5_robot.urdf"
tip = "tool0"
drive_masses = false      # the UR5 URDF's link masses already include UR's own actuators

[task]
space = "translation"
payload_kg = 1.0
payload_offset_m = [0.0, 0.05, 0.1]   # the part in a gripper: 0.1 m out, 0.05 m off the flange axis
configurations = {configurations}

[motion]
times_s = {times}
positions = {positions}
dwell_s = 0.6

[targets]
velocity_isotropic = 0.5      # m/s in every direction at the sampled poses
torque_margin = 0.1

[search]
objective = "mass"
mode = "intermittent"         # every point of the motion inside the short-term range; the RMS
                              # over the cycle against the continuous rating
top = 3
actuators = false             # the DYNAMIXEL rows give no continuous torque: the RMS check
                              # cannot apply to them, and they are hobby servos for this arm
"""


def main() -> None:
    t = np.linspace(0.0, T, N)
    s = 0.5 - 0.5 * np.cos(np.pi * t / T)
    q = START + np.outer(s, END - START)
    text = HEAD.format(
        configurations=json.dumps(q[::8].round(5).tolist()),
        times=json.dumps(t.round(6).tolist()),
        positions=json.dumps(q.round(6).tolist()),
    )
    out = Path(__file__).resolve().parent / "task.toml"
    out.write_text(text)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
