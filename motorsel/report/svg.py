"""The report's TVMP views written as SVG text directly: a polygon, the manipulability ellipse's
shadow and the target circle on equal axes, the picture `plots.polygons_figure` draws with
matplotlib, in about a millisecond instead of a tenth of a second (a report shows a dozen).
Only this one kind of figure is written so; every other plot is matplotlib's."""

from __future__ import annotations

import re
from html import escape as _escape

import numpy as np

BLUE, RED, GREY = "#1f77b4", "#d62728", "#999999"
W, PLOT = 520, 400  # the image's width and the square plot's side [px]
LEFT, TOP = 80, 40  # the plot's top-left corner [px]
LEGEND_ROW = 22  # [px] per legend entry


def escape(text: str) -> str:
    """Text for SVG: markup escaped, control characters (not allowed in XML) dropped."""
    return _escape(re.sub(r"[\x00-\x08\x0b\x0c\x0e-\x1f]", "", str(text)))


def nice_ticks(lo: float, hi: float, most: int = 9) -> np.ndarray:
    """Round tick values (1, 2, 2.5 or 5 times a power of ten) covering [lo, hi], at most
    `most` of them."""
    span = max(hi - lo, 1e-300)
    for step in sorted({m * 10.0**e for e in range(int(np.floor(np.log10(span / most))) - 1,
                                                   int(np.ceil(np.log10(span))) + 2)
                        for m in (1.0, 2.0, 2.5, 5.0)}):  # fmt: skip
        first, last = np.ceil(lo / step - 1e-9), np.floor(hi / step + 1e-9)
        if last - first + 1 <= most:
            return np.arange(first, last + 1) * step
    return np.array([lo, hi])


def _number(x: float) -> str:
    text = f"{x:.6g}"
    if float(text) == 0:
        return "0"
    return text.replace("-", "\u2212")  # a typeset minus, as matplotlib writes it


def polygon_view_svg(
    polygon: np.ndarray,
    *,
    ellipse_axes=None,
    title: str = "",
    labels=("v_x [m/s]", "v_y [m/s]"),
    target_radius: float | None = None,
    target_label: str = "target",
    one_dimensional: bool = False,
    name: str = "TVMP",
) -> bytes:
    """One TVMP view as SVG bytes: the polygon (its vertices in any order; a segment where
    flat), the ellipse {a0 cos t + a1 sin t} of `ellipse_axes` (2 x 2, semi-axes as rows)
    dashed, the target circle of `target_radius` (a one-dimensional task: the two marks +-r
    on the horizontal axis), the axes through the origin, the legend below."""
    v = np.asarray(polygon, float).reshape(-1, 2)
    target_radius = target_radius if target_radius and target_radius > 0 else None
    t = np.linspace(0.0, 2 * np.pi, 121)
    ell = None
    if ellipse_axes is not None:
        a = np.asarray(ellipse_axes, float)
        ell = np.outer(np.cos(t), a[0]) + np.outer(np.sin(t), a[1])
    pts = [v] + ([ell] if ell is not None else [])
    reach = max([float(np.abs(p).max()) for p in pts if len(p)] + [target_radius or 0.0])
    lim = 1.08 * reach if reach > 0 else 1.0
    ticks = nice_ticks(-lim, lim)

    def x(u):
        return LEFT + (np.asarray(u, float) + lim) / (2 * lim) * PLOT

    def y(u):
        return TOP + (lim - np.asarray(u, float)) / (2 * lim) * PLOT

    def path(p, close: bool) -> str:
        xy = " ".join(f"{a:.2f},{b:.2f}" for a, b in zip(x(p[:, 0]), y(p[:, 1]), strict=True))
        return f'<{"polygon" if close else "polyline"} points="{xy}"'

    out = []
    legend: list[tuple[str, str]] = []  # (the entry's sample, its text)
    clip = 'clip-path="url(#plot)"'
    for k in ticks:  # the grid
        if not one_dimensional:
            out.append(f'<line x1="{LEFT}" x2="{LEFT + PLOT}" y1="{y(k):.2f}" y2="{y(k):.2f}" '
                       'stroke="#b0b0b0" stroke-opacity="0.3" stroke-width="0.8"/>')  # fmt: skip
        out.append(f'<line x1="{x(k):.2f}" x2="{x(k):.2f}" y1="{TOP}" y2="{TOP + PLOT}" '
                   'stroke="#b0b0b0" stroke-opacity="0.3" stroke-width="0.8"/>')  # fmt: skip
    out.append(f'<line x1="{LEFT}" x2="{LEFT + PLOT}" y1="{y(0):.2f}" y2="{y(0):.2f}" '
               f'stroke="{GREY}" stroke-width="0.5"/>')  # fmt: skip
    out.append(f'<line x1="{x(0):.2f}" x2="{x(0):.2f}" y1="{TOP}" y2="{TOP + PLOT}" '
               f'stroke="{GREY}" stroke-width="0.5"/>')  # fmt: skip
    if len(v) >= 3:
        c = v.mean(axis=0)
        v = v[np.argsort(np.arctan2(v[:, 1] - c[1], v[:, 0] - c[0]))]
        out.append(path(v, True) + f' fill="{BLUE}" fill-opacity="0.25" stroke="{BLUE}" '
                   f'stroke-width="1.3" {clip}/>')  # fmt: skip
        legend.append((f'<rect width="26" height="10" y="-5" fill="{BLUE}" '
                       'fill-opacity="0.25"/>', name))  # fmt: skip
    elif len(v):
        out.append(path(v, False) + f' fill="none" stroke="{BLUE}" stroke-width="2.5" {clip}/>')
        legend.append((f'<line x2="26" stroke="{BLUE}" stroke-width="2.5"/>',
                       name if one_dimensional else f"{name} (flat)"))  # fmt: skip
    if ell is not None:
        out.append(path(ell, False) + ' fill="none" stroke="#000" stroke-width="1.2" '
                   f'stroke-dasharray="4.4,1.9" {clip}/>')  # fmt: skip
        legend.append(('<line x2="26" stroke="#000" stroke-width="1.2" '
                       'stroke-dasharray="4.4,1.9"/>',
                       "manipulability ellipse (|q\u0307| \u2264 1 rad/s)"))  # fmt: skip
    if target_radius and one_dimensional:
        for s in (-1, 1):
            out.append(f'<line x1="{x(s * target_radius):.2f}" x2="{x(s * target_radius):.2f}" '
                       f'y1="{y(0) - 9:.2f}" y2="{y(0) + 9:.2f}" stroke="{RED}" '
                       'stroke-width="2"/>')  # fmt: skip
        legend.append((f'<line x1="13" x2="13" y1="-8" y2="8" stroke="{RED}" stroke-width="2"/>',
                       target_label))  # fmt: skip
    elif target_radius:
        r = target_radius / (2 * lim) * PLOT
        out.append(f'<circle cx="{x(0):.2f}" cy="{y(0):.2f}" r="{r:.2f}" fill="none" '
                   f'stroke="{RED}" stroke-width="2" {clip}/>')  # fmt: skip
        legend.insert(0, (f'<line x2="26" stroke="{RED}" stroke-width="2"/>', target_label))
    out.append(f'<rect x="{LEFT}" y="{TOP}" width="{PLOT}" height="{PLOT}" fill="none" '
               'stroke="#000" stroke-width="0.8"/>')  # fmt: skip
    for k in ticks:  # tick marks and labels
        out.append(f'<line x1="{x(k):.2f}" x2="{x(k):.2f}" y1="{TOP + PLOT}" '
                   f'y2="{TOP + PLOT + 4}" stroke="#000" stroke-width="0.8"/>')  # fmt: skip
        out.append(f'<text x="{x(k):.2f}" y="{TOP + PLOT + 18}" text-anchor="middle">'
                   f"{_number(k)}</text>")  # fmt: skip
        if not one_dimensional:
            out.append(f'<line x1="{LEFT - 4}" x2="{LEFT}" y1="{y(k):.2f}" y2="{y(k):.2f}" '
                       'stroke="#000" stroke-width="0.8"/>')  # fmt: skip
            out.append(f'<text x="{LEFT - 7}" y="{y(k) + 4:.2f}" text-anchor="end">'
                       f"{_number(k)}</text>")  # fmt: skip
    out.append(f'<text x="{LEFT + PLOT / 2}" y="{TOP + PLOT + 40}" text-anchor="middle">'
               f"{escape(labels[0])}</text>")  # fmt: skip
    if not one_dimensional:
        cy = TOP + PLOT / 2
        out.append(f'<text x="22" y="{cy}" text-anchor="middle" transform="rotate(-90 22 '
                   f'{cy})">{escape(labels[1])}</text>')  # fmt: skip
    out.append(f'<text x="{LEFT + PLOT / 2}" y="{TOP - 12}" text-anchor="middle" '
               f'font-size="13">{escape(title)}</text>')  # fmt: skip
    top = TOP + PLOT + 70
    for k, (sample, text) in enumerate(legend):
        yy = top + k * LEGEND_ROW
        out.append(f'<g transform="translate({LEFT + 40} {yy})">{sample}</g>')
        out.append(f'<text x="{LEFT + 76}" y="{yy + 4}" font-size="12">{escape(text)}</text>')
    height = top + len(legend) * LEGEND_ROW + 6
    head = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{height}" '
            f'viewBox="0 0 {W} {height}" font-family="DejaVu Sans, Arial, sans-serif" '
            f'font-size="13"><rect width="{W}" height="{height}" fill="#fff"/><defs>'
            f'<clipPath id="plot"><rect x="{LEFT}" y="{TOP}" width="{PLOT}" height="{PLOT}"/>'
            "</clipPath></defs>")  # fmt: skip
    return (head + "".join(out) + "</svg>").encode("utf-8")
