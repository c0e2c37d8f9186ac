"""MAC-matrix plots (matplotlib, Agg canvas, no pyplot state), as the reference document's
figs 3.4, 3.10, 4.8 and 4.18: a coloured matrix with the values written in the cells, or a 3-D
bar chart.  Rows are the first shape set (GVT for a cross-MAC), columns the second.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from flutterlab.errors import FlutterlabError

__all__ = ["plot_mac"]


def _labels(labels, n, default):
    if labels is None:
        return [f"{default}{i + 1}" for i in range(n)]
    out = [str(s) for s in labels]
    if len(out) != n:
        raise FlutterlabError(f"plot_mac: {len(out)} labels for {n} rows/columns")
    return out


_CELL = 0.45  # inches per matrix cell
_MIN_CELL = 0.12
_MIN_CELL_TEXT = 0.3  # below this the values are not written in the cells
_MAX_SIDE = 14.0  # inches of matrix at most (larger matrices get smaller cells)
_FONT = 8.0  # tick label size, points


def _ticks(ax, rl, cl, cell) -> None:
    """Tick labels that do not overlap: every ``step``-th label where one label's height does
    not fit in a cell, column labels turned vertical when the longest is wider than a cell."""
    step = max(1, int(np.ceil(1.4 * _FONT / 72 / cell)))
    wide = _FONT / 72 * 0.62 * max(len(x) for x in cl) > 0.9 * cell
    cx, rx = np.arange(0, len(cl), step), np.arange(0, len(rl), step)
    ax.set_xticks(cx, [cl[i] for i in cx], fontsize=_FONT, rotation=90 if wide else 0)
    ax.set_yticks(rx, [rl[i] for i in rx], fontsize=_FONT)


def plot_mac(mac, row_labels=None, col_labels=None, *, kind: str = "matrix",
             annotate: bool = True, row_title: str = "GVT mode",
             col_title: str = "numerical mode", title: str | None = "MAC", cmap: str = "viridis",
             pairs=None, path=None) -> Figure:
    """Plot a (cross- or auto-) MAC matrix.

    Parameters
    ----------
    mac : (n_rows, n_cols) array in [0, 1]
    row_labels, col_labels : labels (default 1..n); e.g. the GVT and FEM mode numbers
    kind : "matrix" (coloured cells with values) or "bar3d" (3-D bars, height = MAC)
    annotate : write the values in the cells ("matrix" only)
    row_title, col_title, title : axis and figure titles
    cmap : matplotlib colormap name
    pairs : ModePairing, optional
        Outline the paired cells ("matrix" only).
    path : save the figure there (PNG/PDF/SVG by extension)

    Returns
    -------
    matplotlib.figure.Figure
    """
    M = np.asarray(mac, dtype=float)
    if M.ndim != 2 or M.size == 0 or not np.all(np.isfinite(M)):
        raise FlutterlabError(f"plot_mac: need a finite 2-D MAC matrix, got shape {M.shape}")
    if kind not in ("matrix", "bar3d"):
        raise FlutterlabError(f"plot_mac: kind {kind!r} must be 'matrix' or 'bar3d'")
    nr, nc = M.shape
    rl = _labels(row_labels, nr, "")
    cl = _labels(col_labels, nc, "")
    from matplotlib import colormaps
    cm = colormaps[cmap]
    cell = float(np.clip(_MAX_SIDE / max(nr, nc), _MIN_CELL, _CELL))
    lab_in = _FONT / 72 * 0.62 * max(len(x) for x in rl + cl)  # longest label, inches
    fig = Figure(figsize=(nc * cell + lab_in + 2.2, nr * cell + lab_in + 1.2),
                 layout="constrained")
    FigureCanvasAgg(fig)
    if kind == "matrix":
        ax = fig.add_subplot(1, 1, 1)
        im = ax.imshow(M, vmin=0.0, vmax=1.0, cmap=cm, origin="upper", aspect="equal")
        fig.colorbar(im, ax=ax, label="MAC")
        _ticks(ax, rl, cl, cell)
        if annotate and cell >= _MIN_CELL_TEXT:
            for i in range(nr):
                for j in range(nc):
                    ax.text(j, i, f"{M[i, j]:.2f}", ha="center", va="center",
                            fontsize=min(7.0, 16 * cell),
                            color="black" if M[i, j] > 0.6 else "white")
        if pairs is not None:
            from matplotlib.patches import Rectangle
            for i, j in zip(pairs.exp_index, pairs.num_index, strict=True):
                ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, ec="red", lw=1.5))
    else:
        ax = fig.add_subplot(1, 1, 1, projection="3d")
        jj, ii = np.meshgrid(np.arange(nc), np.arange(nr))
        x, y, h = jj.ravel(), ii.ravel(), M.ravel()
        ax.bar3d(x - 0.4, y - 0.4, np.zeros_like(h), 0.8, 0.8, h, color=cm(h), shade=True)
        ax.set_zlim(0.0, 1.0)
        _ticks(ax, rl, cl, cell)
        ax.set_zlabel("MAC")
    ax.set_xlabel(col_title)
    ax.set_ylabel(row_title)
    if title:
        ax.set_title(title)
    if path is not None:
        from flutterlab.io.results import save_png

        save_png(fig, path)
    return fig
