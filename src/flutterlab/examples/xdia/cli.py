"""``flutterlab xdia``: the built-in X-DIA model's modes, mass properties and flutter points.

:func:`xdia_command` is the body of the command; the ``flutterlab`` application registers it
(``flutterlab xdia [--config backward|forward] [--updated [frequency|flutter]] [--wing
stick|shell] [--json] [--plot DIR]``).

Text output: the f06 REAL EIGENVALUES table, the GRID POINT WEIGHT GENERATOR block, the
document's mass and CG for comparison, the flutter / divergence points of the PK sweep
(10-60 m/s, Mach 0, air density 1.225 kg/m^3: sea-level ISA, an estimate, the document does not
state the tunnel's), and the COMPARISON table: every number compared with the reference
document, with its error and its status, ``prediction`` (no parameter was set or fitted to it)
or ``calibrated`` (a target of the update study, a tuned nominal parameter, or built in by
construction; the ``basis`` column says which).  ``--json``: the keys of ``flutterlab modes
--json`` (``modes``, ``mass``, ``solver``) and of ``flutterlab flutter --json`` (``nmodes``,
``freq_hz``, ``subcases`` with their ``crossings``, ``messages``), plus ``crossings`` (those of
the single subcase), ``config``, ``updated`` (bool), ``wing``, ``update`` (None for the nominal
model, else ``{"design": "frequency" | "flutter", "objective": [...], "flutter_is_target",
"study", "design_file", "variables"}``, :func:`~flutterlab.examples.xdia.updated.update_info`),
``comparison`` (the rows of the COMPARISON table), ``gvt_pairing`` (the model's modes paired
with the GVT modes of table 3.4 / 3.3 by frequency and description,
:func:`~flutterlab.examples.xdia.gvt_pairing.pair_gvt`, each pair with its ``status``, that of
the COMPARISON row of its GVT frequency or ``"prediction"``; its table follows the COMPARISON
table in the text output), ``pod_aero`` (``state``, the pod bodies' ``model`` and, when on,
the flutter onset with and without them and the change), ``inertia_bound`` (the lateral second
moment the document's inertia tensor needs against the most the model's masses allow,
:func:`~flutterlab.examples.xdia.inertia.lateral_moment_bound`), ``parameters`` (nominal model
only) and ``reference`` (the document's figures).

``--updated frequency`` applies the frequency-only design (GVT frequencies in the objective, no
flutter term: its flutter speed is a prediction), ``--updated flutter`` the flutter-targeted
one (the tunnel's 41.5 m/s in the objective: its flutter speed is calibrated); ``--updated``
alone means ``flutter`` (:data:`~flutterlab.examples.xdia.updated.DEFAULT_DESIGN`), the design
that the other X-DIA commands use.  Both designs are of the stick model.  ``--wing shell`` (the
omega spar in CQUAD4 and the solid CHEXA clamp, sec. 4.1.1) is the nominal shell model;
``--wing shell --updated [frequency]`` its frequency-only design (the document's first
updating run, sec. 4.3.3: the spar's wall thicknesses;
:data:`~flutterlab.examples.xdia.updated.SHELL_DESIGNS`).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from flutterlab.errors import FlutterlabError, ModelError
from flutterlab.examples.xdia.builder import (
    CONFIGS,
    SENSORS,
    XdiaParams,
    build_xdia,
    load_reference,
)
from flutterlab.examples.xdia.gvt_pairing import format_gvt_pairing, pair_gvt
from flutterlab.examples.xdia.inertia import lateral_moment_bound
from flutterlab.examples.xdia.updated import build_updated, design_name, update_info
from flutterlab.io.results import json_default
from flutterlab.model import Model

__all__ = ["xdia_command", "xdia_report", "comparison_rows", "format_comparison", "WINGS",
           "TUNNEL_FLUTTER_HZ", "GVT_PAIRS"]

#: wing fidelity levels (XdiaParams.wing_fidelity): sec. 2.2 stick, sec. 4.1.1 shell spar
WINGS = ("stick", "shell")
#: the tunnel's flutter frequency with the mass backward: "the two modes, bending and
#: torsional, are already in coalescence in a single 6 Hz peak" at 41.5 m/s (sec. 7.2.1,
#: fig. 7.2; that record was taken with the SOF controller on)
TUNNEL_FLUTTER_HZ = 6.0
#: the GVT modes paired with model modes 5, 6, 7 (DRESP1 FREQ 5 / 6 / 7, sec. 4.3.2): first
#: bending, anti-symmetric torsion, symmetric torsion (tables 3.3 / 3.4 modes 1, 2, 3)
GVT_PAIRS = ((5, 1, "first bending"), (6, 2, "torsion, anti-symmetric"),
             (7, 3, "torsion, symmetric"))

def xdia_report(config: str = "backward", updated: bool | str = False,
                plot_dir: Path | None = None, progress=None,
                wing: str = "stick", pod_aero: str = "off") -> tuple[dict, dict]:
    """Modes and flutter of the X-DIA model.

    ``config`` is ``"backward"`` or ``"forward"`` (any letter case); ``updated`` is False (the
    nominal model), ``"frequency"`` / ``"flutter"`` (the shipped updated designs) or True
    (``"flutter"``); ``wing`` is ``"stick"`` or ``"shell"`` (the nominal model only);
    ``progress``, a callback ``(done, total)``, follows the DLM (as
    :func:`flutterlab.flutter.sol145.run_sol145`); ``pod_aero`` ``"on"`` adds the pods'
    CAERO2 bodies (sec. 2.2.5) and also solves the model without them, to report the
    change of the flutter onset (``doc["pod_aero"]``).

    Returns
    -------
    doc : dict
        The JSON document (see the module docstring).
    text : dict
        ``{"modes", "mass", "crossings", "comparison"}``: the printed tables.
    plot_dir : Path, optional
        Also write the figures of the reference document's chapter 4 there
        (:func:`write_plots`); their paths are listed in ``doc["plots"]``.
    """
    from flutterlab.fem import format_gpwg, solve_modes
    from flutterlab.flutter.sol145 import run_sol145
    from flutterlab.flutter.summary import format_crossings, result_to_dict
    from flutterlab.report.f06 import format_real_eigenvalues

    if str(config).lower() not in CONFIGS:
        raise ModelError(f"the pod mass configuration must be one of {', '.join(CONFIGS)}, got "
                         f"{config!r}", field="config")
    config = str(config).lower()
    wing = str(wing).strip().lower()
    if wing not in WINGS:
        raise ModelError(f"the wing fidelity must be one of {', '.join(WINGS)}, got {wing!r}",
                         field="--wing")
    design = design_name(updated, wing)
    pod_aero = str(pod_aero).strip().lower()
    if pod_aero not in ("on", "off"):
        raise ModelError(f"--pod-aero must be on or off, got {pod_aero!r}", field="--pod-aero")
    params = XdiaParams(wing_fidelity=wing, pod_aero=pod_aero)
    if design is not None:
        model = build_updated(config, design, params)
        info = update_info(design, wing)
    else:
        model = build_xdia(config, params)
        info = None
    nmodes = model.methods[min(model.methods)].nd if model.methods else 20
    modes = solve_modes(model, nmodes)
    sol = run_sol145(model, modes=modes, progress=progress)
    sinfo = modes.info
    subs = []
    for s in sol.subcases:
        d = result_to_dict(s.result, s.crossings, s.id, sol.vref)
        d["flutter_card"] = s.flutter_id
        d["g_required"] = s.g_required
        subs.append(d)
    ref = load_reference()
    doc = {
        "model": "xdia", "config": config, "updated": design is not None, "wing": wing,
        "update": None if info is None else info.to_dict(), "source": model.source,
        "modes": modes.table(), "mass": modes.mass.to_dict(),
        "solver": {"method": sinfo.method, "n_aset": sinfo.n_aset,
                   "converged": sinfo.converged,
                   "max_residual": float(sinfo.residuals.max(initial=0.0)),
                   "rigid_modes": sinfo.n_rigid, "autospc": [list(p) for p in sinfo.autospc],
                   "notes": sinfo.notes},
        "nmodes": sol.modes.n, "freq_hz": sol.modes.freq_hz.tolist(), "subcases": subs,
        "crossings": subs[0]["crossings"] if subs else [], "messages": sol.messages,
        "reference": {
            "mass_total_kg": ref["model"]["mass_total_kg"], "cg_m": ref["model"]["cg_m"],
            "inertia_kgm2": ref["model"]["inertia_kgm2"],
            "frequencies_hz": ref["numerical_frequencies_hz"][
                f"{'plate' if wing == 'shell' else 'stick'}_{config}"],
            "run1_frequencies_hz": [ref["updating"]["run1"]["freqs_hz"][k][1] for k in
                                    ("first_bending", "first_torsion", "second_torsion")],
            "flutter_stick_backward_mps": ref["flutter"]["stick_backward_mps"],
            "flutter_experimental_backward_mps": ref["flutter"]["experimental_backward_mps"],
            "flutter_experimental_backward_hz": TUNNEL_FLUTTER_HZ,
            "tunnel_peaks_hz": {k: ref["open_loop_peak_frequencies_hz"][k] for k in
                                ("speeds_mps", "bending_tunnel", "torsion_tunnel")},
            "source": "reference document tables 2.2/2.3 (stick) or 4.5/4.6 (shell), 4.4, "
                      "fig. 4.7, sec. 2.4, 3.1.2, 7.2.1, fig. 7.8"},
    }
    doc["pod_aero"] = _pod_aero_change(doc, config, design, params, modes)
    doc["inertia_bound"] = lateral_moment_bound(
        model, ref["model"]["inertia_kgm2"], ref["model"]["mass_total_kg"],
        params.wing_root_y).to_dict()
    doc["comparison"] = comparison_rows(doc, modes.freq_hz, config, wing, info)
    pairing = pair_gvt(model, modes, config)
    doc["gvt_pairing"] = pairing.to_dict()
    # the status of each pair is that of its GVT frequency's COMPARISON row (modes 5-7 against
    # GVT 1-3); every other GVT frequency was a target of nothing
    status = {gmode: gvt_status(mode, config, wing, info)[0] for mode, gmode, _ in GVT_PAIRS}
    for q in doc["gvt_pairing"]["pairs"]:
        q["status"] = status.get(q["gvt_mode"], "prediction")
    if design is None:
        doc["parameters"] = params.to_dict()
    if plot_dir is not None:
        doc["plots"] = [str(p) for p in write_plots(Path(plot_dir), model, sol, ref, config)]
    text = {"modes": format_real_eigenvalues(modes), "mass": format_gpwg(modes.mass),
            "crossings": "\n".join(format_crossings(s.crossings, vref=sol.vref, legend=True)
                                   for s in sol.subcases),
            "comparison": format_comparison(doc["comparison"]) + "\n\n"
            + format_gvt_pairing(pairing, status)}
    return doc, text


def first_onset(crossings) -> dict | None:
    """The lowest-speed flutter onset of a list of crossing dicts (``doc["crossings"]``), or
    None."""
    on = [c for c in crossings if c["direction"] == "onset" and c["kind"] == "flutter"]
    return min(on, key=lambda c: c["velocity"]) if on else None


def _pod_aero_change(doc: dict, config: str, design, params: XdiaParams, modes) -> dict:
    """The pods' aerodynamics and what it does to the flutter onset (issue 16: the document,
    sec. 2.2.5 and ch. 8, finds that it moves the onset earlier): with ``pod_aero`` on, the same
    model without the pod bodies is solved on the same modes (the bodies change no structure)."""
    from flutterlab.flutter.sol145 import run_sol145
    from flutterlab.flutter.summary import result_to_dict

    tube = params.pod_interference_scale
    out = {"state": params.pod_aero,
           "model": "CAERO2 slender bodies (ORIENT ZY) with interference elements (radius "
                    f"{tube:g} x the pod's; "
                    + ("NASTRAN's interference elements, flutterlab.aero.dlb)"
                       if params.pod_interference_method == "nastran" else
                       "a tube of DLM boxes, flutterlab.aero.interference)") if tube > 0 else
                    "CAERO2 slender bodies (ORIENT ZY), no interference elements"}
    if params.pod_aero == "off":
        return out
    off = params.replace(pod_aero="off")
    model = build_updated(config, design, off) if design is not None else build_xdia(config, off)
    sol = run_sol145(model, modes=modes)
    s = sol.subcases[0]
    without = first_onset(result_to_dict(s.result, s.crossings, s.id, sol.vref)["crossings"])
    with_ = first_onset(doc["crossings"])
    out["flutter_without_pod_mps"] = None if without is None else without["velocity"]
    out["flutter_with_pod_mps"] = None if with_ is None else with_["velocity"]
    if without is not None and with_ is not None:
        out["change_pct"] = 100.0 * (with_["velocity"] / without["velocity"] - 1.0)
    return out


def _row(quantity, model, document, units, status, basis, source):
    err = None
    if isinstance(model, float | int) and isinstance(document, float | int) and document:
        err = 100.0 * (float(model) - float(document)) / abs(float(document))
    return {"quantity": quantity, "model": model, "document": document, "units": units,
            "error_pct": err, "status": status, "basis": basis, "source": source}


def gvt_status(mode: int, config: str, wing: str, info) -> tuple[str, str]:
    """``(status, basis)`` of model mode ``mode`` (5, 6 or 7, :data:`GVT_PAIRS`) against its GVT
    frequency: ``"calibrated"`` where the update ``info`` (None: the nominal model) or a tuned
    nominal parameter was fitted to it, else ``"prediction"``."""
    if info is not None and config == "backward":
        targets = {t["mode"]: t["target"] for t in info.objective if t["kind"] == "frequency"}
        tgt = targets.get(mode)
        if tgt is not None:
            return "calibrated", f"target of the update ({info.study}): {tgt:g} Hz"
        return "prediction", f"not in the objective of {info.study}"
    if info is not None:
        return "prediction", ("the update fitted the backward configuration; same structure, "
                              "sliding mass forward")
    if wing == "shell":
        return "prediction", ("the spar section was tuned to the document's plate model (table "
                              "4.5), not to the GVT")
    if config == "backward" and mode == 5:
        return "calibrated", ("nominal EI_flap tuned to it (5.20 Hz: table 2.2 and GVT table "
                              "3.4; PARAM_STATUS)")
    if config == "backward":
        return "calibrated", ("nominal GJ tuned to the document's stick model's torsions "
                              "(table 2.2: 7.33 / 7.47 Hz), not to this GVT frequency; PARAM_STATUS")
    return "prediction", "EI_flap / GJ tuned on the backward configuration"


def _in_wind_rows(doc: dict, info, onset) -> list[dict]:
    """The PK frequencies of the bending (mode 5) and the symmetric torsion (mode 7, the
    flutter mode) at the tunnel's open-loop sweep speeds against its chirp peaks (fig. 7.8,
    mass backward): predictions; a PK frequency and a response peak agree where the damping is
    small (a few %); ``onset`` the model's first flutter onset (a crossing dict) or None."""
    peaks = doc["reference"]["tunnel_peaks_hz"]
    points = doc["subcases"][0]["points"] if doc["subcases"] else []
    basis = ("in no objective (the update's flutter speed was)" if info is not None
             and info.flutter_is_target else "in no objective, tuned to nothing")
    rows = []
    for mode, name, key in ((5, "first bending", "bending_tunnel"),
                            (7, "symmetric torsion", "torsion_tunnel")):
        for v, f_tunnel in zip(peaks["speeds_mps"], peaks[key], strict=True):
            f = [p["frequency_hz"] for p in points
                 if p["mode"] == mode and abs(p["velocity"] - v) < 1e-9]
            why = basis
            if onset is not None and v > onset["velocity"]:
                why += f"; past the model's flutter onset ({onset['velocity']:.1f} m/s)"
            rows.append(_row(f"mode {mode} {name} at {v:g} m/s (PK)",
                             float(f[0]) if f else None, float(f_tunnel), "Hz", "prediction",
                             why if f else f"{v:g} m/s is not a velocity of the sweep",
                             "wind tunnel chirp peak, mass backward, fig. 7.8"))
    return rows


def comparison_rows(doc: dict, freq_hz, config: str, wing: str, info) -> list[dict]:
    """Every number of the X-DIA report compared with the reference document, with its status.

    ``status`` is ``"prediction"`` (no model parameter was set or fitted to that number) or
    ``"calibrated"``; ``basis`` says how: a target of the update study (``info``, an
    :class:`~flutterlab.examples.xdia.updated.UpdateInfo`, None for the nominal model), a
    nominal parameter tuned to it (:data:`~flutterlab.examples.xdia.PARAM_STATUS`), or built in
    by construction (the fuselage balance masses).  ``error_pct`` = 100 (model - document) /
    document.  Frequencies: model modes 5, 6, 7 paired with GVT modes 1, 2, 3 (:data:`GVT_PAIRS`;
    tables 3.4 / 3.3: ``gvt_config2_backward.csv`` / ``gvt_config1_forward.csv``).
    """
    from flutterlab.examples.xdia.builder import load_gvt

    ref = doc["reference"]
    mass = doc["mass"]
    built = "built in: the fuselage balance masses are set to it"
    rows = [_row("total mass", float(mass["total"]), float(ref["mass_total_kg"]), "kg",
                 "calibrated", built, "table 4.4"),
            _row("CG x", float(mass["cg"][0]), float(ref["cg_m"][0]), "m", "calibrated", built,
                 "fig. 4.7"),
            _row("CG z", float(mass["cg"][2]), float(ref["cg_m"][2]), "m", "calibrated", built,
                 "fig. 4.7")]
    inertia, iref = mass["inertia_cg"], ref["inertia_kgm2"]
    for name, (i, j) in (("Ixx", (0, 0)), ("Iyy", (1, 1)), ("Izz", (2, 2)), ("Ixz", (0, 2))):
        if name in ("Iyy", "Ixz"):
            st, basis = "calibrated", built
        else:
            b = doc["inertia_bound"]
            st, basis = "prediction", (
                "unreachable with the document's masses: its tensor needs sum m y^2 = "
                f"(Ixx + Izz - Iyy) / 2 = {b['document_sum_m_y2']:.2f} kg m^2, the wings, "
                f"pods and tail (table 4.4) with all {b['fuselage_mass']:.1f} kg of the rest "
                f"at the wing root station |y| = {b['fuselage_half_width']:g} m give at most "
                f"{b['bound']:.2f} (flutterlab.examples.xdia.inertia)")
        rows.append(_row(f"{name} about the CG", float(inertia[i][j]), float(iref[i][j]),
                         "kg m^2", st, basis, "sec. 4.1.2"))
    gvt = load_gvt(config)["freq_hz"]
    table = "table 3.4" if config == "backward" else "table 3.3"
    for mode, gmode, name in GVT_PAIRS:
        if mode > len(freq_hz):
            continue
        st, basis = gvt_status(mode, config, wing, info)
        rows.append(_row(f"mode {mode} {name} / GVT {gmode}", float(freq_hz[mode - 1]),
                         float(gvt[gmode - 1]), "Hz", st, basis, f"GVT {table}"))
        if wing == "shell":       # and the document's plate model (tables 4.5 / 4.6)
            if config == "backward":
                pst, pbasis = "calibrated", ("spar_web_width / spar_web_height tuned to table "
                                             "4.5 modes 5-7 (PARAM_STATUS)")
            else:
                pst, pbasis = "prediction", ("the spar section was tuned on the backward "
                                             "configuration (table 4.5)")
            if info is None:
                rows.append(_row(f"mode {mode} {name} / plate model", float(freq_hz[mode - 1]),
                                 float(ref["frequencies_hz"][mode - 1]), "Hz", pst, pbasis,
                                 "table 4.5" if config == "backward" else "table 4.6"))
            elif config == "backward":   # an updated shell: the document's own run 1 result
                rows.append(_row(f"mode {mode} {name} / plate model, run 1",
                                 float(freq_hz[mode - 1]),
                                 float(ref["run1_frequencies_hz"][mode - 5]), "Hz",
                                 "prediction", "the document's first update of its plate model "
                                 "(GVT targets 5.20 / 7.65 / 7.65 Hz, its bounds); this design "
                                 "was updated on the GVT", "table 4.9"))
    c = first_onset(doc["crossings"])
    v_exp = float(ref["flutter_experimental_backward_mps"])
    if config == "backward":
        if info is not None and info.flutter_is_target:
            st, basis = "calibrated", f"target of the update ({info.study}): {v_exp:g} m/s"
        elif info is not None:
            st, basis = "prediction", f"not in the objective of {info.study} (frequencies only)"
        else:
            st, basis = "prediction", ("nominal parameters tuned for a bending-torsion flutter "
                                       "below 60 m/s (sec. 2.4), not to this speed")
        rows.append(_row("flutter speed, mass backward",
                         None if c is None else float(c["velocity"]), v_exp, "m/s", st, basis,
                         "wind tunnel, sec. 3.1.2"))
        rows.append(_row("flutter frequency, mass backward",
                         None if c is None else float(c["frequency_hz"]), TUNNEL_FLUTTER_HZ,
                         "Hz", "prediction", "in no objective, tuned to nothing",
                         "wind tunnel, one merged peak near 6 Hz at 41.5 m/s, sec. 7.2.1 / "
                         "fig. 7.2"))
        rows += _in_wind_rows(doc, info, c)
    else:
        below = c is not None and c["velocity"] <= 40.0
        rows.append(_row("flutter below 40 m/s, mass forward",
                         f"{c['velocity']:.1f} m/s" if below else "none",
                         "none (tested to 40 m/s)", "", "prediction",
                         "the updates fitted the backward configuration" if info is not None
                         else "nominal parameters tuned for none below 50 m/s (sec. 2.4)",
                         "wind tunnel, table 3.5"))
    return rows


def format_comparison(rows: list[dict]) -> str:
    """The COMPARISON table of :func:`comparison_rows` as text."""
    def fmt(v):
        if v is None:
            return "-"
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)
    w = max([42] + [len(r["quantity"]) for r in rows])
    head = (f"{'quantity':{w}s} {'model':>10s} {'document':>11s} {'units':6s} {'err %':>7s} "
            f"{'status':10s} basis; source")
    lines = ["COMPARISON WITH THE REFERENCE DOCUMENT (status: prediction = no parameter was set "
             "or fitted to it; calibrated = an update target, a tuned or a built-in value)",
             head]
    for r in rows:
        err = "-" if r["error_pct"] is None else f"{r['error_pct']:+.2f}"
        lines.append(f"{r['quantity']:{w}s} {fmt(r['model']):>10s} {fmt(r['document']):>11s} "
                     f"{r['units']:6s} {err:>7s} {r['status']:10s} {r['basis']}; "
                     f"{r['source']}")
    return "\n".join(lines)


def plot_files(config: str) -> tuple[str, ...]:
    """The files :func:`write_plots` writes for ``config`` (glob patterns, checked before any
    work by :func:`flutterlab.io.results.check_plot_files`)."""
    return (f"xdia_{config}_*.png",)


def write_plots(plot_dir: Path, model: Model, sol, ref: dict, config: str) -> list[Path]:
    """The X-DIA figures: V-g / V-f with the wind-tunnel flutter speed marked (thesis figs.
    4.12-4.15, sec. 3.1.2: 41.5 m/s, mass backward), the first bending and the two torsions
    splined onto the DLM mesh (the flutter mechanism, sec. 2.4), and the auto-MAC of the modes
    at the accelerometer grids (fig. 3.10 style: how well the 8 sensors tell the modes apart)."""
    from flutterlab.correlate import auto_mac
    from flutterlab.report.aero_mesh import plot_aero_mesh
    from flutterlab.report.mac_plot import plot_mac
    from flutterlab.report.vg import plot_vg

    plot_dir.mkdir(parents=True, exist_ok=True)
    out = []
    v_exp = float(ref["flutter"]["experimental_backward_mps"])
    for s in sol.subcases:
        path = plot_dir / f"xdia_{config}_vg_sc{s.id}.png"
        plot_vg(s.result, s.crossings, vref=sol.vref, units="m/s",
                title=f"X-DIA, pod mass {config}: V-g / V-f", path=path,
                vlines=[(v_exp, f"wind tunnel {v_exp:g} m/s (mass backward)")])
        out.append(path)
    modes = sol.modes
    for m in (5, 6, 7):
        if m <= modes.n:
            path = plot_dir / f"xdia_{config}_mode{m}.png"
            plot_aero_mesh(sol.aero_grid, modes, mode=m, path=path, units="m")
            out.append(path)
    sensor_ids = sorted(i for ids in SENSORS.values() for i in _flat(ids))
    rows = [np.flatnonzero((modes.dof_point == g) & (modes.dof_comp == 3)) for g in sensor_ids]
    rows = np.concatenate([r for r in rows if r.size])
    if rows.size:
        phi = modes.phi_g[rows][:, 4:]  # the elastic modes (1-4 are the suspension modes)
        labels = [f"{i + 5}: {f:.2f}" for i, f in enumerate(modes.freq_hz[4:])]
        path = plot_dir / f"xdia_{config}_automac_sensors.png"
        plot_mac(auto_mac(phi), labels, labels, path=path, row_title="mode: Hz",
                 col_title="mode: Hz",
                 title="auto-MAC of the elastic modes at the 8 accelerometers (z)")
        out.append(path)
    return out


def _flat(x):
    if isinstance(x, dict):
        for v in x.values():
            yield from _flat(v)
    elif isinstance(x, list | tuple):
        for v in x:
            yield from _flat(v)
    else:
        yield int(x)


def xdia_command(config: str = "backward", updated: bool | str = False, as_json: bool = False,
                 plot_dir: Path | None = None, wing: str = "stick",
                 pod_aero: str = "off") -> None:
    """Print the X-DIA model's modes, mass properties and flutter points (``flutterlab xdia``).

    Parameters
    ----------
    config : {"backward", "forward"}
        Position of the pod's sliding mass.
    updated : bool or {"frequency", "flutter"}
        Use an updated design shipped with the package instead of the nominal model:
        ``"frequency"`` (GVT frequencies only in the objective), ``"flutter"`` (the tunnel's
        flutter speed too); True means ``"flutter"``.
    as_json : bool
        Print one JSON document instead of the f06-style tables.
    plot_dir : Path, optional
        Write the V-g / V-f, flutter-mode and sensor auto-MAC figures there.
    wing : {"stick", "shell"}
        Wing fidelity level (sec. 2.2 stick, sec. 4.1.1 omega spar in shells; nominal only).
    pod_aero : {"off", "on"}
        The pods' CAERO2 slender and interference bodies (sec. 2.2.5); with "on" the flutter
        onset without them is reported too.

    Errors in the input print one line ``flutterlab: error: ...`` and exit with status 2, as
    the other ``flutterlab`` commands do.
    """
    import typer

    from flutterlab.console import progress

    try:
        with progress("X-DIA: modes, DLM Qhh, PK") as bar:
            doc, text = xdia_report(config, updated, plot_dir, progress=bar, wing=wing,
                                    pod_aero=pod_aero)
    except FlutterlabError as exc:
        typer.echo(f"flutterlab: error: {exc}", err=True)
        raise typer.Exit(2) from None
    if as_json:
        typer.echo(json.dumps(doc, indent=1, default=json_default))
        return
    ref = doc["reference"]
    mass = doc["mass"]
    upd = doc["update"]
    config = doc["config"]
    wing_txt = ("" if doc["wing"] == "stick"
                else f", {doc['wing']} wing spar and solid clamp (sec. 4.1.1)")
    if upd is None:
        what = " (nominal model" + wing_txt + ")"
    else:
        obj = ", ".join(f"{t['name']} {t['target']:g} {t['units']}" for t in upd["objective"])
        what = (f" (updated model, design '{upd['design']}'" + wing_txt
                + (": --updated alone means this one" if updated is True else "") + ")")
    typer.echo(f"X-DIA demonstrator, pod sliding mass {config}{what}")
    if upd is not None:
        typer.echo(f"update study {upd['study']}: objective {obj}; the flutter speed is "
                   + ("a TARGET (calibrated)" if upd["flutter_is_target"] else
                      "NOT a target (a prediction)"))
    elif doc["wing"] == "shell":
        typer.echo("updated design: --updated frequency (the spar's wall thicknesses on the GVT "
                   "frequencies only, the document's first updating run: flutter predicted)")
    else:
        typer.echo("updated designs: --updated frequency (GVT frequencies only: flutter "
                   "predicted), --updated flutter (tunnel flutter speed in the objective: "
                   "calibrated)")
    typer.echo("")
    typer.echo(text["modes"])
    typer.echo("")
    typer.echo(text["mass"])
    typer.echo("")
    cg = mass["cg"]
    typer.echo(f"total mass {mass['total']:.3f} kg (document {ref['mass_total_kg']} kg, table "
               f"4.4); CG ({cg[0]:.4f}, {cg[1]:.4f}, {cg[2]:.4f}) m (document "
               f"{tuple(ref['cg_m'])}, fig. 4.7): both calibrated (built in)")
    typer.echo("")
    typer.echo("FLUTTER / DIVERGENCE POINTS (g = 0), PK, Mach 0, 10-60 m/s, air density "
               "1.225 kg/m^3 (sea-level ISA: an estimate, the document does not state it)")
    typer.echo(text["crossings"])
    c = first_onset(doc["crossings"])
    if c is not None:
        status = ""
        if config == "backward":
            status = (" [calibrated: a target of the update]"
                      if upd is not None and upd["flutter_is_target"] else " [prediction]")
        typer.echo(f"flutter onset {c['velocity']:.1f} m/s at {c['frequency_hz']:.2f} Hz "
                   f"(mode {c['mode']}){status}; document: stick model "
                   f"{ref['flutter_stick_backward_mps']} m/s, wind tunnel "
                   f"{ref['flutter_experimental_backward_mps']} m/s near "
                   f"{ref['flutter_experimental_backward_hz']:g} Hz (mass backward)")
    else:
        typer.echo("no flutter onset in 10-60 m/s")
    pod = doc["pod_aero"]
    if pod["state"] == "off":
        typer.echo("pod aerodynamics: off (--pod-aero on adds the pods' CAERO2 slender bodies, "
                   "sec. 2.2.5)")
    else:
        def v(x):
            return "none in 10-60 m/s" if x is None else f"{x:.1f} m/s"
        change = f" ({pod['change_pct']:+.1f} %)" if "change_pct" in pod else ""
        typer.echo(f"pod aerodynamics: on ({pod['model']}): flutter onset "
                   f"{v(pod['flutter_with_pod_mps'])}, without the pod bodies "
                   f"{v(pod['flutter_without_pod_mps'])}{change}")
    typer.echo("")
    typer.echo(text["comparison"])
    for msg in doc["messages"] + [m for sub in doc["subcases"] for m in sub["messages"]]:
        typer.echo(msg if msg.startswith("WARNING") else f"note: {msg}")
    for path in doc.get("plots", []):
        typer.echo(f"plot: {path}")
