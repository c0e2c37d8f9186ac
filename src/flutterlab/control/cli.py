"""``flutterlab control design|analyze``: control laws on the built-in X-DIA model or on a deck.

``flutterlab control design xdia --law sof|soff|sofff|lqg|ilaf --speed 45 [--speeds 40,42,45,47]
--out ctrl.h5`` designs one of the reference document's laws (sensor sets and weights of
:mod:`flutterlab.examples.xdia.control`) and saves it with its signal chain, design speeds,
weights and the fingerprint of the model.

``flutterlab control design DECK.bdf --law lqg|sof|sofff|ilaf --surfaces AIL1,AIL2 --sensors
2901,22 --speed V [--speeds V,V,...] [--pair SURFACE:GRID ...] [--family-speeds V,V,...]
--out ctrl.h5`` does the same on any deck with AESURF surfaces (:mod:`flutterlab.control.deck`:
an ideal 15 Hz / 0.707 servo on each named surface, a vertical accelerometer at each named grid,
in g or ``--units m/s2``; the laws' measurements and default weights are stated there and stored
with the design).  ILAF reads the velocity of the grids paired with each surface (``--pair
AIL1:2905 --pair AIL1:2906``; ``--sensors`` may be left out).  The family is built at
``--family-speeds`` (default: the design speeds and 15 % below the lowest / above the highest,
:data:`FAMILY_SPAN`); speeds are in the deck's units.  The controller file records the deck,
the surfaces, grids and family speeds, and the deck's fingerprint
(:func:`flutterlab.control.deck.deck_fingerprint`): ``analyze DECK.bdf`` rebuilds the same
family and refuses a controller designed for another deck (or for the built-in model).

``flutterlab control analyze xdia --controller ctrl.h5 --speeds 38:50:0.5 [--plot DIR] [--json]``
closes the loop on the same state-space family and prints the open- and closed-loop flutter
points, the margins table (each aileron broken with the other closed, and the symmetric
command; GM a factor, PM in deg, DM in s, ``none`` where a loop has no crossing of that kind)
and the robustness table (maximum stable speed of each variant,
:func:`flutterlab.control.closed_loop.robustness`).  ``--json`` prints::

    {"open_loop": {"flutter": {"velocity", "frequency_hz"} | null, "message"},
     "closed_loop": {"flutter": {...} | null, "method": "rom", "message"},
     "closed_loop_full_model": {"flutter": {...} | null, "method": "pk", "converged",
                                "notes"} | null,
     "margins": [{"velocity", "loop", "gm", "gm_upper", "gm_lower", "pm_deg", "dm_s",
                  "stable", "crossings": [...], "flags"}, ...],
     "robustness": [{"variant", "kind", "value", "max_stable_velocity", "frequency_hz",
                     "status", "message"}, ...], ...}

(speeds in m/s).  ``closed_loop_full_model`` is the closed-loop PK on the full model (modes +
DLM, no RFA: :func:`flutterlab.flutter.closed_loop.closed_loop_flutter`, with the same chain
and controller, speeds 0.25 m/s apart over the search range); null with ``--no-full-model`` or
where the flutter stage does not provide it.

On a deck the margins loops are each surface (by its AESURF label) and, with several, ``all``
(every command together); the robustness table loses each sensor grid in turn and watches every
sensor grid for the noise variant.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from flutterlab.console import at_least, choice, float_list, positive_finite, progress
from flutterlab.errors import ModelError

__all__ = ["control_app", "parse_speed_range", "parse_pairs", "default_family_speeds",
           "design_command", "analyze_command", "format_analysis", "FAMILY_SPAN"]

control_app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                          help="Flutter suppression: design a control law, analyse the "
                               "closed loop (margins, flutter, robustness).")

_LAWS = ("sof", "soff", "sofff", "lqg", "ilaf")
_MODELS = ("xdia",)
#: Kinds of variant of the robustness table (:func:`flutterlab.control.closed_loop.robustness`).
ROBUSTNESS_VARIANTS = ("gain", "delay", "sensor_loss", "noise")
#: Default family speeds on a deck: the design speeds and this fraction below the lowest and
#: above the highest (the RFA's reduced-frequency range follows the family speeds).
FAMILY_SPAN = 0.15


def parse_speed_range(text: str) -> list[float]:
    """``"38:50:0.5"`` (start:stop:step, stop included), ``"40,42,45"`` or a sequence ->
    ascending distinct speeds.

    Raises
    ------
    ModelError
        Not numbers, a non-positive speed or step, fewer than two distinct speeds.
    """
    s = text.strip() if isinstance(text, str) else None
    try:
        if s is None:
            v = [float(x) for x in np.atleast_1d(np.asarray(text, dtype=float))]
        elif ":" in s:
            parts = [float(x) for x in s.split(":")]
            if len(parts) != 3:
                raise ValueError
            a, b, h = parts
            if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(h)) or h <= 0:
                raise ModelError(f"speeds {s!r}: start:stop:step needs a step > 0",
                                 card="SPEEDS", field="speeds")
            n = int(math.floor((b - a) / h + 1e-9))
            v = [a + i * h for i in range(n + 1)] if b >= a else []
        else:
            v = [float(x) for x in s.replace(";", ",").split(",") if x.strip()]
    except ValueError:
        raise ModelError(f"speeds expects start:stop:step (38:50:0.5) or a list (40,42,45), got "
                         f"{text!r}", card="SPEEDS", field="speeds") from None
    arr = np.unique(np.asarray(v, dtype=float))
    if arr.size < 2 or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ModelError(f"speeds {text!r}: need at least two distinct positive speeds",
                         card="SPEEDS", field="speeds")
    return arr.tolist()


def _speed_range_option(value):
    if value is None:
        return None
    try:
        return parse_speed_range(value)
    except ModelError as exc:
        raise typer.BadParameter(exc.message) from None


def _model_option(value: str) -> str:
    """``xdia`` or the path of a readable deck file."""
    from flutterlab.errors import FlutterlabError
    from flutterlab.io.inputs import check_deck_file

    name = str(value).strip()
    if name.lower() in _MODELS:
        return name.lower()
    try:
        check_deck_file(name)
    except FlutterlabError as exc:
        raise typer.BadParameter(f"{exc} (MODEL is the built-in model 'xdia' or a deck "
                                 "file)") from None
    return name


def _is_deck(model: str) -> bool:
    return str(model).strip().lower() not in _MODELS


def parse_pairs(values) -> dict[str, list[int]]:
    """``["AIL1:2905,AIL1:2906", "AIL2:25"]`` -> ``{"AIL1": [2905, 2906], "AIL2": [25]}``
    (labels upper case).

    Raises
    ------
    ModelError
        An item that is not ``SURFACE:GRID`` with a positive integer grid.
    """
    out: dict[str, list[int]] = {}
    for text in values or ():
        for item in str(text).replace(";", ",").split(","):
            item = item.strip()
            if not item:
                continue
            lab, sep, grid = item.partition(":")
            if not sep or not lab.strip() or not grid.strip().isdigit() or int(grid) <= 0:
                raise ModelError(f"--pair expects SURFACE:GRID (e.g. AIL1:2905), got {item!r}",
                                 card="CONTROL", field="pair")
            g = out.setdefault(lab.strip().upper(), [])
            if int(grid) not in g:
                g.append(int(grid))
    return out


def default_family_speeds(speed: float | None, speeds=None) -> list[float]:
    """Family speeds of a deck design: the design speeds and :data:`FAMILY_SPAN` below the
    lowest and above the highest."""
    v = [float(speed)] if speeds is None else [float(x) for x in speeds]
    return sorted({round((1 - FAMILY_SPAN) * min(v), 10), *v,
                   round((1 + FAMILY_SPAN) * max(v), 10)})


# --------------------------------------------------------------------------------------------
# design
# --------------------------------------------------------------------------------------------
def _family(meta_speeds=None):
    from flutterlab.examples.xdia.control import DESIGN_SPEEDS, xdia_family

    return xdia_family(DESIGN_SPEEDS if meta_speeds is None else meta_speeds)


def _deck_family(deck, setup):
    from flutterlab.control.deck import deck_family

    return deck_family(deck, setup)


_DECK_OPTIONS = ("surfaces", "sensors", "pairs", "family_speeds", "subcase", "n_modes")


def _design_deck(deck, law: str, *, speed, speeds, surfaces, sensors, pairs, units, g0,
                 family_speeds, subcase, n_modes, family):
    """The deck branch of :func:`design_command`: every option checked before the family is
    built.  Returns ``(design, family, fingerprint, meta)``."""
    from flutterlab.control import deck as dk

    key = str(law).lower()
    if key not in dk.DECK_LAWS:
        raise ModelError(f"law {law!r} is not defined on a deck (deck laws: "
                         f"{', '.join(dk.DECK_LAWS)}; 'soff' is the X-DIA's sensor set)",
                         card="CONTROL", field="law")
    pr = pairs if isinstance(pairs, dict) else parse_pairs(pairs)
    if not surfaces:
        raise ModelError("a deck needs the AESURF surfaces to drive (--surfaces AIL1,AIL2)",
                         card="CONTROL", field="surfaces")
    if key == "ilaf":
        if not pr:
            raise ModelError("ILAF needs the sensors paired with each surface (--pair "
                             "SURFACE:GRID)", card="CONTROL", field="pair")
        paired = list(dict.fromkeys(g for gs in pr.values() for g in gs))
        sensors = paired if not sensors else sensors
    elif pr:
        raise ModelError(f"--pair is for ILAF, not {key.upper()}", card="CONTROL",
                         field="pair")
    if not sensors:
        raise ModelError("a deck needs the sensor grids (--sensors 2901,22)", card="CONTROL",
                         field="sensors")
    if key in ("lqg", "ilaf") and speeds is not None:
        raise ModelError(f"{key} is designed at one speed (--speed); --speeds is for the SOF "
                         "laws", card="CONTROL", field="speeds")
    if speed is None and speeds is None:
        raise ModelError(f"{key.upper()} on a deck: give the design speed (--speed, deck "
                         "units)", card="CONTROL", field="speed")
    fs = family_speeds if family_speeds else default_family_speeds(speed, speeds)
    setup = dk.deck_setup(surfaces, sensors, units=units, g0=g0, family_speeds=fs,
                          subcase=subcase, n_modes=n_modes)
    if key == "ilaf":
        pr = dk.check_pairs(setup, pr)
        miss = [s for s in setup.surfaces if s not in pr]
        if miss:
            raise ModelError(f"ILAF: surfaces {', '.join(miss)} have no paired sensor "
                             "(--pair SURFACE:GRID)", card="CONTROL", field="pair")
        unpaired = [g for g in setup.sensors if not any(g in gs for gs in pr.values())]
        if unpaired:
            raise ModelError(f"ILAF reads the paired grids only: grids "
                             f"{', '.join(map(str, unpaired))} of --sensors are paired with "
                             "no surface", card="CONTROL", field="sensors")
    fam, inp = family if family is not None else _deck_family(deck, setup)
    d = dk.design_deck(key, fam, inp, setup, speed=speed, speeds=speeds,
                       pairs=pr if key == "ilaf" else None)
    meta = {"model": "deck", "deck": str(deck), "deck_setup": setup.to_dict(),
            "family_speeds": list(setup.family_speeds),
            "pairs": {k: list(v) for k, v in pr.items()} if key == "ilaf" else None}
    return d, fam, dk.deck_fingerprint(fam, inp, setup), meta


def design_command(model: str, law: str, out: str | Path, *, speed: float | None = None,
                   speeds=None, as_json: bool = False, force: bool = False, family=None,
                   echo: Callable[[str], None] | None = None, surfaces=None, sensors=None,
                   pairs=None, units: str = "g", g0: float = 9.80665, family_speeds=None,
                   subcase: int | None = None, n_modes: int | None = None) -> dict:
    """Design a law on the X-DIA family or a deck's and save it (module docstring).

    ``family`` (``(ASEFamily, RomInputs)`` of :func:`flutterlab.examples.xdia.control.
    xdia_family` on its design speeds, or of :func:`flutterlab.control.deck.deck_family`)
    skips building it.  ``speed`` defaults to 45 m/s on the X-DIA and is required on a deck
    (unless SOF ``speeds`` are given).  The deck options (``surfaces``, ``sensors``,
    ``pairs``, ``units``, ``g0``, ``family_speeds``, ``subcase``, ``n_modes``) are those of
    :func:`flutterlab.control.deck.deck_setup`; ``pairs`` a mapping or ``SURFACE:GRID``
    strings (:func:`parse_pairs`).  Returns the printed document.

    Raises
    ------
    ModelError
        Deck options on the built-in model, a law not defined on a deck, missing surfaces,
        sensors or speed, an unknown AESURF label or grid (named), bad pairs.
    """
    from flutterlab.control.closed_loop import closed_loop_matrix, feedback_law
    from flutterlab.control.designs import save_controller_design
    from flutterlab.control.io import model_fingerprint

    echo = print if echo is None else echo
    if _is_deck(model):
        d, fam, fingerprint, meta = _design_deck(
            model, law, speed=speed, speeds=speeds, surfaces=surfaces, sensors=sensors,
            pairs=pairs, units=units, g0=g0, family_speeds=family_speeds, subcase=subcase,
            n_modes=n_modes, family=family)
    else:
        from flutterlab.examples.xdia.control import design_xdia

        given = [k for k, v in zip(_DECK_OPTIONS, (surfaces, sensors, pairs, family_speeds,
                                                   subcase, n_modes), strict=True)
                 if v not in (None, [], {}, ())]
        if given or units != "g":
            raise ModelError(f"{', '.join(given or ['units'])}: deck options; the built-in "
                             "model has its own sensor sets, servos and family",
                             card="CONTROL", field=(given or ["units"])[0])
        fam, inp = family if family is not None else _family()
        d = design_xdia(law, fam, inp, speed=45.0 if speed is None else speed, speeds=speeds)
        fingerprint = model_fingerprint(fam[0].sys)
        meta = {"model": model, "family_speeds": [float(x) for x in fam.speeds]}
    fb = feedback_law(d.chain, d.sys)
    check = []
    for V in d.speeds:
        lam = np.linalg.eigvals(closed_loop_matrix(fam.at(V).sys, fb))
        lam = lam[np.abs(lam) >= 2 * np.pi * fam.f_min_hz]
        check.append({"velocity": V, "max_real": float(lam.real.max())})
    save_controller_design(out, d, fingerprint, force=force, meta=meta)
    doc = {"model": meta["model"], "law": law, "name": d.name, "speeds": list(d.speeds),
           "order": d.order, "inputs": list(d.sys.input_labels),
           "outputs": list(d.sys.output_labels), "weights": d.weights,
           "gain": np.asarray(d.sys.D).tolist() if d.order == 0 else None,
           "design_speed_stability": check, "notes": list(d.notes), "flags": list(d.flags),
           "out": str(out)}
    if meta["model"] == "deck":
        setup = meta["deck_setup"]
        doc.update(deck=meta["deck"], surfaces=setup["surfaces"], sensors=setup["sensors"],
                   units=setup["units"], family_speeds=meta["family_speeds"])
    if d.law == "ilaf":
        doc["colocation"] = [{"pair": c.name, "colocated": c.colocated,
                              "modes": [r for r in c.table() if r["significant"]]}
                             for c in d.details.checks]
    if as_json:
        echo(json.dumps(doc, indent=1))
        return doc
    vu = "(deck units)" if meta["model"] == "deck" else "m/s"
    echo(f"{d.name}: {law.upper()} on {model}, design speed(s) "
         f"{', '.join(f'{v:g}' for v in d.speeds)} {vu}; controller order {d.order}, "
         f"{len(doc['inputs'])} measurements -> {len(doc['outputs'])} commands")
    echo("weights: " + "; ".join(f"{k} = {v}" for k, v in d.weights.items()))
    if doc["gain"] is not None:
        echo("gain (u = K y, rows " + ", ".join(doc["outputs"]) + "):")
        echo("  " + " ".join(f"{m:>14s}" for m in doc["inputs"]))
        for row in doc["gain"]:
            echo("  " + " ".join(f"{g:14.6g}" for g in row))
    for c in check:
        state = "stable" if c["max_real"] < 0 else "UNSTABLE"
        echo(f"closed loop at {c['velocity']:g}: max Re(lambda) {c['max_real']:.5g} 1/s "
             f"({state})")
    for c in doc.get("colocation", []):
        bad = [r["mode"] for r in c["modes"] if not r["agree"]]
        echo(f"co-location {c['pair']}: " + ("signs agree on every significant mode" if not bad
                                              else f"signs differ on {', '.join(bad)}"))
    for n in d.notes:
        echo(f"note: {n}")
    for f in d.flags:
        echo(f"flag: {f}")
    echo(f"controller saved to {out}")
    return doc


# --------------------------------------------------------------------------------------------
# analyze
# --------------------------------------------------------------------------------------------
def _point(search) -> dict | None:
    return None if search.point is None else search.point.to_dict()


def _full_model(inp, feedback, v_lo: float, v_hi: float, step: float = 0.25) -> dict | None:
    """The full-model closed-loop PK (no RFA) on speeds ``step`` apart, when the flutter stage
    provides it (None otherwise)."""
    try:
        from flutterlab.flutter.closed_loop import closed_loop_flutter
    except ImportError:
        return None
    n = max(int(np.ceil((v_hi - v_lo) / step)), 1)
    res = closed_loop_flutter(inp, feedback, np.linspace(v_lo, v_hi, n + 1))
    c = res.flutter
    return {"flutter": None if c is None else {"velocity": float(c.velocity),
                                               "frequency_hz": float(c.frequency_hz)},
            "method": "pk", "converged": bool(res.converged), "notes": list(res.notes)}


def _fmt(x, spec):
    return "none" if x is None else format(x, spec)


def format_analysis(doc: dict) -> str:
    """The text report of ``flutterlab control analyze``."""
    lines = [f"controller {doc['controller']} ({doc['law']}, designed at "
             f"{', '.join(f'{v:g}' for v in doc['design_speeds'])}), speeds "
             f"{doc['speeds'][0]:g} .. {doc['speeds'][-1]:g}"]
    for key, title in (("open_loop", "open loop"), ("closed_loop", "closed loop (ROM)")):
        fl = doc[key]["flutter"]
        lines.append(f"{title}: " + ("no flutter" if fl is None else
                                     f"flutter V = {fl['velocity']:.4f}, f = "
                                     f"{fl['frequency_hz']:.4f} Hz") + f" ({doc[key]['message']})")
    full = doc["closed_loop_full_model"]
    if full is None:
        lines.append("closed loop (full model, PK): not available")
    else:
        fl = full["flutter"]
        lines.append("closed loop (full model, PK): " + (
            f"no flutter over {doc['speeds'][0]:g} .. {doc['search_to']:g}" if fl is None else
            f"flutter V = {fl['velocity']:.4f}, f = {fl['frequency_hz']:.4f} Hz")
            + ("" if full["converged"] else " (NOT every root converged)"))
    lines.append("MARGINS (loop broken at the command, the others closed; GM factor nearest 1, "
                 "GM+ / GM- the nearest above / below 1, PM deg nearest 0, DM s)")
    lines.append(f"{'V':>8s} {'loop':>10s} {'GM':>9s} {'GM+':>9s} {'GM-':>9s} {'PM':>9s} "
                 f"{'DM':>9s} {'cross':>5s} stable")
    for m in doc["margins"]:
        lines.append(f"{m['velocity']:8.3f} {m['loop']:>10s} {_fmt(m['gm'], '9.4f')} "
                     f"{_fmt(m['gm_upper'], '9.4f')} {_fmt(m['gm_lower'], '9.4f')} "
                     f"{_fmt(m['pm_deg'], '9.3f')} {_fmt(m['dm_s'], '9.5f')} "
                     f"{len(m['crossings']):5d} {'yes' if m['stable'] else 'NO'}")
        lines.extend(f"{'':8s} flag: {f}" for f in m["flags"])
    if doc["robustness"]:
        lines.append(f"ROBUSTNESS (maximum stable speed over {doc['speeds'][0]:g} .. "
                     f"{doc['search_to']:g})")
        for r in doc["robustness"]:
            v = r["max_stable_velocity"]
            what = (f"{v:.4f}" if v is not None else
                    {"stable": f"> {doc['search_to']:g} (stable over the range)",
                     "unstable": f"< {doc['speeds'][0]:g} (unstable at the lowest speed)"}.get(
                        r["status"], f"none ({r['message']})"))
            f = r["frequency_hz"]
            lines.append(f"  {r['variant']:>28s}  {what}" + (f"  ({f:.4f} Hz)" if f else ""))
    lines.extend(f"note: {n}" for n in doc["notes"])
    lines.extend(f"flag: {f}" for f in doc["flags"])
    return "\n".join(lines)


#: the plot files of ``control analyze --plot``
ANALYZE_PLOTS = ("vg_closed_loop.png", "margins.png")


def _plots(plot: Path, fam, feedback, v, doc) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from flutterlab.control.closed_loop import closed_loop_sweep
    from flutterlab.io.results import save_png

    plot.mkdir(parents=True, exist_ok=True)
    ol, cl = fam.sweep(v), closed_loop_sweep(fam, feedback, v)
    fmin = fam.f_min_hz
    fig, (ag, af) = plt.subplots(2, 1, sharex=True, figsize=(7, 7))
    for sw, style, lab in ((cl, dict(marker="x", color="C3", s=12), "closed loop"),
                           (ol, dict(marker=".", color="0.3", s=6), "open loop")):
        lam = sw.eigenvalues
        vv = np.broadcast_to(sw.velocity[:, None], lam.shape)
        keep = (lam.imag > 0) & (np.abs(lam) >= 2 * np.pi * fmin)
        zeta = -lam.real / np.abs(lam)
        keep &= zeta < 0.5
        ag.scatter(vv[keep], 2 * zeta[keep], label=lab, **style)
        af.scatter(vv[keep], lam.imag[keep] / (2 * np.pi), **style)
    ag.axhline(0.0, color="k", lw=0.8)
    ag.set_ylabel("damping g = 2 zeta")
    af.set_ylabel("frequency (Hz)")
    af.set_xlabel("velocity (m/s)")
    ag.set_title(f"{doc['name']}: open vs closed loop (roots above {fmin:.3g} Hz, "
                 "zeta < 0.5)")
    ag.legend(loc="upper left")
    paths = [plot / ANALYZE_PLOTS[0]]
    save_png(fig, paths[-1], bbox_inches="tight")
    plt.close(fig)
    fig, (ag, ap) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for i, loop in enumerate(sorted({m["loop"] for m in doc["margins"]})):
        rows = [m for m in doc["margins"] if m["loop"] == loop]
        vv = [m["velocity"] for m in rows]
        gm = [np.nan if m["gm"] is None else max(m["gm"], 1 / m["gm"]) for m in rows]
        pm = [np.nan if m["pm_deg"] is None else abs(m["pm_deg"]) for m in rows]
        ag.plot(vv, gm, "o-", color=f"C{i}", label=loop)
        ap.plot(vv, pm, "o-", color=f"C{i}")
    ag.set_ylabel("gain margin, max(GM, 1/GM)")
    ap.set_ylabel("|phase margin| (deg)")
    ap.set_xlabel("velocity (m/s)")
    ag.legend()
    paths.append(plot / ANALYZE_PLOTS[1])
    save_png(fig, paths[-1], bbox_inches="tight")
    plt.close(fig)
    return paths


def analyze_command(model: str, controller: str | Path, speeds, *, as_json: bool = False,
                    plot: str | Path | None = None, search_to: float | None = None,
                    robustness: bool = True, noise_rms: float | None = 0.01,
                    robustness_variants: Sequence[str] = ROBUSTNESS_VARIANTS,
                    full_model: bool = True, family=None,
                    echo: Callable[[str], None] | None = None) -> dict:
    """Analyse a saved controller on the X-DIA family or a deck's (module docstring); returns
    the JSON document.  ``family`` (as :func:`design_command`) skips building it.  On a deck
    the family is rebuilt from the setup stored with the controller (surfaces, grids, units,
    family speeds, subcase, modes).  ``robustness_variants`` picks the robustness table's
    kinds of variant among :data:`ROBUSTNESS_VARIANTS` (``("gain",)`` is fig. 6.11's scheme).

    Raises
    ------
    ModelError
        A controller designed for another model or deck (states, sensors, surfaces, modes or
        flight condition differ), a speed outside the RFA's Mach, bad speeds.
    """
    from flutterlab.control import closed_loop as cl
    from flutterlab.control.designs import load_controller_design
    from flutterlab.control.io import load_controller, model_fingerprint

    echo = print if echo is None else echo
    v = np.asarray(parse_speed_range(speeds))
    hi = float(v[-1]) if search_to is None else float(search_to)
    if hi < v[-1]:
        raise ModelError(f"search_to {hi:g} is below the last speed {v[-1]:g}",
                         card="CONTROL", field="search_to")
    design, meta = load_controller_design(controller)    # a controller file, before the family
    saved = meta.get("model", "deck" if _is_deck(model) else model)
    if _is_deck(model):
        from flutterlab.control import deck as dk

        if saved != "deck" or "deck_setup" not in meta:
            raise ModelError(f"controller {controller} was designed for the built-in model "
                             f"{saved!r}, not for a deck ({model})", card="CONTROLLER",
                             field="model")
        setup = dk.DeckSetup.from_dict(meta["deck_setup"])
        fam, inp = family if family is not None else _deck_family(model, setup)
        fp = dk.deck_fingerprint(fam, inp, setup)
        if load_controller(controller).fingerprint != fp:
            raise ModelError(f"controller {controller} was designed for another deck "
                             f"({meta.get('deck')}): the modes, flight condition, surfaces or "
                             f"sensors of {model} differ", card="CONTROLLER",
                             field="fingerprint")
        loops, watch = dk.deck_loops(setup), [dk.sensor_name(g) for g in setup.sensors]
    else:
        from flutterlab.examples.xdia.control import LOOPS
        from flutterlab.examples.xdia.rom import ACCELEROMETERS

        if saved != model:
            what = f"the deck {meta.get('deck')}" if saved == "deck" else repr(saved)
            raise ModelError(f"controller {controller} was designed for {what}, not {model!r}",
                             card="CONTROLLER", field="model")
        fam, inp = family if family is not None else _family(meta.get("family_speeds"))
        fp = model_fingerprint(fam[0].sys)
        loops, watch = LOOPS, list(ACCELEROMETERS)
    design, meta = load_controller_design(controller, fp)
    fb = cl.feedback_law(design.chain, design.sys)
    ol = fam.flutter(float(v[0]), hi)
    clf = cl.flutter_onset(fam, fb, float(v[0]), hi)
    margins = cl.speed_margins(fam, fb, v, loops=loops)
    bad = sorted(set(robustness_variants) - set(ROBUSTNESS_VARIANTS))
    if bad:
        raise ModelError(f"unknown robustness variants {bad} (variants: "
                         f"{', '.join(ROBUSTNESS_VARIANTS)})", card="CONTROL",
                         field="robustness_variants")
    kinds = set(robustness_variants)
    rob = (cl.robustness(fam, design.chain, design.sys, float(v[0]), hi,
                         gains=cl.GAIN_SCALES if "gain" in kinds else (),
                         delays=cl.DELAYS if "delay" in kinds else (),
                         sensor_loss="sensor_loss" in kinds,
                         noise_rms=noise_rms if "noise" in kinds else None,
                         watch=watch) if robustness else [])
    doc = {"model": saved, "controller": str(controller), "law": design.law,
           "name": design.name, "design_speeds": list(design.speeds),
           "weights": design.weights, "speeds": v.tolist(), "search_to": hi,
           "open_loop": {"flutter": _point(ol), "message": ol.message},
           "closed_loop": {"flutter": _point(clf), "method": "rom", "message": clf.message},
           "closed_loop_full_model": (_full_model(inp, fb, float(v[0]), hi) if full_model
                                      else None),
           "margins": [m.to_dict() for m in margins],
           "robustness": [r.to_dict() for r in rob],
           "notes": list(design.notes) + [f"ROM: {f}" for f in fam.flags],
           "flags": list(design.flags)}
    if saved == "deck":
        doc["deck"] = str(model)
    if plot is not None:
        doc["plots"] = [str(p) for p in _plots(Path(plot), fam, fb, v, doc)]
    if as_json:
        echo(json.dumps(doc, indent=1))
    else:
        echo(format_analysis(doc))
        for p in doc.get("plots", []):
            echo(f"plot written: {p}")
    return doc


# --------------------------------------------------------------------------------------------
# typer commands
# --------------------------------------------------------------------------------------------
@control_app.command("design")
def _design(
    model: Annotated[str, typer.Argument(callback=_model_option, metavar="MODEL",
                                         help="the built-in model 'xdia', or a deck with "
                                              "AESURF surfaces")],
    law: Annotated[str, typer.Option("--law", metavar="|".join(_LAWS), callback=choice(*_LAWS),
                                     help="control law (reference document table 6.10)")],
    out: Annotated[Path, typer.Option("--out", metavar="FILE",
                                      help="controller file (HDF5)")],
    speed: Annotated[float | None, typer.Option(
        "--speed", callback=positive_finite,
        help="design speed of LQG, ILAF and a one-speed SOF (m/s on xdia, default 45; deck "
             "units on a deck, required)")] = None,
    speeds: Annotated[str | None, typer.Option(
        "--speeds", metavar="V,V,...", callback=float_list("40,42,45,47"),
        help="SOF laws: design on these speeds together (multi-speed)")] = None,
    surfaces: Annotated[str | None, typer.Option(
        "--surfaces", metavar="LABEL,LABEL,...",
        help="deck: AESURF labels driven by servos (15 Hz, zeta 0.707)")] = None,
    sensors: Annotated[str | None, typer.Option(
        "--sensors", metavar="GRID,GRID,...",
        help="deck: accelerometer grids (vertical, T3); ILAF: default the --pair grids")] = None,
    pair: Annotated[list[str] | None, typer.Option(
        "--pair", metavar="SURFACE:GRID",
        help="deck, ILAF: a sensor co-located with a surface (repeat, or comma-separate)")
    ] = None,
    units: Annotated[str, typer.Option(
        "--units", metavar="g|m/s2", callback=choice("g", "m/s2"),
        help="deck: accelerometer units (g, or model length units per s^2)")] = "g",
    g0: Annotated[float, typer.Option(
        "--g0", callback=positive_finite,
        help="deck: gravity in model length units per s^2 for --units g (386.089 for "
             "inches)")] = 9.80665,
    family_speeds: Annotated[str | None, typer.Option(
        "--family-speeds", metavar="V,V,...", callback=float_list("40,42,45,47"),
        help="deck: speeds of the state-space family (default: the design speeds and 15 % "
             "below / above them)")] = None,
    subcase: Annotated[int | None, typer.Option(
        "--subcase", help="deck: subcase whose METHOD/SPC/FMETHOD/SDAMP to use (default: the "
                          "first with FMETHOD)")] = None,
    nmodes: Annotated[int | None, typer.Option(
        "--nmodes", callback=at_least(1),
        help="deck: modes kept (default LMODES / all)")] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite --out if it exists")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Design a control law on the model's state-space family and save it."""
    from flutterlab.io.results import check_output_path

    check_output_path(out, force)
    if speeds is not None and law in ("lqg", "ilaf"):
        raise typer.BadParameter(f"{law} is designed at one speed (--speed); --speeds is for "
                                 "the SOF laws", param_hint="--speeds")
    try:
        pairs = parse_pairs(pair)
    except ModelError as exc:
        raise typer.BadParameter(exc.message, param_hint="--pair") from None
    name = f"deck {model}" if _is_deck(model) else "X-DIA"
    with progress(f"control design: {name} family, {law.upper()}"):
        design_command(model, law, out, speed=speed, speeds=speeds, as_json=as_json,
                       force=force, echo=typer.echo, surfaces=surfaces, sensors=sensors,
                       pairs=pairs or None, units=units, g0=g0, family_speeds=family_speeds,
                       subcase=subcase, n_modes=nmodes)


@control_app.command("analyze")
def _analyze(
    model: Annotated[str, typer.Argument(callback=_model_option, metavar="MODEL",
                                         help="the built-in model 'xdia', or the deck the "
                                              "controller was designed on")],
    controller: Annotated[Path, typer.Option(
        "--controller", metavar="FILE", help="controller file written by 'control design'")],
    speeds: Annotated[str, typer.Option(
        "--speeds", metavar="START:STOP:STEP", callback=_speed_range_option,
        help="analysis speeds (m/s), e.g. 38:50:0.5 or 40,42,45,47")],
    plot: Annotated[Path | None, typer.Option(
        "--plot", metavar="DIR",
        help="write V-g/V-f (open vs closed) and margin plots into DIR")] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite the plot files")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
    search_to: Annotated[float | None, typer.Option(
        "--search-to", callback=positive_finite,
        help="search the flutter points up to this speed (default: the last of "
             "--speeds)")] = None,
    no_robustness: Annotated[bool, typer.Option("--no-robustness",
                                                help="skip the robustness table")] = False,
    noise: Annotated[float, typer.Option(
        "--noise", callback=positive_finite,
        help="sensor-noise RMS of the noise variant (sensor units: g on xdia)")] = 0.01,
    no_full_model: Annotated[bool, typer.Option(
        "--no-full-model", help="skip the full-model closed-loop PK (no RFA)")] = False,
) -> None:
    """Closed loop of a saved controller: flutter points, margins, robustness."""
    from flutterlab.io.inputs import check_input_file
    from flutterlab.io.results import check_plot_files

    check_input_file(controller, "controller file")
    if plot is not None:
        check_plot_files(plot, ANALYZE_PLOTS, force)
    if search_to is not None and search_to < speeds[-1]:
        raise typer.BadParameter(f"must be at least the last speed {speeds[-1]:g}",
                                 param_hint="--search-to")
    name = f"deck {model}" if _is_deck(model) else "X-DIA"
    with progress(f"control analyze: {name} family, closed loop"):
        analyze_command(model, controller, speeds, as_json=as_json, plot=plot,
                        search_to=search_to, robustness=not no_robustness, noise_rms=noise,
                        full_model=not no_full_model, echo=typer.echo)
