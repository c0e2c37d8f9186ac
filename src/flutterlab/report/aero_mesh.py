"""Plot of the DLM boxes over the structure with a mode shape splined onto them."""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

from flutterlab.report.labels import length_axis_label, mode_frequency_label

__all__ = ["plot_aero_mesh"]

DEFORMATION_FRACTION = 0.1
"""Default drawing scale: the largest box-corner displacement is drawn as this fraction of the
model's largest extent."""


def plot_aero_mesh(aero, modes, mode: int = 1, scale: float | None = None, path=None, *,
                   units: str | None = None, aero_model=None) -> Figure:
    """3-D view of the DLM boxes and a mode shape splined onto them.

    Drawn: undeformed boxes (grey outline), the boxes displaced along their normals by mode
    ``mode`` through Gkg (``w = T3 - R2 dx``, ``dx`` the corner's streamwise distance from the
    box reference point), the structural grids undeformed (grey dots) and displaced by the same
    mode (red dots).  Use it to see that the spline moves the boxes with the structure.  Axes
    are the basic frame at equal scale.

    CAERO2 bodies (``aero.bodies``): the body axis (black dash-dot), its half-width outline (the
    slender-element end stations as rings of radius LRSB / WIDTH, joined by the four generator
    lines in the aerodynamic xy and xz planes), with ``aero_model`` the interference tube of a
    body with interference elements (dashed orange ellipses at the NINT / LINT stations:
    half-width LRIB / WIDTH along y, AR times it along z, MSC QRG PAERO2) and, with a mode,
    the slender-element centres displaced by ``Gkg_bodies`` (blue).  Each body's artists carry
    the gid ``"CAERO2 <eid> axis"``, ``"... outline"``, ``"... interference"`` and
    ``"... displaced"``.

    Parameters
    ----------
    aero : flutterlab.aero.build.AeroGrid
    modes : Modes or None
        ``None`` or ``mode < 1`` draws the boxes only.
    mode : int
        1-based mode number.
    scale : float, optional
        Factor on the (mass-normalized) shape; default: the largest box-corner displacement is
        drawn as :data:`DEFORMATION_FRACTION` of the largest extent.  The title states it.
    path : str or Path, optional
        Save the figure there.
    units : str, optional
        Length units of the coordinates (e.g. ``"m"``); default ``"deck units"``.
    aero_model : flutterlab.model.aero.AeroModel, optional
        The deck's aerodynamic cards (``model.aero``): the CAERO2 / PAERO2 interference
        elements, which ``aero.bodies`` does not keep, are drawn from it.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(10, 6.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    corners = aero.o_ac + aero.mesh.corners @ aero.R_ac.T
    ax.add_collection3d(Poly3DCollection(corners, facecolor="none", edgecolor="0.6", lw=0.4))
    handles = [Patch(facecolor="none", edgecolor="0.6", label="DLM boxes, undeformed")]
    pts = [corners.reshape(-1, 3)]
    bodies = getattr(aero, "bodies", None)
    title = "DLM boxes"
    if bodies is not None and bodies.n:
        pts += _draw_bodies(ax, aero, aero_model)
        handles += [Line2D([], [], color="k", ls="-.", lw=0.8,
                           label="CAERO2 body axis and half-width outline")]
        if any(c.get_gid().endswith("interference") for c in ax.collections
               if c.get_gid()):
            handles.append(Line2D([], [], color="tab:orange", ls="--", lw=0.8,
                                  label="CAERO2 interference tube (PAERO2 LRIB, AR)"))
        title = "DLM boxes and CAERO2 bodies"
    if modes is not None and modes.n and mode >= 1:
        phik = np.asarray(aero.Gkg @ modes.phi_g[:, mode - 1]).reshape(-1, 2)
        extent = np.ptp(np.concatenate(pts), axis=0).max()
        dx = aero.mesh.corners[:, :, 0] - aero.mesh.ref_point[:, None, 0]
        w = phik[:, 0][:, None] - phik[:, 1][:, None] * dx  # (boxes, 4) normal displacement
        amp = np.abs(w).max()
        tb = None
        if bodies is not None and bodies.n and aero.Gkg_bodies is not None:
            tb = np.asarray(aero.Gkg_bodies @ modes.phi_g[:, mode - 1]).reshape(-1, 2)[:, 0]
            amp = max(amp, np.abs(tb).max())
        s = scale if scale is not None else (
            DEFORMATION_FRACTION * extent / amp if amp > 0 else 1.0)
        n_b = aero.mesh.normal @ aero.R_ac.T
        moved = corners + s * w[:, :, None] * n_b[:, None, :]
        ax.add_collection3d(Poly3DCollection(moved, facecolor=(0.2, 0.4, 0.8, 0.35),
                                             edgecolor="b", lw=0.4))
        if tb is not None:
            pts.append(_draw_body_motion(ax, aero, s * tb))
            handles.append(Line2D([], [], color="b", marker="o", ms=3, lw=1.0,
                                  label="CAERO2 element centres, displaced (Gkg_bodies phi)"))
        ok = np.all(np.isfinite(modes.grid_xyz), axis=1)
        xyz0 = modes.grid_xyz[ok]
        xyz = xyz0 + s * modes.shapes_basic()[ok, :3, mode - 1]
        ax.scatter(*xyz0.T, c="0.55", s=4)
        ax.scatter(*xyz.T, c="r", s=8)
        pts += [moved.reshape(-1, 3), xyz0, xyz]
        handles += [Patch(facecolor=(0.2, 0.4, 0.8, 0.35), edgecolor="b",
                          label="DLM boxes, displaced (Gkg phi, along the box normal)"),
                    Line2D([], [], marker="o", ms=3, color="0.55", ls="none",
                           label="structural grids, undeformed"),
                    Line2D([], [], marker="o", ms=4, color="r", ls="none",
                           label="structural grids, displaced (T1-T3)")]
        f = modes.freq_hz
        title = (f"mode {mode}: {mode_frequency_label(f[mode - 1], np.abs(f).max())}, "
                 f"splined onto the DLM boxes\ndeformation drawn x {s:.3g} "
                 f"(mass-normalized shape; largest "
                 f"{'box / body' if tb is not None else 'box'} displacement "
                 f"{s * amp:.3g} {units or 'deck units'})")
    _equal_limits(ax, np.concatenate(pts))
    for name, setter in (("x", ax.set_xlabel), ("y", ax.set_ylabel), ("z", ax.set_zlabel)):
        setter(length_axis_label(name, units))
    ax.set_title(title, fontsize=10)
    fig.legend(handles=handles, loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    if path is not None:
        from flutterlab.io.results import save_png

        save_png(fig, path)
    return fig


def _body_runs(bodies):
    """(eid, index array) of the first motion run of every body: its geometry (a ZY body carries
    its elements twice, once per motion)."""
    g = bodies.group
    runs = {}
    for k in np.unique(g):
        idx = np.flatnonzero(g == k)
        runs.setdefault(int(bodies.body_id[idx[0]]), idx)
    return sorted(runs.items())


def _ring(x, yc, zc, ry, rz, n: int = 24) -> np.ndarray:
    """(n + 1, 3) closed ellipse in the plane x = const (aerodynamic frame)."""
    t = np.linspace(0.0, 2.0 * np.pi, n + 1)
    return np.column_stack([np.full(n + 1, x), yc + ry * np.cos(t), zc + rz * np.sin(t)])


def _draw_bodies(ax, aero, aero_model) -> list[np.ndarray]:
    """Axis, half-width outline and interference tube of every CAERO2 (basic frame); returns
    the points drawn (for the axis limits)."""
    b = aero.bodies

    def to_basic(p):
        return aero.o_ac + np.asarray(p) @ aero.R_ac.T

    drawn = []
    for eid, idx in _body_runs(b):
        xe = np.r_[b.x1[idx], b.x2[idx][-1]]
        half = 0.5 * b.a0p[idx] * b.length[idx]
        re = np.r_[b.a0[idx] - half, b.a0[idx][-1] + half[-1]]  # half-widths at the stations
        yc, zc = b.ref_point[idx[0], 1:]
        axis = to_basic([[xe[0], yc, zc], [xe[-1], yc, zc]])
        (line,) = ax.plot(*axis.T, color="k", ls="-.", lw=0.8)
        line.set_gid(f"CAERO2 {eid} axis")
        rings = [to_basic(_ring(x, yc, zc, r, r)) for x, r in zip(xe, re, strict=True)]
        sides = [to_basic(np.column_stack([xe, yc + sy * re, zc + sz * re]))
                 for sy, sz in ((1, 0), (-1, 0), (0, 1), (0, -1))]
        outline = Line3DCollection(rings + sides, colors="k", linewidths=0.6)
        outline.set_gid(f"CAERO2 {eid} outline")
        ax.add_collection3d(outline)
        drawn += [axis, *rings]
        tube = _interference_rings(aero_model, eid, xe[0], xe[-1] - xe[0], yc, zc)
        if tube:
            tube = [to_basic(r) for r in tube]
            coll = Line3DCollection(tube, colors="tab:orange", linewidths=0.7, linestyles="--")
            coll.set_gid(f"CAERO2 {eid} interference")
            ax.add_collection3d(coll)
            drawn += tube
    return drawn


def _interference_rings(aero_model, eid: int, x0: float, length: float, yc: float,
                        zc: float) -> list[np.ndarray]:
    """Ellipses at the interference-element end stations of CAERO2 ``eid`` (MSC QRG CAERO2
    NINT / LINT as fractions of X12 from the nose, PAERO2 LRIB / WIDTH half-widths, AR the
    height-to-width ratio of the tube); none without ``aero_model`` or interference elements."""
    caero2 = getattr(aero_model, "caero2", None) or {}
    c = caero2.get(eid)
    if c is None or (not c.nint and c.lint is None):
        return []
    p = aero_model.paero2[c.pid]
    frac = (np.linspace(0.0, 1.0, int(c.nint) + 1) if c.nint
            else np.asarray(c.lint, float).ravel())
    r = (np.full(frac.size, p.width) if p.lrib is None
         else np.asarray(p.lrib, float).ravel())
    if r.size != frac.size:  # the reader's checks make this impossible for a read deck
        return []
    return [_ring(x0 + f * length, yc, zc, ri, p.ar * ri) for f, ri in zip(frac, r, strict=True)]


def _draw_body_motion(ax, aero, t: np.ndarray) -> np.ndarray:
    """Slender-element centres moved by ``t`` (already scaled) along their normals, one line
    per (body, motion) run; returns the moved points."""
    b = aero.bodies
    moved = aero.o_ac + (b.ref_point + t[:, None] * b.normal) @ aero.R_ac.T
    g = b.group
    for k in np.unique(g):
        idx = np.flatnonzero(g == k)
        (line,) = ax.plot(*moved[idx].T, color="b", marker="o", ms=3, lw=1.0)
        line.set_gid(f"CAERO2 {int(b.body_id[idx[0]])} displaced")
    return moved


def _equal_limits(ax, pts: np.ndarray) -> None:
    """Limits around ``pts`` at one scale on all three axes; an axis thinner than 20 % of the
    largest extent is widened to that, so that a flat wing still shows its deformation."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    half = np.maximum(0.5 * (hi - lo), 0.1 * (hi - lo).max())
    mid = 0.5 * (lo + hi)
    ax.set_xlim(mid[0] - half[0], mid[0] + half[0])
    ax.set_ylim(mid[1] - half[1], mid[1] + half[1])
    ax.set_zlim(mid[2] - half[2], mid[2] + half[2])
    ax.set_box_aspect(tuple(half))
