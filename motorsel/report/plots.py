"""Plots an engineer reads: a drive's operating range drawn the way vendors draw it."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..envelope import Drive, Envelope
from ..errors import EnvelopeError
from ..fileio import atomic_write_bytes
from ..units import RPM


def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def envelope_figure(
    drive: Drive,
    *,
    voltage_V: float | None = None,
    current_limit_A: float | None = None,
    operating_points: np.ndarray | None = None,
    title: str | None = None,
):
    """Speed over torque at the joint: continuous region (dark), short-term region (light), the
    speed-torque line at the supply voltage (dashed), and optional operating points
    (required torque, usable speed) as crosses."""
    plt = _figure()
    envs: dict[str, Envelope] = {}
    missing: list[str] = []
    for mode in ("line", "intermittent", "continuous"):
        try:
            envs[mode] = drive.envelope(mode, voltage_V=voltage_V, current_limit_A=current_limit_A)
        except EnvelopeError as e:
            missing.append(f"{mode}: {e}")
    fig, ax = plt.subplots(figsize=(7.0, 4.8), dpi=110)
    style = {
        "intermittent": dict(
            facecolor="#9ecae1", edgecolor="#3182bd", label="short-term operation"
        ),
        "continuous": dict(facecolor="#3182bd", edgecolor="#08519c", label="continuous operation"),
    }
    for mode in ("intermittent", "continuous"):
        if mode in envs:
            v = envs[mode].vertices
            ax.fill(v[:, 0], v[:, 1], alpha=0.85, linewidth=1.2, **style[mode])
    if "line" in envs:
        e = envs["line"]
        w0 = e.limits["no_load_speed_rad_s"]
        ts = e.limits["stall_torque_Nm"]
        U = e.limits["voltage_V"]
        ax.plot(
            [0, ts], [w0, 0], "--", color="#d62728", lw=1.4, label=f"speed-torque line at {U:g} V"
        )
        v = e.vertices
        ax.plot(
            np.r_[v[:, 0], v[0, 0]],
            np.r_[v[:, 1], v[0, 1]],
            ":",
            color="#555555",
            lw=1.0,
            label="line mode envelope",
        )
    if operating_points is not None and len(operating_points):
        op = np.asarray(operating_points, float)
        ax.plot(
            op[:, 0],
            op[:, 1],
            "x",
            color="#e6550d",
            ms=7,
            mew=1.6,
            label="task: required torque, usable speed",
        )
    ax.set_xlabel("joint torque |τ| [N·m]")
    ax.set_ylabel("joint speed |q̇| [rad/s]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    sec = ax.secondary_yaxis("right", functions=(lambda w: w / RPM, lambda n: n * RPM))
    sec.set_ylabel("[rpm]")
    ax.grid(True, alpha=0.3)
    mass = drive.mass_kg
    ax.set_title(title or f"{drive.id}  ({mass * 1e3:.0f} g)", fontsize=10)
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    if missing:
        ax.text(
            0.01,
            0.01,
            "\n".join(f"not drawn: {m}" for m in missing)[:300],
            transform=ax.transAxes,
            fontsize=6,
            va="bottom",
            color="#555555",
            wrap=True,
        )
    fig.tight_layout()
    return fig


def save_figure(fig, path: str | Path) -> None:
    """Save a figure as PNG atomically."""
    plt = _figure()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
