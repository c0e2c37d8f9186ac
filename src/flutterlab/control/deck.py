"""Control laws on a NASTRAN deck: any deck with AESURF surfaces and named sensor grids.

The built-in X-DIA carries its own sensor sets, weights and laws
(:mod:`flutterlab.examples.xdia.control`); this module has the generic pieces a deck user needs
to design and analyse a flutter-suppression law with :mod:`flutterlab.control.designs`:

* :func:`deck_family`: the state-space family of a deck (:func:`flutterlab.ss.rom.rom_inputs`
  and :func:`~flutterlab.ss.rom.rom_family`) with an ideal servo of the reference document's
  eq. 6.1 (:data:`flutterlab.ss.cli.DECK_SERVO`: 15 Hz, zeta 0.707; ``K_delta`` is not modelled,
  the GAF table has no hinge-moment rows) on each named AESURF surface (``coupling="column"``:
  the surface's ``Qhc`` column; command ``delta_c_<LABEL>``, rad) and an accelerometer at each
  named grid (vertical, the basic T3 component; output ``grid<ID>``, in g, ``g0`` = 9.80665
  model length units / s^2 by default, or in model units, ``units="m/s2"``, as
  :class:`flutterlab.ss.Sensor`).  The deck is read once and the labels and grids are checked
  against it before any modes are computed.
* :func:`deck_chain`: the signal chain of fig. 7.1 (accelerometer eq. 6.3, washout eq. 6.2,
  pseudo-integrators eq. 6.4) with the measurements of a law (:data:`DECK_QUANTITIES`):
  ``lqg``: the accelerations of the sensors; ``sof``: acceleration and velocity of each sensor;
  ``sofff``: velocities; ``ilaf``: the velocity of the sensors paired with each surface.
* :func:`design_deck`: the law with the default weights below, which do not depend on any
  particular model (stated in :attr:`ControllerDesign.weights` of every design):

  - SOF / SOFFF (eq. 5.5 of the reference document with the cost of eq. 5.4, ``T -> inf``;
    :func:`flutterlab.control.sof`): ``Q`` the structural energy of the elastic modes,
    ``x'Qx = q' Khh q + q_dot' Mhh q_dot`` over the modes whose natural frequency is above
    1e-3 of the highest (:func:`modal_energy_weight`; no weight on the lag, servo and chain
    states); ``R = I`` (:data:`DECK_SOF_R`); ``X0`` a unit modal-velocity impulse on every mode
    plus ``1e-3 I`` on every state (:func:`modal_impulse_covariance`, so that ``X0 > 0``,
    Moerder & Calise 1985, IEEE TAC 30(9)); full gain (every surface from every measurement); several
    design speeds are weighted equally.
  - LQG (:func:`flutterlab.control.lqg`): ``Q = C'C`` (the measured accelerations, output
    weighting), ``R = I``, process noise on the commands (``G = B``) of intensity
    ``QN = 1000 I``, measurement noise ``RN = I`` (noise at the plant input large against
    the measurement noise recovers the regulator's loop at the input: Doyle & Stein 1979,
    "Robustness with observers", IEEE TAC 24(4)); the design plant is reduced by balanced
    truncation (:func:`flutterlab.control.reduce_model`) to :data:`DECK_LQG_ORDER` states (all of
    its states when it has fewer).
  - ILAF (:func:`flutterlab.control.designs.ilaf_design`): the gain rule there at the design
    speed; the co-location check (:func:`deck_colocation`) compares the sensors' mean vertical
    mode shape with the surface's generalized aerodynamic force per unit rotation,
    ``Re Qhc(k_min)`` (the smallest reduced frequency of the GAF table), mode by mode.

* :func:`deck_fingerprint`: what ties a controller to its deck (module :mod:`flutterlab.control.
  io`): the plant's state, input and output names and sizes
  (:func:`flutterlab.control.model_fingerprint`) together with the natural frequencies of the
  modes (6 significant digits), the density, Mach, REFC, the surfaces, the sensor grids and
  their units -- a controller designed on another deck, or on the same deck with other modes
  or another flight condition, is refused.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flutterlab.control.chain import SignalChain
from flutterlab.control.designs import (
    ColocationCheck,
    ControllerDesign,
    colocation_check,
    ilaf_design,
    lqg_design,
    modal_energy_weight,
    modal_impulse_covariance,
    sof_design,
)
from flutterlab.errors import ModelError

__all__ = ["DECK_LAWS", "DECK_QUANTITIES", "DECK_SOF_R", "DECK_SOF_X0_FLOOR", "DECK_LQG_R",
           "DECK_LQG_QN", "DECK_LQG_RN", "DECK_LQG_ORDER", "DeckSetup", "deck_setup",
           "check_deck_setup", "deck_family", "check_pairs", "sensor_name", "command_name",
           "deck_chain", "deck_loops", "deck_colocation", "design_deck", "deck_fingerprint"]

_CARD = "CONTROL"

#: Control laws on a deck.
DECK_LAWS = ("lqg", "sof", "sofff", "ilaf")
#: Measurements of each law per sensor (module docstring).
DECK_QUANTITIES = {"lqg": ("acceleration",), "sof": ("acceleration", "velocity"),
                   "sofff": ("velocity",), "ilaf": ("velocity",)}
#: SOF control weight ``R = DECK_SOF_R I``.
DECK_SOF_R = 1.0
#: SOF initial-state covariance floor on every state.
DECK_SOF_X0_FLOOR = 1e-3
#: LQG weights (module docstring) and the order of its reduced design plant: 30 states (on the
#: X-DIA deck, 188 states, balanced truncation to 24 had an H-inf error bound of 1.37 and its
#: LQG45 did not stabilize the full plant at 45 m/s; 30: bound 0.45, closed-loop flutter 46.4
#: against the open loop's 41.7 m/s)
DECK_LQG_R, DECK_LQG_QN, DECK_LQG_RN = 1.0, 1000.0, 1.0
DECK_LQG_ORDER = 30


def sensor_name(grid: int) -> str:
    """Output name of the accelerometer at ``grid`` (``"grid2901"``)."""
    return f"grid{int(grid)}"


def command_name(surface: str) -> str:
    """Servo command of an AESURF surface (``"delta_c_AILL"``)."""
    return f"delta_c_{surface}"


@dataclass(frozen=True)
class DeckSetup:
    """What a deck's control family is built from (stored with a controller, so that
    ``control analyze`` rebuilds the same family).

    Attributes
    ----------
    surfaces : tuple of str
        AESURF labels driven by servos (upper case, as the deck's).
    sensors : tuple of int
        Accelerometer grids.
    units : {"g", "m/s2"}
    g0 : float
        Gravity in model length units / s^2 for ``units="g"``.
    family_speeds : tuple of float
        Speeds of the family (they set the RFA's reduced-frequency range).
    subcase, n_modes : int or None
    density, mach : float or None
        Overrides of the FLUTTER card's (:func:`flutterlab.ss.rom.rom_inputs`).
    """

    surfaces: tuple
    sensors: tuple
    units: str = "g"
    g0: float = 9.80665
    family_speeds: tuple = ()
    subcase: int | None = None
    n_modes: int | None = None
    density: float | None = None
    mach: float | None = None

    def to_dict(self) -> dict:
        return {"surfaces": list(self.surfaces), "sensors": list(self.sensors),
                "units": self.units, "g0": self.g0,
                "family_speeds": list(self.family_speeds), "subcase": self.subcase,
                "n_modes": self.n_modes, "density": self.density, "mach": self.mach}

    @classmethod
    def from_dict(cls, d: Mapping) -> DeckSetup:
        names = {"surfaces", "sensors", "units", "g0", "family_speeds", "subcase", "n_modes",
                 "density", "mach"}
        unknown = set(d) - names
        if unknown:
            raise ModelError(f"unknown deck setup fields {sorted(unknown)}", card=_CARD,
                             field="deck")
        return deck_setup(**dict(d))


def _names(text_or_seq, what: str) -> list[str]:
    if isinstance(text_or_seq, str):
        items = [x.strip() for x in text_or_seq.replace(";", ",").split(",")]
    else:
        items = [str(x).strip() for x in (text_or_seq or ())]
    items = [x for x in items if x]
    if not items:
        raise ModelError(f"no {what} given", card=_CARD, field=what)
    dup = sorted({x for x in items if items.count(x) > 1})
    if dup:
        raise ModelError(f"{what} {', '.join(dup)} given twice", card=_CARD, field=what)
    return items


def deck_setup(surfaces, sensors, *, units: str = "g", g0: float = 9.80665,
               family_speeds: Sequence[float] = (), subcase: int | None = None,
               n_modes: int | None = None, density: float | None = None,
               mach: float | None = None) -> DeckSetup:
    """A checked :class:`DeckSetup` (``surfaces``, ``sensors``: sequences or ``"A,B"``).

    Raises
    ------
    ModelError
        No or repeated surfaces / grids, a grid that is not a positive integer, bad units or
        speeds.
    """
    surf = tuple(s.upper() for s in _names(surfaces, "surfaces"))
    grids = []
    for g in _names(sensors, "sensors"):
        if not g.isdigit() or int(g) <= 0:
            raise ModelError(f"sensor {g!r} is not a grid id (a positive integer)",
                             card="GRID", field="ID")
        grids.append(int(g))
    if units not in ("g", "m/s2"):
        raise ModelError(f"sensor units must be 'g' or 'm/s2', got {units!r}", card=_CARD,
                         field="units")
    if not (np.isfinite(g0) and g0 > 0):
        raise ModelError(f"g0 must be positive, got {g0}", card=_CARD, field="g0")
    v = tuple(float(x) for x in family_speeds)
    if v and (not all(np.isfinite(x) and x > 0 for x in v)):
        raise ModelError(f"family speeds must be positive, got {list(v)}", card=_CARD,
                         field="family_speeds")
    return DeckSetup(surf, tuple(grids), units, float(g0), tuple(sorted(set(v))),
                     None if subcase is None else int(subcase),
                     None if n_modes is None else int(n_modes),
                     None if density is None else float(density),
                     None if mach is None else float(mach))


def _read_deck(deck):
    from flutterlab.io.inputs import read_deck
    from flutterlab.model import Model

    if isinstance(deck, Model):
        return deck, deck.source
    return read_deck(Path(deck)), str(deck)


def check_deck_setup(model, setup: DeckSetup, source: str = "") -> None:
    """The setup's AESURF labels and grids are on the deck (before any modes are computed).

    Raises
    ------
    ModelError
        A deck without AESURF, an unknown AESURF label or grid id (named in the message).
    """
    am = model.aero
    labels = [] if am is None else [a.label.upper() for a in am.aesurf.values()]
    if not labels:
        raise ModelError("the deck has no AESURF card: no control surface to drive",
                         card="AESURF", source=source or None)
    for s in setup.surfaces:
        if s not in labels:
            raise ModelError(f"unknown AESURF label {s!r}: the deck has "
                             f"{', '.join(labels)}", card="AESURF", field="LABEL",
                             source=source or None)
    for g in setup.sensors:
        if g not in model.grids:
            raise ModelError(f"unknown grid {g}: no GRID {g} on the deck (sensor "
                             "grids must be structural grids)", card="GRID", id=g, field="ID",
                             source=source or None)


def deck_family(deck, setup: DeckSetup, speeds: Sequence[float] | None = None, *,
                servo: tuple = None, n_lags: int = 6):
    """The state-space family of a deck with servos on the setup's AESURF surfaces and
    accelerometers at its grids (module docstring).

    Parameters
    ----------
    deck : path or flutterlab.model.Model
    setup : DeckSetup
    speeds : sequence of float, optional
        Speeds of the family (default ``setup.family_speeds``).
    servo : (omega_hz, zeta), optional
        Default :data:`flutterlab.ss.cli.DECK_SERVO`.
    n_lags : int
        RFA lags (:func:`flutterlab.ss.rom.rom_family`).

    Returns
    -------
    family : flutterlab.ss.ASEFamily
    inputs : flutterlab.ss.rom.RomInputs

    Raises
    ------
    ModelError
        An unknown AESURF label or grid (:func:`check_deck_setup`), no speeds, and the errors
        of :func:`flutterlab.ss.rom.rom_inputs` (no AERO / MKAERO / FLUTTER card, ...).
    """
    from flutterlab.ss.actuators import Actuator
    from flutterlab.ss.cli import DECK_SERVO
    from flutterlab.ss.rom import rom_family, rom_inputs
    from flutterlab.ss.sensors import Sensor

    v = list(setup.family_speeds if speeds is None else speeds)
    if not v:
        raise ModelError("no family speeds given", card=_CARD, field="family_speeds")
    model, source = _read_deck(deck)
    check_deck_setup(model, setup, source)
    inp = rom_inputs(model, v, subcase=setup.subcase, density=setup.density, mach=setup.mach,
                     n_modes=setup.n_modes, source_name=source)
    labels = [str(x).upper() for x in (inp.gaf.labels or ())]
    miss = [s for s in setup.surfaces if s not in labels]
    if miss:                        # AESURF cards whose columns the GAF table does not hold
        raise ModelError(f"AESURF {', '.join(miss)}: no control column in the GAF table "
                         f"(columns {labels})", card="AESURF", field="LABEL")
    f, z = DECK_SERVO if servo is None else servo
    inp.actuators = [Actuator(s, inp.gaf.labels[labels.index(s)], float(f), float(z))
                     for s in setup.surfaces]
    inp.sensors = [Sensor(g, "z", "acceleration", setup.units, sensor_name(g), g0=setup.g0)
                   for g in setup.sensors]
    inp.notes.append(f"AESURF {', '.join(setup.surfaces)}: ideal servos of eq. 6.1 ({f:g} Hz, "
                     f"zeta {z:g}); K_delta not modelled (no hinge-moment rows); "
                     f"accelerometers T3 at grids {', '.join(map(str, setup.sensors))} "
                     f"({setup.units})")
    fam, _ = rom_family(inp, v, n_lags=n_lags)
    return fam, inp


def deck_fingerprint(family, inputs, setup: DeckSetup) -> str:
    """SHA-256 tying a controller to its deck (module docstring)."""
    from flutterlab.control.io import model_fingerprint

    Mhh = np.asarray(inputs.modes.Mhh, float)
    Khh = np.asarray(inputs.modes.Khh, float)
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(Mhh, Khh)).real)
    f = np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)
    doc = {"plant": model_fingerprint(family[0].sys),
           "frequencies_hz": [float(f"{x:.6g}") for x in f],
           "rho": float(f"{inputs.rho:.6g}"), "mach": float(f"{inputs.mach:.6g}"),
           "refc": float(f"{inputs.refc:.6g}"), "surfaces": list(setup.surfaces),
           "sensors": list(setup.sensors), "units": setup.units,
           "g0": float(f"{setup.g0:.6g}")}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


# --------------------------------------------------------------------------------------------
# chains and weights
# --------------------------------------------------------------------------------------------
def deck_chain(law: str, setup: DeckSetup, pairs: Mapping[str, Sequence[int]] | None = None,
               **options) -> SignalChain:
    """The chain of fig. 7.1 with the measurements of ``law`` on the setup's sensors
    (:data:`DECK_QUANTITIES`); ILAF reads the paired grids only.  ``options`` are further
    :class:`SignalChain` fields.

    Raises
    ------
    ModelError
        Unknown law; ILAF without pairs.
    """
    key = str(law).lower()
    if key not in DECK_LAWS:
        raise ModelError(f"unknown control law {law!r} on a deck (known: "
                         f"{', '.join(DECK_LAWS)})", card=_CARD, field="law")
    grids = list(setup.sensors)
    if key == "ilaf":
        if not pairs:
            raise ModelError("ILAF needs the sensors paired with each surface "
                             "(--pair SURFACE:GRID)", card=_CARD, field="pairs")
        grids = [g for g in setup.sensors if any(g in gs for gs in pairs.values())]
    names = [sensor_name(g) for g in grids]
    q = DECK_QUANTITIES[key]
    return SignalChain(tuple(names), tuple(command_name(s) for s in setup.surfaces),
                       quantities={n: q for n in names}, **options)


def deck_loops(setup: DeckSetup) -> dict:
    """Loops of the margins table: each surface broken with the others closed (named by its
    label) and, with several surfaces, ``"all"``: every command together, in the AESURF sense."""
    loops = {s: command_name(s) for s in setup.surfaces}
    if len(setup.surfaces) > 1:
        loops["all"] = tuple(1.0 for _ in setup.surfaces)
    return loops


def _elastic_band(modes) -> tuple[float, float]:
    """The elastic modes: natural frequency above 1e-3 of the highest (Hz)."""
    Mhh, Khh = np.asarray(modes.Mhh, float), np.asarray(modes.Khh, float)
    f = np.sqrt(np.clip(np.diag(Khh) / np.diag(Mhh), 0, None)) / (2 * np.pi)
    return (1e-3 * f.max(), np.inf) if f.max() > 0 else (np.inf, np.inf)


def deck_colocation(inputs, surface: str, grids: Sequence[int]) -> ColocationCheck:
    """Co-location check of a surface and its paired sensors (module docstring).

    ``phi_A``: the sensors' mean vertical (T3) mode shape; ``phi_F``: ``Re Qhc`` of the
    surface's AESURF column at the smallest reduced frequency of the GAF table.
    """
    from flutterlab.ss.sensors import Sensor, sensor_rows

    gaf = inputs.gaf.at_mach(inputs.mach)
    labels = [str(x).upper() for x in (gaf.labels or ())]
    if gaf.Qhc is None or surface not in labels:
        raise ModelError(f"{surface}: no AESURF column for it in the GAF table (labels "
                         f"{labels})", card="AESURF", field="LABEL")
    nh = gaf.nh
    phi_a = sensor_rows(inputs.modes, [Sensor(int(g), "z", "displacement") for g in grids],
                        nh).mean(axis=0)
    phi_f = np.real(gaf.Qhc[0, 0, :, labels.index(surface)])
    Mhh, Khh = np.asarray(inputs.modes.Mhh), np.asarray(inputs.modes.Khh)
    f = np.sqrt(np.clip(np.diag(Khh)[:nh] / np.diag(Mhh)[:nh], 0, None)) / (2 * np.pi)
    return colocation_check(phi_a, phi_f, name=f"{surface} / "
                            f"{', '.join(sensor_name(g) for g in grids)}",
                            frequencies_hz=f, labels=[f"mode {i + 1}" for i in range(nh)])


def check_pairs(setup: DeckSetup, pairs) -> dict[str, list[int]]:
    """ILAF pairs ``{surface: grids}`` checked against the setup (labels upper case).

    Raises
    ------
    ModelError
        A surface or grid that is not in the setup, a surface paired with no grid.
    """
    out: dict[str, list[int]] = {}
    for s, gs in dict(pairs or {}).items():
        lab = str(s).upper()
        if lab not in setup.surfaces:
            raise ModelError(f"ILAF pair {s}: {lab!r} is not among the surfaces "
                             f"{', '.join(setup.surfaces)}", card="AESURF", field="LABEL")
        for g in gs:
            if int(g) not in setup.sensors:
                raise ModelError(f"ILAF pair {s}:{g}: grid {g} is not among the sensors "
                                 f"{', '.join(map(str, setup.sensors))}", card="GRID",
                                 id=int(g), field="ID")
        if not list(gs):
            raise ModelError(f"ILAF pair {s}: no grid", card=_CARD, field="pairs")
        have = out.setdefault(lab, [])
        have.extend(g for g in dict.fromkeys(int(x) for x in gs) if g not in have)
    return out


def design_deck(law: str, family, inputs, setup: DeckSetup, *, speed: float | None = None,
                speeds: Sequence[float] | None = None,
                pairs: Mapping[str, Sequence[int]] | None = None,
                lqg_order: int = DECK_LQG_ORDER) -> ControllerDesign:
    """A control law on a deck's family with the default weights (module docstring).

    Parameters
    ----------
    law : {"lqg", "sof", "sofff", "ilaf"}
    family, inputs :
        :func:`deck_family`.
    setup : DeckSetup
    speed : float
        Design speed of LQG, ILAF and a single-speed SOF (model units).
    speeds : sequence of float, optional
        SOF laws: design on these speeds together (equal weights).
    pairs : mapping surface -> grids
        ILAF: the sensors co-located with each surface (every surface needs one).
    lqg_order : int
        LQG: states of the reduced design plant (all when the plant has fewer).

    Raises
    ------
    ModelError
        Unknown law, a missing speed, ``speeds`` for LQG / ILAF, bad pairs.
    """
    key = str(law).lower()
    if key in ("lqg", "ilaf") and speeds is not None:
        raise ModelError(f"{key.upper()} is designed at one speed (--speed); a speed list is "
                         "for the SOF laws", card=_CARD, field="speeds")
    if speeds is None and speed is None:
        raise ModelError(f"{key.upper()}: give the design speed (--speed)", card=_CARD,
                         field="speed")
    if key == "ilaf":
        pr = check_pairs(setup, pairs)
        miss = [s for s in setup.surfaces if s not in pr]
        if miss:
            raise ModelError(f"ILAF: surfaces {', '.join(miss)} have no paired sensor "
                             "(--pair SURFACE:GRID)", card=_CARD, field="pairs")
        chain = deck_chain(key, setup, pr)
        checks = tuple(deck_colocation(inputs, s, gs) for s, gs in pr.items())
        return ilaf_design(family, chain, float(speed),
                           {command_name(s): [sensor_name(g) for g in gs]
                            for s, gs in pr.items()},
                           checks=checks, name=f"ilaf{float(speed):g}")
    if pairs:
        raise ModelError(f"--pair is for ILAF, not {key.upper()}", card=_CARD, field="pairs")
    chain = deck_chain(key, setup)
    n_c, n_y = len(chain.controls), len(chain.measurements)
    units = "g" if setup.units == "g" else "model units / s^2"
    if key == "lqg":
        order = int(lqg_order)
        if order < 1:
            raise ModelError(f"LQG order must be >= 1, got {lqg_order}", card=_CARD,
                             field="order")
        n_plant = chain.design_plant(family.at(float(speed)).sys).nstates
        reduce_to = order if order < n_plant else None
        w = {"Q": f"C'C (measured accelerations, {units}^2)", "R": f"{DECK_LQG_R:g} I (rad^2)",
             "G": "B (process noise on the commands)", "QN": f"{DECK_LQG_QN:g} I (rad^2 s)",
             "RN": f"{DECK_LQG_RN:g} I ({units}^2 s)",
             "order": f"balanced truncation to {order} states" if reduce_to else
                      f"no reduction (design plant of {n_plant} states)"}
        return lqg_design(family, chain, float(speed),
                          lambda s: np.asarray(s.C).T @ np.asarray(s.C), DECK_LQG_R * np.eye(n_c),
                          DECK_LQG_QN * np.eye(n_c), DECK_LQG_RN * np.eye(n_y), reduce_to=reduce_to,
                          weights=w, name=f"lqg{float(speed):g}")
    v = [float(speed)] if speeds is None else [float(x) for x in speeds]
    modes = inputs.modes
    nh = np.asarray(modes.Mhh).shape[0]
    w = {"Q": "q' Khh q + q_dot' Mhh q_dot over the elastic modes (modal energy)",
         "R": f"{DECK_SOF_R:g} I", "X0": f"I on the modal velocities + {DECK_SOF_X0_FLOOR:g} I",
         "pattern": "full gain (every surface from every measurement)",
         "speed_weights": "equal"}
    return sof_design(family, chain, v, lambda p: modal_energy_weight(p, modes, _elastic_band(modes)),
                      DECK_SOF_R * np.eye(n_c), lambda p: modal_impulse_covariance(p, nh, DECK_SOF_X0_FLOOR),
                      weights=w, name=key + ("" if speeds is None else "_multi"))
