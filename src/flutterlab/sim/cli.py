"""``flutterlab sim run|campaign``: simulated wind-tunnel tests of the built-in X-DIA model.

``flutterlab sim run xdia --speed 40 --input chirp [--controller ctrl.h5] [--out rec.nc]
[--plot DIR] [--json]`` runs one test (:func:`flutterlab.sim.tunnel.run_tunnel_test`: the ROM at
the test speed, the chain of fig. 7.1 at the loop rate, the 15 m/s switch, the 4 g safety
device) and writes its record (:mod:`flutterlab.sim.records`, resampled to ``--record-rate``,
250 Hz as the tunnel's).  ``--json`` prints::

    {"record": PATH, "peak_g": {"2901": ..., ...}, "safety_shots": [{"time_s": ...}],
     "controller_on": true|false, "stable": true|false, "spectral_radius": ..., "events": [...],
     "notes": [...]}

``flutterlab sim campaign xdia --matrix test_matrix_2020.csv --controllers DIR --out DIR`` runs
every test of the matrix (each speed x gain x delay of a row,
:func:`flutterlab.sim.matrix.expand`) on Dask (:func:`flutterlab.sim.campaign.run_campaign`:
a local cluster of ``--workers`` processes, or ``--scheduler ADDRESS``), resumable, and prints
the summary table (``--json``: one object per test with its matrix row).  A row's controller is
the file ``DIR/<key>.h5`` (:func:`flutterlab.examples.xdia.tunnel.controller_key`: ``sof``,
``ilaf``, ``lqg42``, ``lqg45``, ``soff``, ``sofff``, ...), written by ``flutterlab control
design xdia``; rows whose file is missing are an error naming them, or skipped (and listed)
with ``--skip-missing``.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from flutterlab.console import choice, non_negative_finite, positive_finite, progress
from flutterlab.errors import ModelError

__all__ = ["sim_app", "run_command", "campaign_command"]

sim_app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                      help="Simulated wind-tunnel tests: one test, or a whole test matrix.")

_MODELS = ("xdia",)
_INPUTS = ("chirp", "white-noise", "pulse", "white-noise+pulse", "sine")
_CARD = "SIM"


def _model_option(value: str) -> str:
    if value.strip().lower() not in _MODELS:
        raise typer.BadParameter(f"only the built-in model 'xdia' has a tunnel model, got "
                                 f"{value!r}")
    return value.strip().lower()


def _input_option(value: str) -> str:
    """A built-in input name or a readable time-series file."""
    key = value.strip().lower()
    if key in _INPUTS:
        return key
    p = Path(value)
    if p.suffix.lower() in (".csv", ".txt", ".h5", ".hdf5", ".nc", ".mat"):
        if not p.is_file():
            raise typer.BadParameter(f"input file {value} does not exist")
        return value
    raise typer.BadParameter(f"must be one of {', '.join(_INPUTS)} or a time-series file "
                             f"(.csv, .h5, .nc, .mat), got {value!r}")


def _ramp_option(value: str | None):
    if value is None:
        return None
    parts = value.split(":")
    try:
        v1, t0, t1 = (float(x) for x in parts)
    except ValueError:
        raise typer.BadParameter(f"expected V_END:T_START:T_END, got {value!r}") from None
    if not (np.isfinite([v1, t0, t1]).all() and v1 > 0 and t1 > t0 >= 0):
        raise typer.BadParameter(f"need V_END > 0 and T_END > T_START >= 0, got {value!r}")
    return v1, t0, t1


def _excitation(inp: str, *, rate_hz, seed, duration_s, pattern, amplitude, sine_hz):
    from flutterlab.examples.xdia.tunnel import xdia_excitation
    from flutterlab.sim.excitation import check_nyquist, from_file

    if inp in _INPUTS:
        return xdia_excitation(inp.replace("-", " "), rate_hz=rate_hz, seed=seed,
                               duration_s=duration_s, pattern=pattern,
                               amplitude_deg=amplitude, sine_hz=sine_hz)
    e = from_file(inp, rate_hz=rate_hz)
    check_nyquist(e, rate_hz)
    sig = e.on_surfaces(pattern)
    if amplitude is not None:
        raise ModelError("--amplitude does not apply to a file input", card=_CARD,
                         field="amplitude")
    if duration_s is not None:
        n = int(round(duration_s * rate_hz))
        sig = sig[:n] if n <= sig.shape[0] else np.vstack([sig, np.zeros((n - sig.shape[0],
                                                                         2))])
    return sig, {"input": "file", "input_file": str(inp), "pattern": pattern,
                 "rate_hz": rate_hz}


def _json_doc(path, rec, res) -> dict:
    return {"record": str(path), "peak_g": rec.peak_g,
            "safety_shots": [{"time_s": t} for t in res.safety_shots],
            "controller_on": bool(res.controller_on.any()), "stable": bool(res.stable),
            "spectral_radius": float(res.spectral_radius),
            "events": [{"time_s": t, "kind": k, "detail": d} for t, k, d in res.events],
            "notes": list(res.notes)}


def run_command(model: str, speed: float, inp: str, out: Path, *, controller: Path | None = None,
                gain: float = 1.0, delay_ms: float = 0.0, rate_hz: float = 1000.0,
                record_rate_hz: float = 250.0, duration_s: float | None = None,
                noise_g: float = 0.0, seed: int = 0, pattern: str = "symmetric",
                amplitude: float | None = None, sine_hz: float = 6.0,
                controller_off_s: float | None = None, safety: bool = True, ramp=None,
                plot: Path | None = None, force: bool = False, as_json: bool = False,
                echo=print, tunnel=None) -> dict:
    """One simulated test (module docstring); returns the JSON document.  ``tunnel`` (a
    :class:`flutterlab.sim.tunnel.TunnelModel`) skips building the X-DIA tunnel model."""
    from flutterlab.examples.xdia.tunnel import (
        SENSOR_NAMES,
        load_xdia_design,
        tunnel_model,
    )
    from flutterlab.sim.records import write_record
    from flutterlab.sim.tunnel import (
        SafetyDevice,
        SpeedSchedule,
        TunnelTest,
        result_record,
        run_tunnel_test,
    )

    r, params = _excitation(inp, rate_hz=rate_hz, seed=seed, duration_s=duration_s,
                            pattern=pattern, amplitude=amplitude, sine_hz=sine_hz)
    sched = (SpeedSchedule.constant(speed) if ramp is None else
             SpeedSchedule.ramp(speed, ramp[0], ramp[1], ramp[2]))
    tm = tunnel_model() if tunnel is None else tunnel
    design = None if controller is None else load_xdia_design(controller, tm)
    test = TunnelTest(excitation=r, rate_hz=rate_hz, speed=sched, design=design, gain=gain,
                      delay_s=delay_ms * 1e-3, controller_off_s=controller_off_s,
                      noise_rms_g=noise_g, seed=seed,
                      safety=SafetyDevice() if safety else None)
    res = run_tunnel_test(tm, test)
    meta = {"controller": "none" if controller is None else str(controller),
            "controller_law": "none" if design is None else design.law,
            "gain": float(gain), "delay_ms": float(delay_ms), "speed_mps": float(speed),
            "noise_rms_g": float(noise_g), "model": tm.name, "model_version": tm.version,
            **params}
    rec = result_record(res, sensors=[SENSOR_NAMES[a] for a in tm.accelerometers],
                        rate_hz=None if record_rate_hz == rate_hz else record_rate_hz,
                        metadata=meta)
    path = write_record(out, rec, force=force)
    doc = _json_doc(path, rec, res)
    if plot is not None:
        from flutterlab.report.sim_plots import plot_record

        doc["plots"] = [str(p) for p in plot_record(rec, plot, force=force)]
    if as_json:
        echo(json.dumps(doc, indent=2))
    else:
        echo(format_run(doc))
    return doc


def format_run(doc: dict) -> str:
    lines = [f"record: {doc['record']}",
             f"controller on: {'yes' if doc['controller_on'] else 'no'}; "
             f"stable: {'yes' if doc['stable'] else 'no'} (spectral radius of the last "
             f"segment {doc['spectral_radius']:.6f})",
             "peak acceleration (g): " + ", ".join(f"{k} {v:.3f}"
                                                   for k, v in doc["peak_g"].items())]
    for e in doc["events"]:
        lines.append(f"  t = {e['time_s']:8.3f} s  {e['kind']}: {e['detail']}")
    if not doc["events"]:
        lines.append("  no events")
    lines.extend(f"note: {n}" for n in doc["notes"])
    lines.extend(f"plot: {p}" for p in doc.get("plots", []))
    return "\n".join(lines)


def campaign_command(model: str, matrix: Path, controllers: Path | None, out: Path, *,
                     scheduler: str | None = None, workers: int = 2,
                     duration_s: float | None = None, noise_g: float = 0.0, seed: int = 0,
                     record_rate_hz: float = 250.0, skip_missing: bool = False,
                     resume: bool = True, force: bool = False, as_json: bool = False,
                     echo=print, processes: bool = True) -> list:
    """A whole test matrix (module docstring); returns the outcomes.  ``processes`` False runs
    the local workers as threads of this process (they share its tunnel model)."""
    from flutterlab.examples.xdia.tunnel import controller_key, xdia_run_one
    from flutterlab.sim.campaign import format_summary, outcomes_to_json, run_campaign
    from flutterlab.sim.matrix import expand, read_test_matrix

    specs = expand(read_test_matrix(matrix))
    missing = {}
    for s in specs:
        if s.controller is None:
            continue
        f = None if controllers is None else controllers / f"{controller_key(s.controller)}.h5"
        if f is None or not f.is_file():
            missing.setdefault(s.controller, []).append(s)
    if missing:
        text = "; ".join(f"{label!r} -> {controller_key(label)}.h5 (rows "
                         f"{sorted({s.row.line for s in ss})})" for label, ss in missing.items())
        if not skip_missing:
            raise ModelError(f"{matrix}: controllers not found in {controllers}: {text}",
                             card=_CARD, field="controllers")
        specs = [s for s in specs if s.controller not in missing]
        echo(f"skipped (no controller file): {text}")
    if not specs:
        raise ModelError(f"{matrix}: no test left to run", card=_CARD, field="matrix")
    run_one = functools.partial(xdia_run_one, controllers_dir=None if controllers is None
                                else str(controllers.resolve()), duration_s=duration_s,
                                record_rate_hz=record_rate_hz, noise_rms_g=noise_g, seed=seed)
    outcomes = run_campaign(specs, run_one, out, scheduler=scheduler, n_workers=workers,
                            resume=resume, force=force, processes=processes)
    if as_json:
        echo(json.dumps(outcomes_to_json(outcomes), indent=2))
    else:
        echo(format_summary(outcomes))
    failed = [o for o in outcomes if o.error is not None]
    if failed:
        raise ModelError(f"{len(failed)} of {len(outcomes)} tests failed: "
                         + "; ".join(f"{o.spec.test_id}: {o.error}" for o in failed[:5]),
                         card=_CARD, field="campaign")
    return outcomes


# --------------------------------------------------------------------------------------------
# typer commands
# --------------------------------------------------------------------------------------------
_Model = Annotated[str, typer.Argument(callback=_model_option, metavar="MODEL",
                                       help="the built-in model 'xdia'")]


@sim_app.command("run")
def _run(
    model: _Model,
    speed: Annotated[float, typer.Option("--speed", callback=positive_finite,
                                         help="tunnel speed (m/s)")],
    inp: Annotated[str, typer.Option("--input", callback=_input_option,
                                     metavar="|".join(_INPUTS) + "|FILE",
                                     help="aileron excitation (the document's signals, "
                                          "sec. 6.2) or a time series file")] = "chirp",
    controller: Annotated[Path | None, typer.Option(
        "--controller", metavar="FILE", help="controller file of 'control design' "
                                             "(default: open loop)")] = None,
    gain: Annotated[float, typer.Option("--gain", callback=non_negative_finite,
                                        help="gain scale of the controller")] = 1.0,
    delay_ms: Annotated[float, typer.Option("--delay-ms", callback=non_negative_finite,
                                            help="added delay (ms)")] = 0.0,
    out: Annotated[Path | None, typer.Option("--out", metavar="FILE",
                                             help="record file (netCDF/HDF5)")] = None,
    rate: Annotated[float, typer.Option("--rate", callback=positive_finite,
                                        help="loop rate (Hz)")] = 1000.0,
    record_rate: Annotated[float, typer.Option("--record-rate", callback=positive_finite,
                                               help="rate of the record (Hz)")] = 250.0,
    duration: Annotated[float | None, typer.Option(
        "--duration", callback=positive_finite, help="trim or pad the input to this (s)")] = None,
    noise: Annotated[float, typer.Option("--noise-g", callback=non_negative_finite,
                                         help="sensor noise RMS (g)")] = 0.0,
    seed: Annotated[int, typer.Option("--seed", help="seed of the noises")] = 0,
    pattern: Annotated[str, typer.Option("--pattern", callback=choice("symmetric",
                                                                      "antisymmetric"),
                                         help="symmetric or antisymmetric ailerons")
                       ] = "symmetric",
    amplitude: Annotated[float | None, typer.Option(
        "--amplitude", callback=positive_finite,
        help="amplitude (deg; the RMS for white noise) instead of the document's")] = None,
    sine_hz: Annotated[float, typer.Option("--sine-hz", callback=positive_finite,
                                           help="frequency of the sine input")] = 6.0,
    controller_off: Annotated[float | None, typer.Option(
        "--controller-off", callback=non_negative_finite,
        help="open the switch at this time (s): 'controller on then off'")] = None,
    ramp: Annotated[str | None, typer.Option(
        "--ramp", metavar="V_END:T_START:T_END", help="ramp the speed to V_END")] = None,
    no_safety: Annotated[bool, typer.Option("--no-safety",
                                            help="disable the 4 g safety device")] = False,
    plot: Annotated[Path | None, typer.Option(
        "--plot", metavar="DIR", help="time histories and PSDs (figs 7.5-7.11) into DIR")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite existing files")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Simulate one wind-tunnel test and write its record."""
    from flutterlab.io.inputs import check_input_file
    from flutterlab.io.results import check_output_path, check_plot_files

    if controller is not None:
        check_input_file(controller, "controller file")
    if out is None:
        tag = Path(inp).stem if inp not in _INPUTS else inp.replace("+", "_")
        out = Path(f"xdia_{tag}_v{speed:g}.nc")
    check_output_path(out, force)
    if plot is not None:
        from flutterlab.report.sim_plots import RECORD_PLOTS

        check_plot_files(plot, RECORD_PLOTS, force)
    if controller_off is not None and controller is None:
        raise typer.BadParameter("needs --controller", param_hint="--controller-off")
    ramp_v = _ramp_option(ramp)
    if record_rate > rate:
        raise typer.BadParameter(f"must not exceed the loop rate {rate:g} Hz",
                                 param_hint="--record-rate")
    with progress("sim run: X-DIA tunnel model, test"):
        run_command(model, speed, inp, out, controller=controller, gain=gain,
                    delay_ms=delay_ms, rate_hz=rate, record_rate_hz=record_rate,
                    duration_s=duration, noise_g=noise, seed=seed, pattern=pattern,
                    amplitude=amplitude, sine_hz=sine_hz, controller_off_s=controller_off,
                    safety=not no_safety, ramp=ramp_v, plot=plot, force=force,
                    as_json=as_json, echo=typer.echo)


@sim_app.command("campaign")
def _campaign(
    model: _Model,
    matrix: Annotated[Path, typer.Option("--matrix", metavar="CSV",
                                         help="test matrix (fig. 6.10 format)")],
    out: Annotated[Path, typer.Option("--out", metavar="DIR", help="folder of the records")],
    controllers: Annotated[Path | None, typer.Option(
        "--controllers", metavar="DIR", help="folder of the controller files (<key>.h5)")
    ] = None,
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", metavar="ADDRESS", help="an existing Dask scheduler (tcp://host:port)")
    ] = None,
    workers: Annotated[int, typer.Option("--workers", min=1,
                                         help="local Dask workers")] = 2,
    duration: Annotated[float | None, typer.Option(
        "--duration", callback=positive_finite, help="trim each input to this (s)")] = None,
    noise: Annotated[float, typer.Option("--noise-g", callback=non_negative_finite,
                                         help="sensor noise RMS (g)")] = 0.0,
    seed: Annotated[int, typer.Option("--seed", help="seed of the noises")] = 0,
    record_rate: Annotated[float, typer.Option("--record-rate", callback=positive_finite,
                                               help="rate of the records (Hz)")] = 250.0,
    skip_missing: Annotated[bool, typer.Option(
        "--skip-missing", help="skip rows whose controller file is missing")] = False,
    no_resume: Annotated[bool, typer.Option("--no-resume",
                                            help="do not skip finished tests")] = False,
    force: Annotated[bool, typer.Option("--force", help="rerun and replace every record")
                     ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Run a whole test matrix on Dask (resumable) and print the summary."""
    from flutterlab.io.inputs import check_input_file
    from flutterlab.io.results import check_output_path

    check_input_file(matrix, "test matrix")
    if controllers is not None and not controllers.is_dir():
        raise typer.BadParameter(f"{controllers} is not a folder", param_hint="--controllers")
    check_output_path(out, kind="dir")
    campaign_command(model, matrix, controllers, out, scheduler=scheduler, workers=workers,
                     duration_s=duration, noise_g=noise, seed=seed,
                     record_rate_hz=record_rate, skip_missing=skip_missing,
                     resume=not no_resume, force=force, as_json=as_json, echo=typer.echo)
