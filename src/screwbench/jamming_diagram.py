"""Fig. 7: the jamming quadrangles of linear and screw insertion, with measured points on top."""

from __future__ import annotations

from pathlib import Path
from typing import TypedDict

import numpy as np

from screwbench import theory


class DiagramData(TypedDict):
    """Fig. 7's data (jamming_diagram.json): the friction, depth, radius and r/h, both
    quadrangles' areas (and their ratio) and vertices (F_x/F_z, M_y/(r F_z))."""

    mu: float
    mu_a: float
    depth_mm: float
    radius_mm: float
    r_over_h: float
    area_linear: float
    area_screw: float
    area_ratio: float
    vertices_linear: list[list[float]]
    vertices_screw: list[list[float]]


def diagram_data(mu: float, depth_m: float, radius_m: float, r_over_h: float) -> DiagramData:
    """Areas and vertices of both quadrangles (Eq. 21-25), JSON-ready."""
    linear, screw = theory.jamming_quadrangles(mu, depth_m, radius_m, r_over_h)
    return {
        "mu": mu,
        "mu_a": screw.mu,
        "depth_mm": depth_m * 1e3,
        "radius_mm": radius_m * 1e3,
        "r_over_h": r_over_h,
        "area_linear": linear.area,
        "area_screw": screw.area,
        "area_ratio": screw.area / linear.area,
        "vertices_linear": linear.vertices.tolist(),
        "vertices_screw": screw.vertices.tolist(),
    }


def plot_diagram(
    data: DiagramData, path: Path, points: list[tuple[str, float, float]] | None = None
) -> None:
    """Write the PNG: both quadrangles, and (label, F_x/F_z, M_y/(r F_z)) points if given."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    for vertices, style, label in (
        (data["vertices_linear"], "k-", f"linear (mu = {data['mu']:g})"),
        (
            data["vertices_screw"],
            "r--",
            f"screw r/h = {data['r_over_h']:g} (mu_a = {data['mu_a']:.3g})",
        ),
    ):
        v = np.asarray(vertices)
        closed = np.vstack([v, v[:1]])
        ax.plot(closed[:, 0], closed[:, 1], style, label=label)
    for label, x, y in points or []:
        ax.plot([x], [y], "o", ms=5, label=label)
    ax.axhline(0, color="0.8", lw=0.5)
    ax.axvline(0, color="0.8", lw=0.5)
    ax.set_xlabel("F_x / F_z")
    ax.set_ylabel("M_y / (r F_z)")
    ax.set_title(
        f"Jamming diagram, l = {data['depth_mm']:g} mm, r = {data['radius_mm']:g} mm: "
        f"S_screw / S_linear = {data['area_ratio']:.3f}",
        fontsize=9,
    )
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
