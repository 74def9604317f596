from __future__ import annotations

import csv
from pathlib import Path

import pytest

from motorsel.catalog import SCHEMA

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True, scope="session")
def _catalogue_cache(tmp_path_factory):
    """The tests' catalogue cache lives in a temporary directory, not in the user's home."""
    import os

    old = os.environ.get("MOTORSEL_CACHE_DIR")
    os.environ["MOTORSEL_CACHE_DIR"] = str(tmp_path_factory.mktemp("motorsel-cache"))
    yield
    if old is None:
        os.environ.pop("MOTORSEL_CACHE_DIR", None)
    else:
        os.environ["MOTORSEL_CACHE_DIR"] = old


@pytest.fixture(scope="session")
def shipped():
    from motorsel import load_catalog

    return load_catalog()


def write_csv(path: Path, header: list[str], rows: list[list[object]]) -> Path:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
    return path


# A small, self-consistent catalogue written into a temporary directory: the RE 25 118752 datasheet
# numbers and a GP 32 A 166167, plus one servo.
MOTOR_HEADER = [
    "id",
    "manufacturer",
    "part_number",
    "type",
    "nominal_voltage_V",
    "no_load_speed_rpm",
    "no_load_current_mA",
    "nominal_torque_mNm",
    "nominal_current_A",
    "stall_torque_mNm",
    "terminal_resistance_ohm",
    "torque_constant_mNm_per_A",
    "speed_constant_rpm_per_V",
    "speed_torque_gradient_rpm_per_mNm",
    "max_speed_rpm",
    "mass_g",
    "source",
]
RE25 = [
    "maxon-118752",
    "maxon",
    "118752",
    "brushed_dc",
    24,
    9560,
    36.9,
    26.3,
    1.16,
    243,
    2.32,
    23.4,
    408,
    40.3,
    14000,
    130,
    "maxon datasheet 118752",
]
GEAR_HEADER = [
    "id",
    "manufacturer",
    "part_number",
    "reduction",
    "efficiency",
    "max_continuous_torque_Nm",
    "max_intermittent_torque_Nm",
    "max_continuous_input_speed_rpm",
    "max_intermittent_input_speed_rpm",
    "mass_g",
    "source",
]
GP32A = [
    "maxon-166167",
    "maxon",
    "166167",
    85.57714,
    0.70,
    4.5,
    6.5,
    6000,
    6000,
    190,
    "maxon datasheet 166167",
]


@pytest.fixture()
def small_catalog(tmp_path: Path) -> Path:
    d = tmp_path / "cat"
    d.mkdir()
    write_csv(d / "test-motors.csv", MOTOR_HEADER, [RE25])
    write_csv(d / "test-gears.csv", GEAR_HEADER, [GP32A])
    write_csv(
        d / "test-compatibility.csv",
        ["motor_id", "gear_id", "source"],
        [["maxon-118752", "maxon-166167", "maxon combination table"]],
    )
    write_csv(
        d / "test-actuators.csv",
        [
            "id",
            "manufacturer",
            "part_number",
            "nominal_voltage_V",
            "output_stall_torque_Nm",
            "output_no_load_speed_rpm",
            "mass_g",
            "source",
        ],
        [["robotis-XM430-W350", "ROBOTIS", "XM430-W350", 12, 4.1, 46, 82, "ROBOTIS e-manual"]],
    )
    return d


def all_columns(kind: str) -> list[str]:
    return [c.name for c in SCHEMA[kind]]


# a 2-link arm no catalogue drive can hold: 50 kg at 1 m
# two given envelopes (1 N*m stall, 3 rad/s no-load) of 50 g, for the planar 2-link tasks
GIVEN_DRIVES = """[drives.j1]
envelope = [[0, 0], [1.0, 0], [0, 3.0]]
mass_kg = 0.05
[drives.j2]
envelope = [[0, 0], [1.0, 0], [0, 3.0]]
mass_kg = 0.05
"""

INFEASIBLE_TASK = """
[robot.planar]
lengths_m = [0.5, 0.5]
masses_kg = [5.0, 5.0]
[task]
payload_kg = 50.0
configurations = [[0.0, 0.0]]
[targets]
velocity_isotropic = 0.1
[search]
top = 1
"""


def ranked_drives(task, cat, rank):
    """The `JointDrive`s of a ranked set as the search judged them: in intermittent mode, on
    the task's [supply] (its voltage at the motor, peak and continuous current), the task's
    [gear_efficiency] and [gear_mass] applied."""
    from motorsel.envelope import drive_from_id
    from motorsel.task import JointDrive, catalog_for

    seen, bus = catalog_for(task, cat), task.supply
    out = []
    for j in task.robot.joints:
        d = drive_from_id(seen, rank.drives[j].drive)
        U, amps = bus.motor_V(j), bus.peak_current_A[j]
        out.append(JointDrive(j, d.envelope("intermittent", voltage_V=U, current_limit_A=amps),
                              d.mass_kg, d.id, "intermittent", U, d, amps,
                              bus.continuous_current_A[j]))  # fmt: skip
    return out


def family_ranking(prob, brute: list, top: int) -> list:
    """Brute force's feasible sets (best first) as the search ranks them by default
    (search.distinct = "family"): each next set differs from every one taken in the motor or
    gearhead family (maker and series, else the part number) at some joint."""
    from motorsel.search.candidates import family_of

    def families(choice):
        return tuple(family_of(prob.cands[i][c]) for i, c in enumerate(choice))

    out, seen = [], set()
    for b in brute:
        f = families(b[1])
        if f not in seen:
            seen.add(f)
            out.append(b)
        if len(out) == top:
            break
    return out
