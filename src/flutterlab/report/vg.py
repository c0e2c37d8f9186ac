"""V-g, V-f and k-g plots of flutter results (matplotlib, Agg canvas, no pyplot state).

The figures of the reference document's chapter 4: damping ``g`` and frequency against velocity
for each tracked branch (one colour and line style per branch, the same in both panels, listed
in a legend beside the axes), flutter and divergence points from
:func:`flutterlab.flutter.find_crossings` and the crossings of a required damping marked and
annotated with their velocity and frequency; for K/KE results also ``g`` against ``1/k``.
Non-converged (PK) or unphysical (K) roots are drawn as crosses, and ambiguous tracking as open
circles, so that nothing is hidden.

Abscissa of PK/PKNL results: a PKNL loop is a list of (density, Mach, velocity) triples
(MSC Nastran Aeroelastic Analysis User's Guide, sec. "PKNL method"), so its velocity need not be
monotonic (0012_flutter's altitude sweep at Mach 0.5 goes 152.4 -> 147.5 -> 174.8 m/s) and a
line drawn against velocity folds back on itself.  Such a loop (PK or PKNL, velocity not strictly
monotonic) is drawn against the sweep point number, the parameter the analyst stepped, with the
velocity of each point as tick labels on the top axis and a note giving the velocity and density
path; a loop whose velocity is strictly monotonic is drawn against velocity.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter

from flutterlab.errors import ModelError
from flutterlab.flutter.crossings import find_crossings
from flutterlab.flutter.results import Crossing, FlutterResult
from flutterlab.report.labels import velocity_axis_label

__all__ = ["plot_vg", "plot_kg", "plot_modes_study", "branch_styles"]

_LINESTYLES = ("-", "--", "-.", ":")
_XAXES = ("auto", "velocity", "point")
UNSTABLE_TOL = 1e-6
"""A branch whose damping at its first point exceeds this is marked unstable from the start
(the ``zero_tol`` of :func:`~flutterlab.flutter.find_crossings`: rigid-body roots print
``g ~ 1e-9`` of either sign)."""


def branch_styles(n: int) -> list[tuple[tuple, str]]:
    """``(colour, line style)`` of ``n`` branches: the ten distinct colours of the qualitative
    map ``tab10``, repeated with a new line style for each further ten branches (``tab20``
    pairs near-identical shades, which cannot be told apart in a crowded V-g plot)."""
    from matplotlib import colormaps
    cmap = colormaps["tab10"]
    return [(cmap(i % 10), _LINESTYLES[(i // 10) % len(_LINESTYLES)]) for i in range(n)]


def _loop_rows(res: FlutterResult, loop: int, modes=None):
    """Rows of ``res`` that belong to ``loop`` and the 0-based columns of ``modes`` (1-based,
    default all); an unknown loop is an error."""
    rows = np.flatnonzero(res.loop == loop)
    if rows.size == 0:
        raise ModelError(f"loop {loop} not in the result (0..{len(res.loops) - 1})")
    cols = list(range(res.n_modes)) if modes is None else [int(m) - 1 for m in modes]
    for c in cols:
        if not 0 <= c < res.n_modes:
            raise ModelError(f"mode {c + 1} not in 1..{res.n_modes}", field="modes")
    return rows, cols


def _by_point(res: FlutterResult, rows, xaxis: str) -> bool:
    """Draw the loop against the point number (see the module docstring)?"""
    if xaxis not in _XAXES:
        raise ModelError(f"xaxis {xaxis!r} must be one of {', '.join(_XAXES)}", field="xaxis")
    if res.method in ("K", "KE") or xaxis == "velocity":
        return False  # K/KE: each root has its own velocity; branches are sorted by it
    if xaxis == "point":
        return True
    dv = np.diff(res.velocity[rows, 0])
    return not (np.all(dv > 0) or np.all(dv < 0))


def _turning_points(v: np.ndarray) -> np.ndarray:
    """First, last and every value where the sweep reverses direction (flat runs ignored)."""
    d = np.sign(np.diff(v))
    nz = np.flatnonzero(d)
    turns = nz[1:][d[nz[1:]] != d[nz[:-1]]]
    return v[np.concatenate([[0], turns, [v.size - 1]])]


def _path_note(res: FlutterResult, rows, vref: float, units: str | None) -> str:
    v = _turning_points(res.velocity[rows, 0] / vref)
    rho = res.density[rows]
    return (f"{res.method} sweeps (density, Mach, velocity) points: drawn against the point "
            f"number, velocity of each point on the top axis.\nvelocity "
            f"{' -> '.join(f'{x:.4g}' for x in v)} [{units or 'deck units'}], density ratio "
            f"{rho[0]:.3g} -> {rho[-1]:.3g}, Mach {res.mach[rows[0]]:g} -> "
            f"{res.mach[rows[-1]]:g}")


def _crossing_x(cr: Crossing, rows, by_point: bool, vref: float) -> float:
    if not by_point:
        return cr.velocity / vref
    return float(np.searchsorted(rows, cr.points[0]) + 1 + cr.fraction)


def _mark_crossings(axg, axf, crs, rows, by_point, vref, units) -> list[Line2D]:
    """Marker + annotation (branch, V, f) of each crossing in both panels; the legend
    handles of the kinds drawn.  ``g = 0``: black circle (flutter) or diamond (divergence),
    text below; ``g = g_required``: red triangle, text above."""
    vu = f" {units}" if units else ""
    kinds = {}
    for cr in crs:
        req = cr.g_required != 0.0
        mk = "^" if req else ("D" if cr.kind == "divergence" else "o")
        col = "r" if req else "k"
        x = _crossing_x(cr, rows, by_point, vref)
        for ax, y in ((axg, cr.g_required), (axf, cr.frequency_hz)):
            ax.plot(x, y, mk, color=col, ms=8, mfc="none", mew=1.5, zorder=5)
        head = f"g={cr.g_required:g}" if req else cr.kind
        tail = "" if cr.direction == "onset" else " (offset)"
        tail += "" if cr.reliable else " ?"
        axg.annotate(f"{head} m{cr.mode}{tail}\nV={cr.velocity / vref:.4g}{vu}\n"
                     f"f={cr.frequency_hz:.3g} Hz", (x, cr.g_required),
                     textcoords="offset points", xytext=(6, 6 if req else -6),
                     va="bottom" if req else "top", fontsize=7, color=col, zorder=6,
                     bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.75))
        label = (f"crossing of g = {cr.g_required:g}" if req else
                 f"{cr.kind} point (g = 0)")
        kinds.setdefault(label, Line2D([], [], marker=mk, color=col, mfc="none", ls="none",
                                       mew=1.5, label=label))
    if any(not cr.reliable for cr in crs):
        kinds["?"] = Line2D([], [], ls="none", label="? = bracketing roots not converged or "
                            "tracking ambiguous")
    return list(kinds.values())


def _legend(fig: Figure, handles: list, title: str | None = None) -> None:
    """One legend in its own column right of the axes (constrained layout)."""
    ncol = 1 + len(handles) // 32
    fig.legend(handles=handles, loc="outside right upper", fontsize=7, ncol=ncol,
               title=title, title_fontsize=7, frameon=False)


def _save(fig: Figure, path) -> None:
    if path is not None:
        from flutterlab.io.results import save_png

        FigureCanvasAgg(fig)
        save_png(fig, path)


def _new_figure(size) -> Figure:
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _point_axis(axg, axf, res, rows, vref, units) -> None:
    """Point-number abscissa: velocity tick labels on top of the damping panel, a note."""
    idx = np.arange(1, rows.size + 1)
    v = res.velocity[rows, 0] / vref
    sec = axg.secondary_xaxis("top")
    sec.xaxis.set_major_formatter(FuncFormatter(
        lambda x, _: f"{np.interp(x, idx, v):.4g}" if 1 <= x <= idx[-1] else ""))
    sec.set_xlabel(f"{velocity_axis_label(units, vref)} at the point", fontsize=9)
    axf.set_xlabel(f"{res.method} point number (FLFACT order of the density / Mach / velocity "
                   "lists)")
    axf.text(0.0, -0.16, _path_note(res, rows, vref, units), transform=axf.transAxes,
             fontsize=7, va="top", ha="left")


def plot_vg(res: FlutterResult, crossings: list[Crossing] | None = None, loop: int = 0,
            modes=None, vref: float = 1.0, g_required: float | None = None,
            velocity_label: str | None = None, title: str | None = None, path=None, *,
            units: str | None = None, required: list[Crossing] | None = None,
            vlines=(), xaxis: str = "auto", glim: tuple[float, float] | None = None) -> Figure:
    """V-g and V-f diagram of one loop.

    Parameters
    ----------
    res : FlutterResult
    crossings : list of Crossing, optional
        Points to mark and annotate (those of ``loop``), usually ``find_crossings(res)``.
    loop : int
        Loop index (see :attr:`FlutterResult.loops`).
    modes : iterable of int, optional
        1-based modes to draw (default all).
    vref : float
        Velocities are divided by ``vref`` (PARAM VREF).
    g_required : float, optional
        Draw a horizontal line at this damping (e.g. 0.03) and mark its crossings: ``required``
        or, when that is not given, ``find_crossings(res, g_required)``.
    velocity_label : str, optional
        Velocity axis label; default from ``units`` (:func:`~flutterlab.report.labels.
        velocity_axis_label`).
    title : str, optional
        Figure title.
    path : str or Path, optional
        Save the figure there (PNG/PDF/SVG by extension).
    units : str, optional
        Units of the plotted velocities (after ``vref``), e.g. ``"m/s"``; the deck's own units
        are not known to flutterlab, so the default label says ``[deck units]``.
    required : list of Crossing, optional
        Crossings of ``g_required`` (``SubcaseFlutter.required``).
    vlines : sequence of (float, str)
        Reference velocities (same units as the plot) drawn as dotted vertical lines and listed
        in the legend, e.g. ``[(41.5, "wind tunnel 41.5 m/s")]``.
    xaxis : {"auto", "velocity", "point"}
        Abscissa of PK/PKNL loops (see the module docstring); K/KE always use velocity.
    glim : (float, float), optional
        Damping axis limits, e.g. ``(-0.3, 0.3)`` when real roots (whose ``g`` is NASTRAN's
        per-chord decay, not ``2 zeta``) stretch the axis; default: every root in view.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes (damping, frequency); the legend is a figure legend beside them.
    """
    rows, cols = _loop_rows(res, loop, modes)
    by_point = _by_point(res, rows, xaxis)
    vel = res.velocity[rows] / vref
    X = np.broadcast_to(np.arange(1.0, rows.size + 1)[:, None], vel.shape) if by_point else vel
    fig = _new_figure((10.5, 8.5))
    axg, axf = fig.subplots(2, 1, sharex=True)
    styles = branch_styles(res.n_modes)
    handles = []
    marks = {"x": False, "o": False, ">": False}
    kmeth = res.method in ("K", "KE")
    for c in cols:
        x, g, f = X[:, c], res.damping[rows, c], res.frequency[rows, c]
        order = np.argsort(x, kind="stable") if kmeth else np.arange(x.size)
        color, ls = styles[c]
        i0 = np.argmin(np.where(np.isfinite(vel[:, c]), vel[:, c], np.inf)) if kmeth else 0
        lab = f"mode {c + 1}: {f[i0]:.3g} Hz"
        handles += axg.plot(x[order], g[order], color=color, ls=ls, lw=1.5, label=lab)
        axf.plot(x[order], f[order], color=color, ls=ls, lw=1.5)
        gs = g[order]
        fin = np.flatnonzero(np.isfinite(gs))
        if fin.size and gs[fin[0]] > UNSTABLE_TOL:
            marks[">"] = True
            axg.plot(x[order][fin[0]], gs[fin[0]], ">", color=color, mec="k", ms=9, zorder=5)
        bad = ~res.converged[rows, c]
        if np.any(bad):
            marks["x"] = True
            axg.plot(x[bad], g[bad], "x", color=color, ms=6)
            axf.plot(x[bad], f[bad], "x", color=color, ms=6)
        if res.tracking_ambiguous is not None:
            amb = res.tracking_ambiguous[rows, c]
            if np.any(amb):
                marks["o"] = True
                axg.plot(x[amb], g[amb], "o", mfc="none", color=color, ms=6)
    if marks[">"]:
        handles.append(Line2D([], [], marker=">", color="0.6", mec="k", ls="none", ms=8,
                              label="g > 0 at the first point: unstable, no crossing"))
    if marks["x"]:
        handles.append(Line2D([], [], marker="x", color="0.3", ls="none",
                              label="not converged (PK) / unphysical (K)"))
    if marks["o"]:
        handles.append(Line2D([], [], marker="o", mfc="none", color="0.3", ls="none",
                              label="mode tracking ambiguous"))
    keep = set(range(1, res.n_modes + 1)) if modes is None else {int(m) for m in modes}
    crs = list(crossings or [])
    if g_required:
        crs += (required if required is not None else find_crossings(res, g_required))
    crs = [cr for cr in crs if cr.loop == loop and cr.mode in keep]
    handles += _mark_crossings(axg, axf, crs, rows, by_point, vref, units)
    axg.axhline(0.0, color="0.5", lw=0.8)
    if g_required:
        axg.axhline(g_required, color="r", lw=0.8, ls="--")
        handles.append(Line2D([], [], color="r", lw=0.8, ls="--",
                              label=f"required damping g = {g_required:g}"))
    for v, label in vlines:
        for ax in (axg, axf):
            ax.axvline(v, color="k", ls=":", lw=1.0)
        handles.append(Line2D([], [], color="k", ls=":", lw=1.0, label=label))
    axg.set_ylabel("damping g = 2 zeta [-]")
    axf.set_ylabel("frequency [Hz]")
    if glim is not None:
        axg.set_ylim(*glim)
    if by_point:
        _point_axis(axg, axf, res, rows, vref, units)
    else:
        axf.set_xlabel(velocity_label or velocity_axis_label(units, vref))
    axg.grid(True, alpha=0.3)
    axf.grid(True, alpha=0.3)
    _legend(fig, handles, title="branch: f at the lowest V" if kmeth else
            "branch: f at the first point")
    if title is None:
        rho, mach = res.loops[loop]
        title = f"{res.method} V-g / V-f" + ("" if np.isnan(rho) else
                                           f"  (density ratio {rho:g}, Mach {mach:g})")
    fig.suptitle(title)
    _save(fig, path)
    return fig


def plot_kg(res: FlutterResult, loop: int = 0, modes=None, title: str | None = None,
            path=None) -> Figure:
    """Damping against ``1/k`` (``k = omega (REFC/2) / V``) for a K/KE (or PK) result.

    Parameters
    ----------
    res : FlutterResult
    loop : int
    modes : iterable of int, optional
    title : str, optional
    path : str or Path, optional
        Save the figure there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rows, cols = _loop_rows(res, loop, modes)
    fig = _new_figure((9, 5))
    ax = fig.subplots()
    styles = branch_styles(res.n_modes)
    handles = []
    for c in cols:
        k = res.kfreq[rows, c]
        with np.errstate(divide="ignore"):
            ik = np.where(k > 0, 1.0 / np.where(k > 0, k, 1.0), np.nan)
        order = np.argsort(ik)
        color, ls = styles[c]
        handles += ax.plot(ik[order], res.damping[rows, c][order], color=color, ls=ls,
                           label=f"mode {c + 1}")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("1/k = V / (omega REFC/2) [-]")
    ax.set_ylabel("damping g = 2 zeta [-]")
    ax.grid(True, alpha=0.3)
    _legend(fig, handles)
    fig.suptitle(title or f"{res.method} k-g")
    _save(fig, path)
    return fig


def plot_modes_study(runs, loop: int = 0, vref: float = 1.0, g_required: float | None = None,
                     path=None, *, units: str | None = None, xaxis: str = "auto") -> Figure:
    """Overlaid V-g / V-f curves of the same flutter solution with different numbers of
    retained modes (the reference document's figures 3.13 / 4.16).

    Parameters
    ----------
    runs : list of (n_modes, FlutterResult)
        Colour = branch (``tab10`` cycle), line style = run.
    loop, vref, g_required, path, units, xaxis
        As :func:`plot_vg`; the abscissa is chosen on the first run.
    """
    fig = _new_figure((10.5, 8.5))
    ax_g, ax_f = fig.subplots(2, 1, sharex=True)
    rows0 = _loop_rows(runs[0][1], loop)[0]
    by_point = _by_point(runs[0][1], rows0, xaxis)
    handles = []
    for i, (n, res) in enumerate(runs):
        rows = _loop_rows(res, loop)[0]
        ls = _LINESTYLES[i % len(_LINESTYLES)]
        for c, (color, _) in enumerate(branch_styles(res.n_modes)):
            v = res.velocity[rows, c] / vref
            x = np.arange(1.0, rows.size + 1) if by_point else v
            order = np.arange(x.size) if by_point else np.argsort(v)
            ax_g.plot(x[order], res.damping[rows, c][order], color=color, ls=ls, lw=1.0)
            ax_f.plot(x[order], res.frequency[rows, c][order], color=color, ls=ls, lw=1.0)
        handles.append(Line2D([], [], color="k", ls=ls, lw=1.0, label=f"{n} modes"))
    ax_g.axhline(0.0, color="0.5", lw=0.8)
    if g_required:
        ax_g.axhline(g_required, color="r", lw=0.8, ls="--")
        handles.append(Line2D([], [], color="r", lw=0.8, ls="--",
                              label=f"required damping g = {g_required:g}"))
    ax_g.set_ylabel("damping g = 2 zeta [-]")
    ax_f.set_ylabel("frequency [Hz]")
    if by_point:
        _point_axis(ax_g, ax_f, runs[0][1], rows0, vref, units)
    else:
        ax_f.set_xlabel(velocity_axis_label(units, vref))
    for a in (ax_g, ax_f):
        a.grid(True, alpha=0.3)
    _legend(fig, handles, title="retained modes\n(colour = branch)")
    fig.suptitle("retained-mode study")
    _save(fig, path)
    return fig
