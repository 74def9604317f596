"""Plots an engineer reads: a drive's operating range drawn the way vendors draw it."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..catalog.parts import mass_text
from ..envelope import Drive
from ..errors import EnvelopeError, OutputError
from ..fileio import PLOT_FORMATS, atomic_write_bytes, check_output_file
from ..units import RPM


class _Figures:
    """Figures without pyplot's global state (nothing to close, nothing kept between plots):
    `subplots` as pyplot's, on a `matplotlib.figure.Figure` of its own."""

    @staticmethod
    def subplots(nrows: int = 1, ncols: int = 1, *, figsize, dpi, **kw):
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize, dpi=dpi)
        return fig, fig.subplots(nrows, ncols, **kw)


def _figure() -> _Figures:
    import matplotlib

    # every text in our plots is plain: names of robots, parts and tasks come from user data,
    # and a '$' in one must print as '$', not start mathtext (which can fail to parse)
    matplotlib.rcParams["text.parse_math"] = False
    return _Figures()


def _margins(fig, left: float = 0.85, right: float = 0.2, bottom: float = 0.6, top: float = 0.45,
             hspace: float | None = None, wspace: float | None = None):  # fmt: skip
    """A fixed layout: margins in inches for the axis labels, tick labels and title (what
    `tight_layout` would measure by drawing the figure once more)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        hspace=hspace, wspace=wspace)  # fmt: skip
    return fig


def envelope_figure(
    drive: Drive,
    *,
    voltage_V: float | None = None,
    current_limit_A: float | None = None,
    operating_points: np.ndarray | None = None,
    title: str | None = None,
):
    """Speed over torque at the joint for a drive: see `envelope_data_figure`."""
    envs: dict[str, list] = {}
    missing: list[str] = []
    line = None
    for mode in ("line", "intermittent", "continuous"):
        try:
            e = drive.envelope(mode, voltage_V=voltage_V, current_limit_A=current_limit_A)
        except EnvelopeError as err:
            missing.append(f"{mode}: {err}")
            continue
        envs[mode] = e.vertices.tolist()
        if mode == "line":
            line = {k: e.limits[k] for k in ("no_load_speed_rad_s", "stall_torque_Nm", "voltage_V")}
    return envelope_data_figure(
        envs,
        line,
        operating_points,
        title or f"{drive.id}  (mass {mass_text(drive.mass_kg, '.0f')})",
        missing,
    )


def envelope_data_figure(
    envs: dict[str, list],
    line: dict | None,
    operating_points=None,
    title: str = "",
    missing: list[str] = (),
    motion_points=None,
):
    """The way vendors draw an operating range: speed over torque, the continuous region (dark),
    the short-term region (light), the speed-torque line at the supply voltage (dashed), and
    operating points (required torque, usable speed) as crosses."""
    plt = _figure()
    fig, ax = plt.subplots(figsize=(7.0, 4.8), dpi=110)
    style = {
        "intermittent": dict(
            facecolor="#9ecae1", edgecolor="#3182bd", label="short-term operation"
        ),
        "continuous": dict(facecolor="#3182bd", edgecolor="#08519c", label="continuous operation"),
        "given": dict(facecolor="#74c476", edgecolor="#238b45", label="given envelope"),
    }
    for mode in ("intermittent", "continuous", "given"):
        if mode in envs:
            v = np.asarray(envs[mode], float)
            ax.fill(v[:, 0], v[:, 1], alpha=0.85, linewidth=1.2, **style[mode])
    focus = max(
        [
            np.asarray(envs[m], float)[:, 0].max()
            for m in ("intermittent", "continuous", "given")
            if m in envs
        ]
        + (
            [np.asarray(operating_points, float)[:, 0].max()]
            if operating_points is not None and len(operating_points)
            else []
        )
        + (
            [np.asarray(motion_points, float)[:, 0].max()]
            if motion_points is not None and len(motion_points)
            else []
        )
        + [0.0]
    )
    if line is not None:
        stall = line["stall_torque_Nm"]
        far = focus > 0 and stall > 4 * focus  # (within 4x: the whole line, its stall on the plot)
        ax.plot(
            [0, stall],
            [line["no_load_speed_rad_s"], 0],
            "--",
            color="#d62728",
            lw=1.4,
            label=f"speed-torque line at {line['voltage_V']:g} V"
            + (f" (stall at {stall:.4g} N·m)" if far else ""),
        )
        if far:  # show the operating range, not the whole line to a stall far beyond it
            ax.set_xlim(0, 1.6 * focus)
    if "line" in envs:
        v = np.asarray(envs["line"], float)
        ax.plot(
            np.r_[v[:, 0], v[0, 0]],
            np.r_[v[:, 1], v[0, 1]],
            ":",
            color="#555555",
            lw=1.0,
            label="line mode envelope",
        )
    if motion_points is not None and len(motion_points):
        mp = np.asarray(motion_points, float)
        ax.plot(
            mp[:, 0], mp[:, 1], ".", color="#756bb1", ms=4, clip_on=False, zorder=5,
            label="motion: |torque|, |speed| along the cycle",
        )  # fmt: skip
    if operating_points is not None and len(operating_points):
        op = np.asarray(operating_points, float)
        ax.plot(
            op[:, 0],
            op[:, 1],
            "x",
            color="#e6550d",
            ms=8,
            mew=2.0,
            clip_on=False,  # a point at zero torque sits on the axis: draw it over the frame
            zorder=6,
            label="task: required torque, usable speed",
        )
        need = float(op[:, 0].max())
        need = need if need > 1e-9 else 0.0  # a rounding residue of a torque that is zero
        top = max(
            (np.asarray(envs[m], float)[:, 0].max() for m in ("continuous", "given") if m in envs),
            default=None,
        )
        which = "continuous" if "continuous" in envs else "given"
        share = f", {100 * need / top:.0f} % of the {which} maximum" if top else ""
        ax.axvline(
            need,
            color="#e6550d",
            lw=1.0,
            ls=":",
            zorder=5,
            label=f"largest required torque {need:.3g} N·m{share}",
        )
    ax.set_xlabel("joint torque |τ| [N·m]")
    ax.set_ylabel("joint speed |q̇| [rad/s]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    if line is not None:
        ax.set_ylim(top=1.25 * line["no_load_speed_rad_s"])
    sec = ax.secondary_yaxis("right", functions=(lambda w: w / RPM, lambda n: n * RPM))
    sec.set_ylabel("[rpm]")
    ax.grid(True, alpha=0.3)
    ax.set_title(title, fontsize=10)
    # the legend below the axes, never over the range, the line or the task's points
    handles, labels = ax.get_legend_handles_labels()
    ncol = 2 if max((len(x) for x in labels), default=0) <= 44 else 1  # (long: one column, or
    rows = -(-len(handles) // ncol)  # the figure cuts them off at both sides)
    extra = 0.2 * rows + 0.15  # [in] for the legend's rows under the axis label
    fig.set_size_inches(7.0, 4.8 + extra)
    fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, 0.0))  # fmt: skip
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
    return _margins(fig, left=0.8, right=0.85, bottom=0.55 + extra, top=0.4)


def _format(path: str | Path) -> tuple[str, dict]:
    suffix = Path(path).suffix.lower()
    if suffix not in PLOT_FORMATS:
        raise OutputError(
            f"{path}: unknown plot format {suffix or '(no suffix)'!r}; "
            f"expected one of {', '.join(PLOT_FORMATS)}"
        )
    return PLOT_FORMATS[suffix]


def check_plot_path(path: str | Path, *, force: bool) -> None:
    """Raise `OutputError` where a plot cannot be saved at `path` (format, existing file)."""
    _format(path)
    check_output_file(path, force=force)


def figure_bytes(fig, fmt: str = "png", metadata: dict | None = None) -> bytes:
    """A figure as bytes of a file format (no time stamp in it: same figure, same bytes)."""
    _figure()
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, metadata=metadata if metadata is not None else {"Software": None})
    return buf.getvalue()


def figure_png(fig) -> bytes:
    """A figure as PNG bytes."""
    return figure_bytes(fig)


def figure_svg(fig) -> bytes:
    """A figure as compact SVG bytes for a report: its texts as text (drawn in the reader's
    sans-serif, not as glyph outlines: half the time of a PNG and smaller), the same bytes for
    the same figure (no date, fixed ids)."""
    import matplotlib

    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "motorsel"}):
        return figure_bytes(fig, "svg", {"Date": None})


def save_figure(fig, path: str | Path, *, force: bool = False) -> None:
    """Save a figure atomically, in the format its suffix names (`PLOT_FORMATS`)."""
    fmt, metadata = _format(path)
    check_output_file(path, force=force)
    atomic_write_bytes(path, figure_bytes(fig, fmt, metadata))


_PANELS = {
    "velocity": [
        ("volume", "TVMP volume α_v"),
        ("isotropic", "isotropic speed α_max^all [m/s]"),
        ("peak", "peak speed α_max [m/s]"),
        ("yoshikawa", "Yoshikawa measure w"),
    ],
    "force": [
        ("volume", "force polytope volume β_v"),
        ("isotropic", "isotropic force β_max^all [N]"),
        ("peak", "peak force β_max [N]"),
    ],
}


def measures_figure(
    series: dict[str, dict[str, list[float]]],
    x: list[float],
    *,
    xlabel: str = "tip x [m]",
    title: str = "",
    kind: str = "velocity",
    hline: dict[str, float | None] | None = None,
    volume_unit: str = "",
):
    """Measures along a task (the paper's Fig. 3, 6, 8): one panel per measure present in the
    series, one line per series. `series`: label -> {"volume": [...], "isotropic": [...], ...}.
    A series equal to an earlier one in every panel is named with it ("rank 2 (= rank 1)") and
    drawn thinner on top, so that lines which coincide all stay visible; the legend sits below
    the panels."""
    plt = _figure()
    panels = [(k, lab) for k, lab in _PANELS[kind] if any(k in s for s in series.values())]

    def values(s, key):
        return np.array([np.nan if y is None else y for y in s.get(key, [])], float)

    names = list(series)
    label = {}
    for k, name in enumerate(names):
        same = [
            b for b in names[:k]
            if all(np.allclose(values(series[name], key), values(series[b], key),
                               rtol=1e-9, atol=1e-12, equal_nan=True)
                   and len(values(series[name], key)) == len(values(series[b], key))
                   for key, _ in panels)
        ]  # fmt: skip
        label[name] = f"{name} (= {same[0]})" if same else name
    twins = {name for name in names if label[name] != name}
    entries = len(names) + any(v is not None for v in (hline or {}).values())
    ncol = min(max(entries, 1), 4)
    extra = 0.22 * -(-entries // ncol)  # [in] for the legend's rows below the panels
    fig, axes = plt.subplots(
        1, len(panels), figsize=(3.5 * len(panels), 3.6 + extra), dpi=100, squeeze=False
    )
    for ax, (key, text) in zip(axes[0], panels, strict=True):
        for k, name in enumerate(names):
            if key in series[name]:  # a twin dashed over the line it equals, which stays seen
                ax.plot(x, values(series[name], key), marker=".", ms=3, lw=1.4,
                        ls=(0, (4, 3)) if name in twins else "-", label=label[name],
                        zorder=2 + k)  # fmt: skip
        target = (hline or {}).get(key)
        if target is not None:
            ax.axhline(target, color="#d62728", ls="--", lw=1, label="target")
        ax.set_xlabel(xlabel)
        if key == "volume" and volume_unit:
            text = f"{text} [{volume_unit}]"
        ax.set_title(text, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.set_ylim(bottom=0)
    handles, labels = {}, []
    for ax in axes[0]:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in handles:
                handles[lab] = h
                labels.append(lab)
    if labels:
        fig.legend([handles[lab] for lab in labels], labels, loc="lower center",
                   ncol=ncol, fontsize=8, frameon=False)  # fmt: skip
    if title:
        fig.suptitle(title, fontsize=10)
    return _margins(fig, left=0.6, right=0.15, bottom=0.65 + extra, top=0.75 if title else 0.4,
                    wspace=0.35)


def polygons_figure(
    polys: dict[str, np.ndarray],
    *,
    ellipse_axes=None,
    title: str = "",
    labels=("v_x [m/s]", "v_y [m/s]"),
    target_radius: float | None = None,
    target_label: str = "target",
    one_dimensional: bool = False,
):
    """2-D TVMPs (the paper's Fig. 2): polygons centred on the origin, optionally beside the
    classic manipulability ellipse (`ellipse_axes`: 2 x 2, the principal semi-axes as rows) and
    the isotropic target (`target_radius`: the circle every direction must reach; a sphere's
    shadow on a coordinate plane is the same circle). A one-dimensional task's TVMP is a segment
    on the horizontal axis, its target the two points +-r (`one_dimensional`)."""
    plt = _figure()
    fig, ax = plt.subplots(figsize=(5.2, 5.0), dpi=100)
    if target_radius and one_dimensional:
        ax.plot([-target_radius, target_radius], [0, 0], "|", color="#d62728", ms=18, mew=2,
                label=target_label, zorder=4)  # fmt: skip
    elif target_radius:
        t = np.linspace(0, 2 * np.pi, 200)
        ax.plot(
            target_radius * np.cos(t),
            target_radius * np.sin(t),
            color="#d62728",
            lw=1.6,
            label=target_label,
            zorder=4,
        )
    if ellipse_axes is not None:
        t = np.linspace(0, 2 * np.pi, 200)
        a = np.asarray(ellipse_axes, float)
        pts = np.outer(np.cos(t), a[0]) + np.outer(np.sin(t), a[1])
        ax.plot(pts[:, 0], pts[:, 1], "k--", lw=1, label="manipulability ellipse (|q̇| ≤ 1 rad/s)")
    for name, v in polys.items():
        v = np.asarray(v, float)
        if len(v) >= 3:
            c = v.mean(axis=0)
            order = np.argsort(np.arctan2(v[:, 1] - c[1], v[:, 0] - c[0]))
            v = v[order]
            ax.fill(v[:, 0], v[:, 1], alpha=0.25, label=name)
            ax.plot(np.r_[v[:, 0], v[0, 0]], np.r_[v[:, 1], v[0, 1]], lw=1)
        elif len(v):
            ax.plot(v[:, 0], v[:, 1], lw=2, label=name if one_dimensional else f"{name} (flat)")
    ax.axhline(0, color="#999", lw=0.5)
    ax.axvline(0, color="#999", lw=0.5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(labels[0])
    ax.set_ylabel("" if one_dimensional else labels[1])
    if one_dimensional:
        ax.set_yticks([])
    ax.grid(True, alpha=0.3)
    handles, names = ax.get_legend_handles_labels()  # below the axes, never over the polygon
    extra = 0.22 * len(handles) + 0.1
    fig.set_size_inches(5.2, 5.0 + extra)
    fig.legend(handles, names, loc="lower center", fontsize=9, frameon=False)
    ax.set_title(title, fontsize=10)
    return _margins(fig, left=0.8, right=0.2, bottom=0.55 + extra, top=0.4)


def motion_figure(motion: dict, joints: list[str], limits: dict[str, float],
                  speed_limits: dict[str, float] | None = None):  # fmt: skip
    """Each joint's torque along the motion as a share of its drive's short-term maximum
    (`limits`: joint -> N*m; where the record gives both, the larger share of the joint torque
    over the gearhead's limit and of the motor side's torque over the motor side's maximum),
    its RMS over the cycle dashed at the same scale; below, its speed
    as a share of the drive's max speed (`speed_limits`); and, where the drive side gives it,
    the winding temperature over the cycle (the periodic state, or the steady value as a line)
    against the motor's maximum. Where a curve passes 100 %, the drive is out of its range."""
    plt = _figure()
    t = np.asarray(motion["times_s"], float)
    tau = np.abs(np.asarray(motion["torque_Nm"], float))
    hold = np.abs(np.asarray(motion.get("hold_torque_Nm", [np.nan] * len(joints)), float))
    speed = np.abs(np.asarray(motion.get("speed_rad_s", np.zeros_like(tau)), float))
    dwell = float(motion.get("dwell_s", 0.0))
    per_joint = motion.get("joints", {})
    sides = {j: (per_joint.get(j) or {}).get("drive_side") or {} for j in joints}
    hot = any("winding_temperature_C" in s for s in sides.values())
    rows = 3 if hot else 2
    # the legends to the right of the panels, never over the curves
    side = 2.4  # [in]
    fig, axes = plt.subplots(rows, 1, figsize=(7.6 + side, 2.6 * rows + 0.6), dpi=110,
                             sharex=True)  # fmt: skip
    ax, axs = axes[0], axes[1]
    outside = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    end = t[-1] + dwell
    for i, j in enumerate(joints):
        top = limits.get(j)
        if not top:
            continue
        m = per_joint.get(j) or {}
        share, share_hold = tau[:, i] / top, hold[i] / top
        r = m.get("rms_torque_Nm")
        r_share = None if r is None else r / top
        if m.get("motor_side_max_torque_Nm") and "joint_torque_Nm" in motion:
            # the tighter of the two limits, sample by sample: the gearhead's on the joint
            # torque (its output carries it), the motor side's on i eta tau_m
            out = np.abs(np.asarray(motion["joint_torque_Nm"], float))[:, i]
            ms, gl = m["motor_side_max_torque_Nm"], m.get("gear_torque_limit_Nm")
            share, share_hold = tau[:, i] / ms, hold[i] / ms
            r_share = m["rms_motor_side_torque_Nm"] / ms
            if gl:
                share, share_hold = np.maximum(share, out / gl), max(share_hold, hold[i] / gl)
                r_share = max(r_share, m["rms_torque_Nm"] / gl)
        (line,) = ax.plot(t, 100 * share, lw=1.4, label=j)
        color = line.get_color()
        if dwell > 0 and np.isfinite(hold[i]):  # the dwell: holding the last pose
            ax.plot([t[-1], end], [100 * share_hold] * 2, lw=1.4, ls=":", color=color)
        if r_share is not None:
            ax.plot([t[0], end], [100 * r_share] * 2, lw=0.9, ls="--", color=color)
        w_top = (speed_limits or {}).get(j)
        if w_top:
            axs.plot(t, 100 * speed[:, i] / w_top, lw=1.4, color=color, label=j)
    for a_ in (ax, axs):
        a_.axhline(100, color="#d62728", lw=1.4, ls="--", label="the drive's maximum")
        a_.set_ylim(bottom=0)
        a_.grid(True, alpha=0.3)
    ax.set_ylabel("|torque| / its limit [%]")
    ax.set_title("along the motion: torque (dashed: its RMS; dotted: the dwell), speed"
                 + (", winding temperature" if hot else ""), fontsize=10)  # fmt: skip
    ax.legend(fontsize=8, **outside)
    axs.set_ylabel("|speed| / max [%]")
    if hot:
        axt = axes[2]
        for i, j in enumerate(joints):
            sd = sides[j]
            if "winding_temperature_C" not in sd:
                continue
            color = f"C{i}"
            curve = sd.get("winding_temperature_trace_C")
            if curve:
                tt = np.r_[t, end] if dwell > 0 else t
                axt.plot(tt[: len(curve)], curve, lw=1.4, color=color, label=j)
            else:
                axt.plot([t[0], end], [sd["winding_temperature_C"]] * 2, lw=1.4, ls="--",
                         color=color, label=f"{j} (steady, at the RMS current)")  # fmt: skip
            if sd.get("max_winding_temperature_C"):
                axt.axhline(sd["max_winding_temperature_C"], color=color, lw=0.9, ls=":")
        axt.set_ylabel("winding [°C]")
        axt.grid(True, alpha=0.3)
        handles, names = axt.get_legend_handles_labels()
        names = [n.replace(" (steady, at the RMS current)", "\n(steady, at the RMS current)")
                 for n in names]  # fmt: skip
        axt.legend(handles, names, fontsize=7, **outside)
        axt.set_xlabel("time [s]")
    else:
        axs.set_xlabel("time [s]")
    return _margins(fig, left=0.8, right=0.2 + side, bottom=0.55, top=0.4, hspace=0.12)


def finish_axes(fig, ax, xlabel: str, ylabel: str, title: str, legend_size: int = 8):
    """Labels, a floor at 0, grid, legend and title: the common end of a line plot (room at
    the left for a y label of up to three lines)."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=legend_size, loc="best")
    ax.set_title(title, fontsize=10)
    return _margins(fig, left=0.6 + 0.2 * (ylabel.count("\n") + 1), right=0.2, bottom=0.55,
                    top=0.4)  # fmt: skip
