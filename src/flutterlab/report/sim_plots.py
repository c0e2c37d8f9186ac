"""Plots of a simulated tunnel test (reference document figs. 7.5-7.11): time histories of the
aileron command, deflection and controller output and of the accelerometers, and their PSDs
(Welch's averaged periodogram, :func:`scipy.signal.welch`, Hann windows of 8 s, half overlap:
the document's 0.0625-0.125 Hz lines)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from flutterlab.errors import ModelError

__all__ = ["plot_time_histories", "plot_psd", "plot_record", "record_psd",
           "plot_ident_trend"]


def _figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _events(ax, rec):
    for e in rec.events:
        ax.axvline(e.time_s, color={"safety_shot": "r", "controller_on": "g",
                                    "controller_off": "k"}.get(e.kind, "0.6"),
                   lw=0.8, ls="--")


def plot_time_histories(rec, sensors=None):
    """Command, deflection and controller output (deg) and accelerations (g) over time, the
    record's events as vertical lines (red: safety shot, green / black: controller on / off)."""
    sensors = list(rec.sensors if sensors is None else sensors)
    fig = _figure((9, 7))
    ax = fig.subplots(3, 1, sharex=True)
    for j, s in enumerate(rec.surfaces):
        ax[0].plot(rec.time, rec.command_deg[:, j], lw=0.6, label=f"command {s}")
        ax[0].plot(rec.time, rec.encoder_deg[:, j], lw=0.6, label=f"encoder {s}")
        ax[1].plot(rec.time, rec.controller_deg[:, j], lw=0.6, label=f"controller {s}")
    for s in sensors:
        ax[2].plot(rec.time, rec.acc_g[:, rec.sensors.index(s)], lw=0.5, label=s)
    ax[0].set_ylabel("aileron (deg)")
    ax[1].set_ylabel("controller (deg)")
    ax[2].set_ylabel("acceleration (g)")
    ax[2].set_xlabel("time (s)")
    for a in ax:
        _events(a, rec)
        a.legend(fontsize=6, ncol=4, loc="upper right")
        a.grid(alpha=0.3)
    meta = rec.metadata_dict()
    fig.suptitle(f"{meta.get('test_id', '')} controller {meta.get('controller', 'none')}, "
                 f"V = {rec.speed_mps[0]:g} m/s", fontsize=9)
    return fig


def record_psd(rec, channel: str, *, segment_s: float = 8.0):
    """Welch PSD of one channel: an accelerometer name, or ``"command_<surface>"``,
    ``"encoder_<surface>"``, ``"controller_<surface>"``; returns ``(f, P)``."""
    from scipy.signal import welch

    if channel in rec.sensors:
        x = rec.acc_g[:, rec.sensors.index(channel)]
    else:
        kind, _, surf = channel.partition("_")
        arrays = {"command": rec.command_deg, "encoder": rec.encoder_deg,
                  "controller": rec.controller_deg}
        if kind not in arrays or surf not in rec.surfaces:
            raise ModelError(f"no channel {channel!r} in the record (sensors "
                             f"{list(rec.sensors)}, surfaces {list(rec.surfaces)})",
                             card="PLOT", field="channel")
        x = arrays[kind][:, rec.surfaces.index(surf)]
    fs = rec.rate_hz
    n = int(min(len(x), round(segment_s * fs)))
    return welch(x, fs=fs, nperseg=n)


def plot_psd(rec, sensors=None, *, f_max: float = 20.0):
    """PSDs of the accelerations and of the aileron deflections up to ``f_max``."""
    sensors = list(rec.sensors if sensors is None else sensors)
    fig = _figure((9, 6))
    ax = fig.subplots(2, 1, sharex=True)
    for s in sensors:
        f, P = record_psd(rec, s)
        m = f <= f_max
        ax[0].semilogy(f[m], P[m], lw=0.7, label=s)
    for s in rec.surfaces:
        for kind in ("encoder", "controller"):
            f, P = record_psd(rec, f"{kind}_{s}")
            m = f <= f_max
            if np.any(P[m] > 0):
                ax[1].semilogy(f[m], P[m], lw=0.7, label=f"{kind} {s}")
    ax[0].set_ylabel("PSD (g$^2$/Hz)")
    ax[1].set_ylabel("PSD (deg$^2$/Hz)")
    ax[1].set_xlabel("frequency (Hz)")
    for a in ax:
        a.legend(fontsize=6, ncol=4)
        a.grid(alpha=0.3, which="both")
    return fig


#: the files :func:`plot_record` writes
RECORD_PLOTS = ("time_histories.png", "psd.png")


def plot_record(rec, folder, *, force: bool = False) -> list[Path]:
    """Write ``time_histories.png`` and ``psd.png`` of a record into ``folder``.

    Raises
    ------
    OutputExistsError
        A plot file exists and ``force`` is False (checked before anything is drawn).
    """
    from flutterlab.io.results import check_plot_files, save_png

    folder = check_plot_files(folder, RECORD_PLOTS, force)
    paths = [folder / n for n in RECORD_PLOTS]
    for p, fig in zip(paths, (plot_time_histories(rec), plot_psd(rec)), strict=True):
        save_png(fig, p, force=force)
    return paths


def plot_ident_trend(points, *, speed_unit: str = "m/s"):
    """Identified frequency and damping of the critical mode against speed, open and closed
    loop (the document's figs. 7.14 / 7.17): ``points`` are the ``points`` of
    :meth:`flutterlab.ident.campaign.CampaignAnalysis.to_dict` (``velocity``, ``freq_hz``,
    ``zeta``, ``loop``)."""
    fig = _figure((8, 6))
    ax = fig.subplots(2, 1, sharex=True)
    for loop in ("open", "closed"):
        p = [x for x in points if x.get("loop") == loop]
        if p:
            v = [x["velocity"] for x in p]
            ax[0].plot(v, [x["freq_hz"] for x in p], "o", label=f"{loop} loop")
            ax[1].plot(v, [100 * x["zeta"] for x in p], "o", label=f"{loop} loop")
    ax[0].set_ylabel("frequency (Hz)")
    ax[1].set_ylabel("damping (%)")
    ax[1].set_xlabel(f"speed ({speed_unit})")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    return fig
