"""The ``flutterlab`` command.

Each sub-command runs one stage on a NASTRAN deck (or a built-in model), prints NASTRAN-style
tables (``--json`` for machine-readable output) and can save its result (``--out``, never
overwriting without ``--force``).  Options and output paths are checked before any work; errors
in the input print one line ``flutterlab: error: ...`` naming the card, id and file line, and
exit with status 2 (:class:`flutterlab.console.CommandGroup`).  Long stages show a progress bar
on stderr when it is a terminal.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import numpy as np
import typer

from flutterlab.console import (
    CommandGroup,
    at_least,
    choice,
    float_list,
    int_list,
    non_negative_finite,
    positive_finite,
    progress,
)
from flutterlab.io.inputs import check_deck_file, read_deck
from flutterlab.io.results import check_output_path, json_default

# plain help (typer's rich panels print a "<bool>" type after every flag)
app = typer.Typer(add_completion=False, no_args_is_help=True, cls=CommandGroup,
                  rich_markup_mode=None,
                  help="flutterlab: FEM modes, DLM aerodynamics, flutter and flutter suppression.")


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import PackageNotFoundError, version

        try:
            typer.echo(f"flutterlab {version('flutterlab')}")
        except PackageNotFoundError:  # pragma: no cover - running from a source tree
            typer.echo("flutterlab (not installed)")
        raise typer.Exit()


@app.callback()
def _root(show_version: bool = typer.Option(False, "--version", callback=_version,
                                            is_eager=True, help="print the version and exit")
          ) -> None:
    """flutterlab: FEM modes, DLM aerodynamics, flutter and flutter suppression."""
    import warnings

    warnings.showwarning = _show_warning


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning of a command (an ignored THRU point, a GRDPNT fallback, what pyNastran said)
    as one line on stderr, not Python's file:line report."""
    typer.echo(f"flutterlab: warning: {message}", err=True)


def _check_outputs(force: bool, out: Path | None = None, plot: Path | None = None,
                   plot_files=()) -> None:
    """Refuse unwritable outputs before any work: ``--out`` a file, ``--plot`` a folder that
    holds none of the command's plot files ``plot_files`` (names or glob patterns) unless
    ``force``."""
    from flutterlab.io.results import check_plot_files

    if out is not None:
        check_output_path(out, force)
    if plot is not None:
        check_plot_files(plot, plot_files, force)


def _read_deck(deck: Path, ignore_unsupported: bool, ignore_cards: str | None):
    """:func:`read_deck`, then one line on stderr naming the cards skipped and their counts."""
    from flutterlab.io.bdf_habits import skipped_summary

    model = read_deck(deck, ignore_unsupported=ignore_unsupported, ignore_cards=ignore_cards)
    if model.ignored_cards:
        typer.echo(f"flutterlab: {skipped_summary(model)}", err=True)
    return model


_INTERFERENCE_HELP = ("CAERO2 interference elements: 'tube' (a ring of DLM boxes; "
                      "default) or 'nastran' (NASTRAN's interference elements and PAERO1 "
                      "images; circular tubes)")


def _interference_value(method: str) -> str:
    """``--interference`` callback: checked before the deck is read."""
    if method not in ("tube", "nastran"):
        raise typer.BadParameter(f"must be 'tube' or 'nastran', got {method!r}")
    return method


def _set_interference(model, method: str) -> None:
    """``model.aero.interference_method`` from ``--interference``."""
    if model.aero is not None:
        model.aero.interference_method = method


def builtin_deck(name: str) -> Path:
    """Path of a deck shipped with the package (``flutterlab.examples/decks``)."""
    p = resources.files("flutterlab.examples").joinpath("decks", f"{name}.bdf")
    return Path(str(p))


@app.command()
def modes(
    deck: Path = typer.Argument(None, help="NASTRAN deck (default: the built-in ha145e wing)"),
    nmodes: int = typer.Option(None, "--nmodes", "-n", callback=at_least(1),
                               help="number of modes, 1 to the a-set size (overrides ND)"),
    subcase: int = typer.Option(None, "--subcase", help="subcase whose METHOD/SPC/MPC to use"),
    as_json: bool = typer.Option(False, "--json", help="print JSON instead of f06 tables"),
    out: Path = typer.Option(None, "--out", metavar="FILE",
                             help="save modes (HDF5 results file)"),
    force: bool = typer.Option(False, "--force", help="overwrite --out if it exists"),
    ignore_unsupported: bool = typer.Option(False, "--ignore-unsupported",
                                            help="list and skip unsupported cards that change "
                                                 "no result"),
    ignore_cards: str = typer.Option(None, "--ignore-cards", metavar="CARD,CARD",
                                     help="also skip these unsupported cards, which may change "
                                          "stiffness, mass, constraints or aerodynamics"),
) -> None:
    """Normal modes (SOL 103) of a deck: the f06 REAL EIGENVALUES table and weight summary."""
    from flutterlab.fem import format_gpwg, solve_modes
    from flutterlab.io.results import save_modes
    from flutterlab.report.f06 import format_real_eigenvalues

    _check_outputs(force, out)
    if deck is None:
        deck = builtin_deck("ha145e")
        if not as_json:
            typer.echo(f"(no deck given: running the built-in example {deck.name})")
    model = _read_deck(deck, ignore_unsupported, ignore_cards)
    res = solve_modes(model, nmodes, subcase=subcase, strict=True)
    if out is not None:
        save_modes(out, res, force=force)
    notes = list(res.info.notes)
    n_more = np.asarray(res.all_eigenvalues).size - res.n
    if n_more > 0:
        notes.append(f"{n_more} further eigenvalue(s) of the dense solve not kept ({res.n} "
                     "modes: ND or --nmodes)")
    if as_json:
        doc = {"deck": str(deck), "modes": res.table(), "mass": res.mass.to_dict(),
               "solver": {"method": res.info.method, "n_aset": res.info.n_aset,
                          "converged": res.info.converged,
                          "max_residual": float(res.info.residuals.max(initial=0.0)),
                          "rigid_modes": res.info.n_rigid,
                          "autospc": [list(p) for p in res.info.autospc],
                          "notes": notes},
               "ignored_cards": model.ignored_cards}
        typer.echo(json.dumps(doc, indent=1, default=json_default))
        return
    typer.echo(format_real_eigenvalues(res))
    typer.echo("")
    typer.echo(format_gpwg(res.mass))
    typer.echo("")
    info = res.info
    status = "converged" if info.converged else "NOT CONVERGED"
    typer.echo(f"solver: {info.method}; a-set {info.n_aset} of g-set {info.n_gset} DOFs; "
               f"max residual {info.residuals.max(initial=0.0):.1e} ({status})"
               + ("; Guyan reduction to the ASET" if info.guyan else "")
               + ("; " + "; ".join(notes) if notes else ""))
    if out is not None:
        typer.echo(f"modes saved to {out}")


@app.command()
def flutter(
    deck: Path = typer.Argument(..., help="NASTRAN SOL 145 deck"),
    as_json: bool = typer.Option(False, "--json", help="print JSON instead of f06 tables"),
    plot: Path = typer.Option(None, "--plot", metavar="DIR",
                              help="write V-g / V-f (k-g) plots into DIR (created if missing)"),
    out: Path = typer.Option(None, "--out", metavar="FILE",
                             help="save the flutter results (JSON file)"),
    force: bool = typer.Option(False, "--force",
                               help="overwrite --out and the plot files if they exist"),
    modes_list: str = typer.Option(None, "--modes", metavar="N,N,...",
                                   callback=int_list(1, "5,10,20"),
                                   help="retained-mode study: mode counts, each from 1 to the "
                                        "a-set size, e.g. 5,10,20 (overlaid V-g)"),
    g_required: float = typer.Option(0.0, "--g-required", callback=non_negative_finite,
                                     help="also report crossings of this damping, >= 0 "
                                          "(e.g. 0.03)"),
    extrapolate: bool = typer.Option(False, "--allow-mach-extrapolation",
                                     help="accept FLFACT Machs outside the MKAERO range"),
    op2: Path = typer.Option(None, "--op2", help="use NASTRAN's modes from this OP2 file"),
    ignore_unsupported: bool = typer.Option(False, "--ignore-unsupported",
                                            help="list and skip unsupported cards that change "
                                                 "no result"),
    ignore_cards: str = typer.Option(None, "--ignore-cards", metavar="CARD,CARD",
                                     help="also skip these unsupported cards, which may change "
                                          "stiffness, mass, constraints or aerodynamics"),
    interference: str = typer.Option("tube", "--interference", metavar="tube|nastran",
                                     callback=_interference_value, help=_INTERFERENCE_HELP),
) -> None:
    """Flutter (SOL 145): FLUTTER SUMMARY per subcase and the flutter/divergence points."""
    from flutterlab.flutter.sol145 import run_sol145
    from flutterlab.flutter.summary import (
        format_crossings,
        format_flutter_summary,
        result_to_dict,
        symmetry_names,
    )
    from flutterlab.io.inputs import check_input_file, read_op2_modes
    from flutterlab.io.results import atomic_write

    _check_outputs(force, out, plot, FLUTTER_PLOTS)
    if op2 is not None:
        check_input_file(op2, "OP2 file")
    model = _read_deck(deck, ignore_unsupported, ignore_cards)
    _set_interference(model, interference)
    given = read_op2_modes(op2, model=model) if op2 is not None else None
    counts = modes_list or [None]
    runs = [None] * len(counts)
    # the largest count first: a count the model cannot give fails before the others run
    with progress("flutter") as bar:
        for i in sorted(range(len(counts)), key=lambda i: -(counts[i] or 0)):
            bar.stage(f"Qhh, {counts[i] or 'LMODES'} modes")
            runs[i] = run_sol145(model, nmodes=counts[i], g_required=g_required, modes=given,
                                 allow_mach_extrapolation=extrapolate, progress=bar)
    docs = []
    for r in runs:
        subs = []
        for s in r.subcases:
            d = result_to_dict(s.result, s.crossings, s.id, r.vref)
            d["flutter_card"] = s.flutter_id
            d["g_required"] = s.g_required
            if s.g_required:
                d["crossings_required"] = [
                    dict(c, g_required=s.g_required) for c in
                    result_to_dict(s.result, s.required, s.id, r.vref)["crossings"]]
            subs.append(d)
        docs.append({"nmodes": r.modes.n, "freq_hz": r.modes.freq_hz.tolist(),
                     "subcases": subs, "messages": r.messages})
    plots = [] if plot is None else _flutter_plots(plot, runs)
    doc = docs[0] if len(docs) == 1 else {"study": docs}
    if plot is not None:
        doc["plots"] = [str(p) for p in plots]
    doc_text = json.dumps(doc, indent=1, default=json_default)
    if out is not None:
        atomic_write(out, lambda tmp: Path(tmp).write_text(doc_text), force=force)
    if as_json:
        typer.echo(doc_text)
        return
    for r, d in zip(runs, docs, strict=True):
        if len(runs) > 1:
            typer.echo(f"==== {r.modes.n} modes ====")
        for msg in r.messages:
            typer.echo(f"note: {msg}")
        for s, sd in zip(r.subcases, d["subcases"], strict=True):
            typer.echo(f"SUBCASE {s.id}  FLUTTER {s.flutter_id}  METHOD {s.method}")
            typer.echo(format_flutter_summary(s.result, vref=r.vref, **symmetry_names(
                r.aero_grid.ref.symxz, r.aero_grid.ref.symxy)))
            typer.echo("")
            typer.echo("FLUTTER / DIVERGENCE POINTS (g = 0)")
            typer.echo(format_crossings(s.crossings, vref=r.vref, legend=True))
            if s.g_required:
                typer.echo(f"CROSSINGS OF THE REQUIRED DAMPING g = {s.g_required:g}")
                typer.echo(format_crossings(s.required, vref=r.vref, legend=True))
            for msg in sd["messages"]:  # the subcase's messages, as --json carries them
                typer.echo(msg if msg.startswith("WARNING") else f"note: {msg}")
            bad = int((~s.result.converged).sum())
            if bad:
                typer.echo(f"WARNING: {bad} root(s) did not converge (see --json 'converged')")
            typer.echo("")
    _echo_written(plots, out)


def _echo_written(plots: list[Path], out: Path | None) -> None:
    """Say where the command wrote its files."""
    for p in plots:
        typer.echo(f"plot written: {p}")
    if out is not None:
        typer.echo(f"results saved to {out}")


#: the plot files of ``flutterlab flutter`` / ``aero`` (names by subcase, modes and loop)
FLUTTER_PLOTS = ("vg_*.png", "kg_*.png")
AERO_PLOTS = ("aero_mesh.png",)


def _flutter_plots(plot: Path, runs) -> list[Path]:
    """V-g / V-f (and k-g for K/KE) per subcase and loop, and the retained-mode overlay."""
    from flutterlab.report.vg import plot_kg, plot_modes_study, plot_vg

    plot.mkdir(parents=True, exist_ok=True)
    paths = []
    for r in runs:
        for s in r.subcases:
            tag = f"sc{s.id}_{r.modes.n}modes"
            for li in range(len(s.result.loops)):
                paths.append(plot / f"vg_{tag}_loop{li + 1}.png")
                plot_vg(s.result, s.crossings, loop=li, vref=r.vref,
                        g_required=s.g_required or None, path=paths[-1])
                if s.method in ("K", "KE"):
                    paths.append(plot / f"kg_{tag}_loop{li + 1}.png")
                    plot_kg(s.result, loop=li, path=paths[-1])
    if len(runs) > 1:
        for sid in [s.id for s in runs[0].subcases]:
            paths.append(plot / f"vg_sc{sid}_modes_study.png")
            plot_modes_study([(r.modes.n, next(s for s in r.subcases if s.id == sid).result)
                              for r in runs], vref=runs[0].vref, path=paths[-1])
    return paths


@app.command()
def aero(
    deck: Path = typer.Argument(..., help="NASTRAN deck with AERO/CAERO1/SPLINE/MKAERO cards"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
    nmodes: int = typer.Option(None, "--nmodes", "-n", callback=at_least(1),
                               help="modes for Qhh, 1 to the a-set size (default LMODES)"),
    plot: Path = typer.Option(None, "--plot", metavar="DIR",
                              help="write the aero mesh + a splined mode into DIR"),
    out: Path = typer.Option(None, "--out", metavar="FILE",
                             help="save Qhh/Qhc and the modes (HDF5)"),
    force: bool = typer.Option(False, "--force",
                               help="overwrite --out and the plot file if they exist"),
    ignore_unsupported: bool = typer.Option(False, "--ignore-unsupported",
                                            help="list and skip unsupported cards that change "
                                                 "no result"),
    ignore_cards: str = typer.Option(None, "--ignore-cards", metavar="CARD,CARD",
                                     help="also skip these unsupported cards, which may change "
                                          "stiffness, mass, constraints or aerodynamics"),
    interference: str = typer.Option("tube", "--interference", metavar="tube|nastran",
                                     callback=_interference_value, help=_INTERFERENCE_HELP),
) -> None:
    """Doublet-Lattice aerodynamics of a deck: boxes, Qhh per MKAERO point, steady CL_alpha."""
    from flutterlab.aero.steady import lift_curve_slope
    from flutterlab.io.results import save_gaf
    from flutterlab.pipeline import aeroelastic_model

    _check_outputs(force, out, plot, AERO_PLOTS)
    model = _read_deck(deck, ignore_unsupported, ignore_cards)
    _set_interference(model, interference)
    am = model.aero
    with progress("DLM Qhh") as bar:
        ae = aeroelastic_model(model, nmodes=nmodes, progress=bar)
        modes, ag, gaf = ae.modes, ae.aero_grid, ae.gaf
        bar.stage("steady CL_alpha")
        cla = {float(m): lift_curve_slope(ag, float(m)) for m in am.machs}
    if out is not None:
        save_gaf(out, gaf, modes=modes, force=force)
    points = []
    for i, m in enumerate(gaf.machs):
        for j, k in enumerate(gaf.kfreqs):
            Q = gaf.Qhh[i, j]
            points.append({"mach": float(m), "k": float(k),
                           "diag_real": Q.diagonal().real.tolist(),
                           "diag_imag": Q.diagonal().imag.tolist(),
                           "norm": float(np.linalg.norm(Q))})
    doc = {"boxes": ag.mesh.n, "surfaces": sorted(am.caero1), "machs": gaf.machs.tolist(),
           "kfreqs": gaf.kfreqs.tolist(), "nmodes": modes.n, "refc": ag.ref.refc,
           "symxz": ag.ref.symxz, "cl_alpha": {str(k): v for k, v in cla.items()},
           "uncovered_boxes": int((~ag.covered).sum()), "control_surfaces": list(gaf.labels),
           "bodies": sorted(am.caero2), "body_elements": 0 if ag.bodies is None else ag.bodies.n,
           "interference_boxes": 0 if ag.interference is None else ag.interference.ring.n,
           "notes": list(ae.notes), "qhh": points}
    plots = []
    if plot is not None:
        from flutterlab.report.aero_mesh import plot_aero_mesh
        plot.mkdir(parents=True, exist_ok=True)
        plots.append(plot / "aero_mesh.png")
        plot_aero_mesh(ag, modes, mode=min(modes.n, 1 if modes.n else 0), path=plots[0],
                       aero_model=am)
        doc["plots"] = [str(p) for p in plots]
    if as_json:
        typer.echo(json.dumps(doc, indent=1, default=json_default))
        return
    bodies = ("" if not am.caero2 else
              f"; {doc['body_elements']} slender-body elements on CAERO2 "
              f"{', '.join(map(str, sorted(am.caero2)))}"
              + (f", {doc['interference_boxes']} interference-tube boxes"
                 if doc["interference_boxes"] else ""))
    typer.echo(f"{ag.mesh.n} DLM boxes on CAERO1 {', '.join(map(str, sorted(am.caero1)))}"
               f"{bodies}; REFC {ag.ref.refc:g}; SYMXZ {ag.ref.symxz}; {modes.n} modes")
    for note in ae.notes:
        typer.echo(f"note: {note}")
    for m, v in cla.items():
        typer.echo(f"steady lift-curve slope CL_alpha at M {m:g}: {v:.4f} /rad "
                   "(reference area: the boxes' area" + ("; bodies included)" if am.caero2
                                                         else ")"))
    typer.echo("   MACH        K        |Qhh|      Qhh(1,1)                 Qhh(n,n)")
    for p in points:
        typer.echo(f"{p['mach']:7.3f} {p['k']:8.4f} {p['norm']:12.4E}  "
                   f"{p['diag_real'][0]:+.4E}{p['diag_imag'][0]:+.4E}i  "
                   f"{p['diag_real'][-1]:+.4E}{p['diag_imag'][-1]:+.4E}i")
    if out is not None:
        typer.echo(f"Qhh and modes saved to {out}")
    _echo_written(plots, None)


@app.command()
def update(study: Path = typer.Argument(..., help="update study (YAML)"),
           as_json: bool = typer.Option(False, "--json", help="print JSON"),
           force: bool = typer.Option(False, "--force",
                                      help="overwrite the study's existing outputs")) -> None:
    """Model updating (SOL 200-like) against measured frequencies and shapes."""
    from flutterlab.update.cli import update_command
    raise typer.Exit(update_command(study, as_json, force))


@app.command()
def rom(
    deck: str = typer.Argument(..., help="NASTRAN SOL 145 deck, or 'xdia'"),
    speeds: str = typer.Option(..., "--speeds", metavar="V,V,...",
                               callback=float_list("40,42,45,47"),
                               help="speeds of the family, positive, e.g. 40,42,45,47"),
    subcase: int = typer.Option(None, "--subcase",
                                help="subcase whose METHOD/SPC/FMETHOD/SDAMP to use "
                                     "(default: the first with FMETHOD)"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
    out: Path = typer.Option(None, "--out", metavar="FILE",
                             help="save the family (HDF5; .json = the document)"),
    force: bool = typer.Option(False, "--force", help="overwrite --out if it exists"),
    density: float = typer.Option(None, "--density", callback=positive_finite,
                                  help="air density, > 0 (needed when FLUTTER lists several)"),
    method: str = typer.Option("roger", "--rfa", metavar="roger|minimum_state",
                               callback=choice("roger", "minimum_state"),
                               help="rational function approximation"),
    n_lags: int = typer.Option(6, "--n-lags", callback=at_least(1),
                               help="aerodynamic lag terms of the RFA, >= 1"),
    k_max: float = typer.Option(None, "--k-max", callback=positive_finite,
                                help="largest reduced frequency of the fit, > 0 (default: "
                                     "what the speeds need)"),
    nmodes: int = typer.Option(None, "--nmodes", "-n", callback=at_least(1),
                               help="modes kept, 1 to the a-set size (default LMODES / all)"),
    rfa_k: str = typer.Option("fit", "--rfa-k", metavar="fit|deck", callback=choice("fit", "deck"),
                              help="k of the RFA fit: fit (chosen for the speeds) | deck (MKAERO)"),
) -> None:
    """State-space ROM family: states, fit error, open-loop eigenvalues, flutter point."""
    from flutterlab.ss.cli import rom_command

    _check_outputs(force, out)
    if deck.strip().lower() not in ("xdia", "xdia:nominal"):
        check_deck_file(deck)
    with progress("ROM: modes, Qhh, RFA, state-space family"):
        rom_command(deck, speeds, subcase, as_json, out, density=density, method=method,
                    n_lags=n_lags, n_modes=nmodes, k_max=k_max, kfreqs=rfa_k, force=force,
                    echo=typer.echo)


@app.command()
def xdia(config: str = typer.Option("backward", "--config", metavar="backward|forward",
                                    callback=choice("backward", "forward"),
                                    help="pod sliding mass position"),
         updated: bool = typer.Option(False, "--updated",
                                      help="an updated design shipped with the package: "
                                           "--updated frequency (GVT frequencies only, "
                                           "flutter predicted) or --updated flutter (tunnel "
                                           "flutter speed in the objective); alone: flutter "
                                           "(--wing shell: frequency, its only design)"),
         design: str = typer.Argument(None, metavar="[frequency|flutter]",
                                      callback=choice("frequency", "flutter"),
                                      help="the design --updated applies", show_default=False),
         wing: str = typer.Option("stick", "--wing", metavar="stick|shell",
                                  callback=choice("stick", "shell"),
                                  help="wing fidelity: stick (sec. 2.2) or omega spar in "
                                       "shells (sec. 4.1.1)"),
         pod_aero: str = typer.Option("off", "--pod-aero", metavar="on|off",
                                      callback=choice("on", "off"),
                                      help="the pods' CAERO2 slender and interference "
                                           "bodies (sec. 2.2.5); on also reports the flutter "
                                           "onset without them"),
         as_json: bool = typer.Option(False, "--json", help="print JSON"),
         plot: Path = typer.Option(None, "--plot", metavar="DIR",
                                   help="write V-g/V-f, mode and MAC plots into DIR"),
         force: bool = typer.Option(False, "--force", help="overwrite the plot files")
         ) -> None:
    """The built-in X-DIA model: modes, mass/CG/inertia, flutter points 10-60 m/s, and which
    numbers are predictions and which were calibrated."""
    from flutterlab.examples.xdia.cli import plot_files, xdia_command

    if design is not None and not updated:
        raise typer.BadParameter(f"{design!r} names an updated design: give --updated {design}",
                                 param_hint="'[frequency|flutter]'")
    _check_outputs(force, plot=plot, plot_files=plot_files(config))
    xdia_command(config, design or updated, as_json, plot, wing=wing, pod_aero=pod_aero)


@app.command()
def report(deck: Path = typer.Argument(..., help="NASTRAN SOL 145 deck"),
           out: Path = typer.Option(..., "--out", metavar="DIR",
                                    help="folder of report.html, figures/ and tables/"),
           units: str = typer.Option(None, "--units", help="velocity units for the labels"),
           force: bool = typer.Option(False, "--force", help="overwrite an existing report")
           ) -> None:
    """The flutter report of a deck: modes, V-g / V-f, flutter points, one HTML file."""
    from flutterlab.report.flutter_report import write_flutter_report

    check_deck_file(deck)
    _check_outputs(False, plot=out)
    with progress("report: SOL 145"):
        files = write_flutter_report(deck, out, force=force, units=units)
    typer.echo(f"report: {files.html}")


@app.command()
def programme(model: str = typer.Argument("xdia", metavar="MODEL",
                                         help="the built-in model 'xdia', or a SOL 145 deck "
                                              "with AESURF surfaces"),
              out: Path = typer.Option(None, "--out", metavar="DIR",
                                       help="folder of the stage results and the report "
                                            "(default xdia_programme, or <deck>_programme)"),
              full: bool = typer.Option(False, "--full",
                                        help="xdia: the whole test matrix with 170 s inputs "
                                             "and the robustness study (default: quick "
                                             "variant)"),
              stages: str = typer.Option(None, "--stages", metavar="A,B,...",
                                         help="run only these stages (and what they need)"),
              workers: int = typer.Option(2, "--workers", min=1, help="local Dask workers"),
              scheduler: str = typer.Option(None, "--scheduler", metavar="ADDRESS",
                                            help="xdia: an existing Dask scheduler"),
              surfaces: str = typer.Option(None, "--surfaces", metavar="LABEL,LABEL,...",
                                           help="deck: AESURF labels driven by servos"),
              sensors: str = typer.Option(None, "--sensors", metavar="GRID,GRID,...",
                                          help="deck: accelerometer grids (vertical, T3)"),
              laws: str = typer.Option("lqg", "--laws", metavar="lqg,sof,sofff",
                                       help="deck: control laws, each designed at --speed"),
              speed: float = typer.Option(None, "--speed", callback=positive_finite,
                                          help="deck: design speed of the laws (deck units; "
                                               "required on a deck)"),
              units: str = typer.Option("g", "--units", metavar="g|m/s2",
                                        callback=choice("g", "m/s2"),
                                        help="deck: accelerometer units"),
              gvt: Path = typer.Option(None, "--gvt", metavar="CSV",
                                       help="deck: GVT frequencies (mode,freq_hz), paired by "
                                            "nearest frequency"),
              matrix: Path = typer.Option(None, "--matrix", metavar="CSV",
                                          help="deck: test matrix (fig. 6.10 columns; default "
                                               "built on the open-loop flutter speed)"),
              record_s: float = typer.Option(None, "--record-s", callback=positive_finite,
                                             help="deck: length of each record (s, default "
                                                  "30)"),
              family_speeds: str = typer.Option(None, "--family-speeds", metavar="V,V,...",
                                                callback=float_list("30,40,45,50"),
                                                help="deck: speeds of the state-space family "
                                                     "(default built on the flutter speed)"),
              force: bool = typer.Option(False, "--force", help="rerun every stage"),
              as_json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
    """The whole programme: modes, flutter, ROM, controllers, closed loop, simulated campaign,
    identification, HTML report; stages reused when their inputs have not changed."""
    name = model.strip()
    if name.lower() == "xdia":
        from flutterlab.examples.xdia.programme_cli import programme_command

        given = [opt for opt, v in (("--surfaces", surfaces), ("--sensors", sensors),
                                    ("--speed", speed), ("--gvt", gvt), ("--matrix", matrix),
                                    ("--record-s", record_s),
                                    ("--family-speeds", family_speeds)) if v is not None]
        given += [opt for opt, v, d in (("--laws", laws, "lqg"), ("--units", units, "g"))
                  if v != d]
        if given:
            raise typer.BadParameter(f"{', '.join(given)}: deck options; the built-in model "
                                     "has its own laws, sensors and test matrix",
                                     param_hint=given[0])
        out = Path("xdia_programme") if out is None else out
        _check_outputs(False, plot=out)
        programme_command(out, quick=not full, stages=stages, workers=workers,
                          scheduler=scheduler, force=force, as_json=as_json, echo=typer.echo)
        return
    from flutterlab.deck_programme_cli import deck_programme_command
    from flutterlab.io.inputs import check_input_file

    check_deck_file(name)
    for opt, v in (("--full", full), ("--scheduler", scheduler)):
        if v:
            raise typer.BadParameter("is for the built-in model 'xdia'", param_hint=opt)
    for opt, v in (("--surfaces", surfaces), ("--sensors", sensors)):
        if not v:
            raise typer.BadParameter(f"a deck needs {opt} (e.g. {opt} "
                                     f"{'AILL,AILR' if opt == '--surfaces' else '2901,22'})",
                                     param_hint=opt)
    if gvt is not None:
        check_input_file(gvt, "GVT table")
    if matrix is not None:
        check_input_file(matrix, "test matrix")
    out = Path(f"{Path(name).stem}_programme") if out is None else out
    _check_outputs(False, plot=out)
    deck_programme_command(name, out, surfaces=surfaces, sensors=sensors, laws=laws,
                           speed=speed, units=units, gvt=gvt, matrix=matrix,
                           record_s=record_s, stages=stages, force=force, as_json=as_json,
                           echo=typer.echo, workers=workers, family_speeds=family_speeds)


from flutterlab.control.cli import control_app  # noqa: E402 (the sub-app, after the commands)
from flutterlab.ident.cli import ident_app  # noqa: E402
from flutterlab.sim.cli import sim_app  # noqa: E402
from flutterlab.studies.cli import study_app  # noqa: E402

app.add_typer(control_app, name="control")
app.add_typer(sim_app, name="sim")
app.add_typer(ident_app, name="ident")
app.add_typer(study_app, name="study")


def main() -> None:  # console-script entry point
    from flutterlab.errors import ModelError
    from flutterlab.threads import configure_process

    try:  # thread counts for the cores this process may use, before Numba is imported
        configure_process()
    except ModelError as exc:  # a bad FLUTTERLAB_THREADS
        typer.echo(f"flutterlab: error: {exc}", err=True)
        raise SystemExit(2) from None
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
