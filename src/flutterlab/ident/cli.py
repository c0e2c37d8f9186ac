"""``flutterlab ident frf|arx|campaign``: identification of test records (reference document
ch. 7.2-7.3).

``flutterlab ident frf REC --input encoder_left --output acc_2901 [--estimator H1]
[--order P] [--plot DIR] [--json]``: the FRF of one channel pair (:func:`flutterlab.ident.frf.
frf`, ``tfestimate``'s defaults) and, with ``--order``, its ARX fit (the plot of fig. 7.3).

``flutterlab ident arx REC --order 100 [--input ...] [--output ...] [--rate HZ] [--json]``:
an ARX model (eq. 7.3) and its poles; ``--json`` prints ``{"order", "na", "nb", "nk",
"poles": [{"freq_hz", "zeta", "stable"}], "fit_s", "fit_pct", "aic", ...}``.

``flutterlab ident campaign DIR [--controller SOF] [--json] [--plot DIR]``: every record
(``*.nc``) of ``DIR`` (``--controller`` keeps those whose metadata ``controller`` is that
name, ``none`` the open-loop ones) through :func:`flutterlab.ident.campaign.analyze_campaign`:
frequency and damping of the critical mode vs speed, the extrapolated flutter speed and the
identified loop's margins; ``--plot`` writes ``freq_damping.png`` (figs. 7.14-7.17) and, with
closed-loop records, ``margins.png``.

Options are checked before any work; plots go into the folder atomically and an existing plot
is replaced only with ``--force``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from flutterlab.console import choice, positive_finite
from flutterlab.errors import FlutterlabError, ModelError
from flutterlab.io.results import check_plot_files, save_png

__all__ = ["ident_app", "frf_command", "arx_command", "ident_campaign_command"]

ident_app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                        help="Identification of test records: FRFs, ARX models, campaigns.")

_CARD = "IDENT"


def _band_option(value: str | None):
    if value is None:
        return None
    try:
        lo, hi = (float(x) for x in value.split(","))
    except ValueError:
        raise typer.BadParameter(f"expected LOW,HIGH in Hz, got {value!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
        raise typer.BadParameter(f"need 0 <= LOW < HIGH, got {value!r}")
    return lo, hi


def _names_option(value: str | None):
    if value is None:
        return None
    names = [x.strip() for x in value.split(",") if x.strip()]
    if not names:
        raise typer.BadParameter(f"expected a comma-separated list, got {value!r}")
    return names


def _plot_paths(folder: Path | None, names, force: bool) -> list[Path]:
    """Check the plot folder and files before any work (no file is written here)."""
    if folder is None:
        return []
    folder = check_plot_files(folder, names, force)
    return [folder / n for n in names]


def _figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _channels(ts, inp: str, out: str):
    miss = [c for c in (inp, out) if c not in ts]
    if miss:
        raise ModelError(f"no channel(s) {miss} (channels: {', '.join(ts.names)})",
                         card=_CARD, field="channel", source=ts.source)
    return ts[inp], ts[out]


def _read(rec: Path):
    from flutterlab.ident.data import read_timeseries
    from flutterlab.io.inputs import check_input_file

    check_input_file(rec, "record")
    return read_timeseries(rec)


def _arx_on(ts, inp, out, order, rate_hz):
    from flutterlab.ident.campaign import _decimate, identify

    x = np.column_stack(_channels(ts, inp, out))
    x, dt = _decimate(x, ts.fs, rate_hz, ts.source)
    return identify(x[:, 0], x[:, 1], dt, order=order, source=ts.source)


# ----------------------------------------------------------------------------- frf
def frf_command(rec: Path, inp: str, out: str, *, estimator: str = "H1",
                nperseg: int | None = None, order: int | None = None,
                rate_hz: float | None = None, plot: Path | None = None, force: bool = False,
                as_json: bool = False, echo=print) -> dict:
    """FRF of ``out`` over ``inp`` of a record, and the ARX fit with ``order``."""
    from flutterlab.ident.frf import frf

    paths = _plot_paths(plot, ["frf.png"], force)
    ts = _read(rec)
    u, y = _channels(ts, inp, out)
    F = frf(u, y, ts.fs, estimator=estimator, nperseg=nperseg)
    H = F.H[:, 0, 0]
    doc = {"record": str(rec), "input": inp, "output": out, "estimator": estimator,
           "fs": ts.fs, "nperseg": F.nperseg, "n_averages": F.n_averages,
           "units": f"{ts.unit(out) or '-'} / {ts.unit(inp) or '-'}",
           "f": F.f.tolist(), "mag": np.abs(H).tolist(),
           "phase_deg": np.degrees(np.angle(H)).tolist(),
           "coherence": F.coherence[:, 0].tolist(), "flags": list(F.flags)}
    model = None
    if order is not None:
        model = _arx_on(ts, inp, out, order, rate_hz)
        doc["arx"] = {"order": list(model.order), "method": model.method,
                      "fit_pct": model.fit_pct if math.isfinite(model.fit_pct) else None,
                      "dt": model.dt, "flags": list(model.flags)}
    if paths:
        fig = _figure((8, 6))
        a1, a2 = fig.subplots(2, 1, sharex=True)
        a1.semilogy(F.f, np.abs(H), label=f"{estimator} estimate")
        a2.plot(F.f, np.degrees(np.angle(H)))
        if model is not None:
            f = F.f[F.f <= 0.5 / model.dt]
            Ha = model.frequency_response(f)
            a1.semilogy(f, np.abs(Ha), "--", label=f"{model.method.upper()} {model.order}")
            a2.plot(f, np.degrees(np.angle(Ha)), "--")
        a1.set_ylabel(f"|H| [{doc['units']}]")
        a2.set_ylabel("phase [deg]")
        a2.set_xlabel("frequency [Hz]")
        a1.set_title(f"{out} / {inp} ({Path(rec).name})")
        a1.legend()
        for a in (a1, a2):
            a.grid(alpha=0.3, which="both")
        doc["plots"] = [str(save_png(fig, paths[0], force=force))]
    if as_json:
        echo(json.dumps(doc))
    else:
        k = int(np.argmax(np.abs(H[1:]))) + 1
        echo(f"FRF {out} / {inp} ({estimator}, {F.n_averages} averages of {F.nperseg} "
             f"samples): peak |H| = {abs(H[k]):.4g} at {F.f[k]:.3f} Hz")
        if model is not None:
            echo(f"{model.method.upper()} {model.order}: simulation fit {model.fit_pct:.1f} %")
        for p in doc.get("plots", []):
            echo(f"plot written: {p}")
    return doc


# ----------------------------------------------------------------------------- arx
def arx_command(rec: Path, inp: str, out: str, *, order: int, rate_hz: float | None = None,
                band_hz=None, as_json: bool = False, echo=print) -> dict:
    """ARX model of ``out`` over ``inp`` and its poles (module docstring)."""
    from flutterlab.ident.arx import arx
    from flutterlab.ident.campaign import _decimate
    from flutterlab.ident.poles import discrete_to_modal

    ts = _read(rec)
    x = np.column_stack(_channels(ts, inp, out))
    x, dt = _decimate(x, ts.fs, rate_hz, ts.source)
    try:
        m = arx(x[:, 0], x[:, 1], int(order), dt=dt, input=inp, outputs=(out,))
    except ModelError as exc:
        raise ModelError(exc.message, card=exc.card or _CARD, field=exc.field or "order",
                         source=str(rec)) from None
    from flutterlab.ident.campaign import _sim_fit

    fit = _sim_fit(np.atleast_2d(m.b)[0], np.atleast_2d(m.a)[0], m.nk, x[:, 0], x[:, 1])
    poles = discrete_to_modal(m.poles(), dt)
    if band_hz is not None:
        poles = [p for p in poles if band_hz[0] <= p.freq_hz <= band_hz[1]]
    doc = {"record": str(rec), "input": inp, "output": out, "order": int(order),
           "na": m.na, "nb": m.nb, "nk": m.nk, "dt": dt,
           "poles": [{"freq_hz": p.freq_hz if math.isfinite(p.freq_hz) else None,
                      "zeta": p.zeta, "stable": p.stable, "oscillatory": p.oscillatory}
                     for p in poles],
           "fit_s": m.fit_s, "fit_pct": fit if math.isfinite(fit) else None,
           "aic": float(np.atleast_1d(m.aic)[0]),
           "method": m.method, "condition": m.condition}
    if as_json:
        echo(json.dumps(doc))
    else:
        echo(f"ARX order {order} (na {m.na}, nb {m.nb}, nk {m.nk}) of {out} / {inp} at "
             f"{1 / dt:g} Hz: fit {fit:.1f} %, AIC {doc['aic']:.4g}, {m.fit_s:.3f} s")
        echo(f"{'freq [Hz]':>10} {'zeta':>9}  stable")
        for p in poles:
            if p.oscillatory:
                echo(f"{p.freq_hz:10.4f} {p.zeta:9.5f}  {'yes' if p.stable else 'NO'}")
    return doc


# ----------------------------------------------------------------------------- campaign
def _select(folder: Path, controller: str | None) -> list:
    from flutterlab.ident.data import read_timeseries

    if not folder.is_dir():
        raise FlutterlabError(f"{folder} is not a folder of records")
    files = sorted(folder.glob("*.nc"))
    if not files:
        raise FlutterlabError(f"no records (*.nc) in {folder}")
    series = [read_timeseries(f) for f in files]
    if controller is None:
        return series
    want = controller.strip().lower()
    keep = [s for s in series if str(s.metadata_dict().get("controller", "none")).strip().lower()
            == want]
    if not keep:
        have = sorted({str(s.metadata_dict().get("controller", "none")) for s in series})
        raise FlutterlabError(f"no record of {folder} has controller {controller!r} (they "
                              f"have: {', '.join(have)})")
    return keep


def _campaign_plots(ca, paths, force) -> list[str]:
    out = []
    fig = _figure((8, 7))
    a1, a2 = fig.subplots(2, 1, sharex=True)
    keys = sorted({(p.loop, p.sensor) for p in ca.points})
    for loop, sensor in keys:
        pts = [p for p in ca.points if p.loop == loop and p.sensor == sensor]
        v = [p.velocity for p in pts]
        style = "o-" if loop == "open" else "s--"
        a1.plot(v, [p.freq_hz for p in pts], style, label=f"{sensor} ({loop} loop)")
        a2.plot(v, [100 * p.zeta for p in pts], style, label=f"{sensor} ({loop} loop)")
    for e in ca.extrapolations:
        a2.axvline(e.velocity, ls=":", color="k" if e.method == "flutter_margin" else "r",
                   label=f"flutter {e.method.replace('_', ' ')}: {e.velocity:.2f} m/s")
    a2.axhline(0.0, color="0.5", lw=0.8)
    a1.set_ylabel("frequency [Hz]")
    a2.set_ylabel("damping ratio [%]")
    a2.set_xlabel("speed [m/s]")
    a1.set_title("critical mode vs speed (identified)")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    out.append(str(save_png(fig, paths[0], force=force)))
    if ca.margins and len(paths) > 1:
        fig = _figure((8, 6))
        b1, b2 = fig.subplots(2, 1, sharex=True)
        for name in sorted({(m.controller, m.loop) for m in ca.margins}):
            ms = [m for m in ca.margins if (m.controller, m.loop) == name]
            lab = f"{name[0] or 'controller'} {name[1]}"
            b1.plot([m.velocity for m in ms], [np.nan if m.gm is None else m.gm for m in ms],
                    "o-", label=lab)
            b2.plot([m.velocity for m in ms],
                    [np.nan if m.pm_deg is None else m.pm_deg for m in ms], "o-", label=lab)
        b1.set_ylabel("gain margin [-]")
        b2.set_ylabel("phase margin [deg]")
        b2.set_xlabel("speed [m/s]")
        for a in (b1, b2):
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        out.append(str(save_png(fig, paths[1], force=force)))
    return out


def ident_campaign_command(folder: Path, *, controller: str | None = None, input: str = "encoder",
                     sensors=("2902", "23"), surfaces=("left", "right"), order: int = 20,
                     rate_hz: float | None = 50.0, band_hz=(3.0, 15.0), method: str = "arx",
                     loop_order: int = 40, loop_rate_hz: float | None = None,
                     plot: Path | None = None, force: bool = False, as_json: bool = False,
                     echo=print) -> dict:
    """Analyse a folder of records (module docstring); returns the JSON document."""
    from flutterlab.ident.campaign import analyze_campaign

    if len(sensors) != len(surfaces):
        raise ModelError(f"{len(sensors)} sensors and {len(surfaces)} surfaces: give one "
                         "surface per sensor", card=_CARD, field="surfaces")
    paths = _plot_paths(plot, ["freq_damping.png", "margins.png"], force)
    series = _select(Path(folder), controller)
    ca = analyze_campaign(series, sensors=sensors, surfaces=surfaces, input=input,
                          band_hz=band_hz, order=order, rate_hz=rate_hz, method=method,
                          loop_order=loop_order, loop_rate_hz=loop_rate_hz)
    doc = ca.to_dict()
    doc["folder"] = str(folder)
    doc["controller"] = controller
    if paths:
        doc["plots"] = _campaign_plots(ca, paths, force)
    if as_json:
        echo(json.dumps(doc))
        return doc
    echo(f"{'V [m/s]':>8} {'loop':>6} {'sensor':>6} {'f [Hz]':>8} {'zeta':>9}")
    for p in ca.points:
        echo(f"{p.velocity:8.2f} {p.loop:>6} {p.sensor:>6} {p.freq_hz:8.4f} {p.zeta:9.5f}")
    if not ca.extrapolations:
        echo("flutter speed: not extrapolated")
    for e in ca.extrapolations:
        sig = "" if not math.isfinite(e.sigma) else f" +- {e.sigma:.2f}"
        echo(f"flutter speed ({e.method.replace('_', ' ')}, extrapolated from "
             f"{', '.join(f'{v:g}' for v in e.velocities)} m/s): {e.velocity:.2f}{sig} m/s")
    if ca.margins:
        echo(f"{'V [m/s]':>8} {'loop':>10} {'GM':>8} {'PM [deg]':>9}  controller")
        for m in ca.margins:
            gm = "-" if m.gm is None else f"{m.gm:.3f}"
            pm = "-" if m.pm_deg is None else f"{m.pm_deg:.2f}"
            echo(f"{m.velocity:8.2f} {m.loop:>10} {gm:>8} {pm:>9}  {m.controller}")
    for f in ca.flags:
        echo(f"note: {f}")
    for p in doc.get("plots", []):
        echo(f"plot written: {p}")
    return doc


# ----------------------------------------------------------------------------- typer
_Rec = Annotated[Path, typer.Argument(metavar="REC", help="a record (.nc, .uff, .csv, .mat)")]
_Json = Annotated[bool, typer.Option("--json", help="print JSON")]
_Rate = Annotated[float | None, typer.Option(
    "--rate", callback=positive_finite,
    help="identify at this rate (Hz; the record decimated by an integer factor)")]


@ident_app.command("frf")
def _frf(
    rec: _Rec,
    inp: Annotated[str, typer.Option("--input", help="input channel")] = "encoder_left",
    out: Annotated[str, typer.Option("--output", help="output channel")] = "acc_2901",
    estimator: Annotated[str, typer.Option("--estimator", metavar="H1|H2|Hv",
                                           callback=choice("H1", "H2", "Hv"),
                                           help="FRF estimator")] = "H1",
    nperseg: Annotated[int | None, typer.Option("--nperseg", min=8,
                                                help="Welch segment length")] = None,
    order: Annotated[int | None, typer.Option("--order", min=1,
                                              help="overlay the ARX fit of this order")] = None,
    rate: _Rate = None,
    plot: Annotated[Path | None, typer.Option("--plot", metavar="DIR",
                                              help="write frf.png (fig. 7.3) into DIR")] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite existing plots")] = False,
    as_json: _Json = False,
) -> None:
    """FRF of one output over one input of a record (and its ARX fit)."""
    frf_command(rec, inp, out, estimator=estimator, nperseg=nperseg, order=order,
                rate_hz=rate, plot=plot, force=force, as_json=as_json, echo=typer.echo)


@ident_app.command("arx")
def _arx(
    rec: _Rec,
    order: Annotated[int, typer.Option("--order", min=1, help="ARX order p (eq. 7.3)")],
    inp: Annotated[str, typer.Option("--input", help="input channel")] = "encoder_left",
    out: Annotated[str, typer.Option("--output", help="output channel")] = "acc_2901",
    rate: _Rate = None,
    band: Annotated[str | None, typer.Option("--band", metavar="LOW,HIGH",
                                             callback=_band_option,
                                             help="list the poles in this band (Hz)")] = None,
    as_json: _Json = False,
) -> None:
    """ARX model of a record and its poles (frequency, damping, stability)."""
    arx_command(rec, inp, out, order=order, rate_hz=rate, band_hz=band, as_json=as_json,
                echo=typer.echo)


@ident_app.command("campaign")
def _campaign(
    folder: Annotated[Path, typer.Argument(metavar="DIR", help="folder of records (*.nc)")],
    controller: Annotated[str | None, typer.Option(
        "--controller", metavar="NAME",
        help="only records of this controller (metadata 'controller'; 'none': open loop)")
    ] = None,
    inp: Annotated[str, typer.Option("--input", metavar="encoder|command",
                                     callback=choice("encoder", "command"),
                                     help="identification input of open-loop records")
                   ] = "encoder",
    sensors: Annotated[str, typer.Option("--sensors", metavar="ID,ID",
                                         callback=_names_option,
                                         help="accelerometers (grid ids)")] = "2902,23",
    surfaces: Annotated[str, typer.Option("--surfaces", metavar="S,S",
                                          callback=_names_option,
                                          help="the aileron of each sensor's wing")
                        ] = "left,right",
    order: Annotated[int, typer.Option("--order", min=1, help="ARX order of the modes")] = 20,
    rate: Annotated[float, typer.Option("--rate", callback=positive_finite,
                                        help="identification rate of the modes (Hz)")] = 50.0,
    band: Annotated[str, typer.Option("--band", metavar="LOW,HIGH", callback=_band_option,
                                      help="band of the modes (Hz)")] = "3,15",
    method: Annotated[str, typer.Option("--method", metavar="arx|armax",
                                        callback=choice("arx", "armax"),
                                        help="identification method")] = "arx",
    loop_order: Annotated[int, typer.Option("--loop-order", min=1,
                                            help="ARX order of the identified loop")] = 40,
    loop_rate: Annotated[float | None, typer.Option(
        "--loop-rate", callback=positive_finite,
        help="identification rate of the loop (Hz; default the record's)")] = None,
    plot: Annotated[Path | None, typer.Option(
        "--plot", metavar="DIR", help="frequency/damping (figs 7.14-7.17) and margin plots")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite existing plots")] = False,
    as_json: _Json = False,
) -> None:
    """Frequency and damping vs speed, extrapolated flutter speed, identified margins."""
    if len(sensors) != len(surfaces):
        raise typer.BadParameter(f"{len(sensors)} sensors need as many surfaces, got "
                                 f"{len(surfaces)}", param_hint="--surfaces")
    if not folder.is_dir():
        raise typer.BadParameter(f"{folder} is not a folder", param_hint="DIR")
    ident_campaign_command(folder, controller=controller, input=inp, sensors=tuple(sensors),
                     surfaces=tuple(surfaces), order=order, rate_hz=rate, band_hz=band,
                     method=method, loop_order=loop_order, loop_rate_hz=loop_rate, plot=plot,
                     force=force, as_json=as_json, echo=typer.echo)
