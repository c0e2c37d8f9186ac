r"""Pairing of the X-DIA model's modes with the GVT modes of tables 3.4 / 3.3 (issue 17).

The reference document (``shared/spec/000_9bc9668ea5b11ab1.txt``) lists 17 deformable GVT modes
per pod configuration in 5-50 Hz (tables 3.3 / 3.4, roving impact test, PolyMAX) but gives no
mode shapes in numbers, so no cross-MAC with the test can be made here (the document's own
cross-MACs, figs. 3.10 / 4.8, are pictures).  What it does give is a *description* of GVT modes
1-9 and 12: its correlation tables pair them with modes of its stick model (table 3.6), of its
plate model (table 4.7) and of its updated plate model (table 4.11, which describes "the
numerical and GVT modal shapes" of each pair), and sec. 2.3.2 / 4.1.3 describe those modes.
:data:`GVT_DESCRIPTIONS` holds these descriptions with their sources (where two tables describe
a GVT mode differently, a model mode may pair with either description); GVT modes 10, 11 and
13-17 have none and are paired by frequency only.

Method (:func:`pair_gvt`)
-------------------------
1. Each model mode is described by where its kinetic energy lies (:func:`describe_modes`):
   the energy phi_i (M phi)_i of every g-set DOF, both taken in the basic frame, summed per
   component (the builder's grid id scheme, :func:`component_of_point`) and direction; the
   wing's out-of-plane part is called bending or torsion by the tip accelerometers (fig. 3.6:
   mean z of the leading and trailing edge against their difference, as
   ``tests/validation/test_xdia_modes.py`` does), symmetric or anti-symmetric by the sign of
   the right against the left tip.  A mode's *tags* are the groups holding at least
   :data:`TAG_SHARE` of its kinetic energy.
2. A model mode is *not pairable* with a deformable GVT mode when more than half of its strain
   energy lies in the suspension springs (a suspension mode: table 3.1 lists those apart) or in
   the control-surface hinge springs (a control-surface mode), or when less than
   :data:`MIN_OBSERVABILITY` of its kinetic energy is in the directions the roving test
   measured (sec. 3.1.1: z on the wings, pods and tailplane, y on the fin; the fuselage points
   were not acquired).
3. A GVT mode with a description may pair only with a model mode that shares one of its tags;
   a pair's frequencies may differ by at most ``window``.  Among the admissible one-to-one
   pairings the one with the most pairs and, for that number, the least sum of
   ``|ln(f_model / f_gvt)|`` is taken (the linear assignment problem, Kuhn-Munkres as in
   :func:`scipy.optimize.linear_sum_assignment`; Burkard, Dell'Amico & Martello, *Assignment
   Problems*, SIAM 2009, ch. 4).
4. The error of a pair is 100 (f_model - f_gvt) / f_gvt.  Issue 17 counts the GVT modes in
   10-50 Hz (modes 6-17, twelve) whose pair lies within 5 %.

The MAC of a pair is ``None``: the package ships no GVT shapes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from flutterlab.errors import ModelError
from flutterlab.examples.xdia.builder import CONFIGS, GVT_FILES, SENSORS, load_gvt, xdia_layout
from flutterlab.model import Model
from flutterlab.model.cards import Celas

__all__ = ["GVT_DESCRIPTIONS", "TAGS", "ModeDescription", "GvtPair", "GvtPairing",
           "component_of_point", "describe_modes", "pair_gvt", "format_gvt_pairing",
           "TAG_SHARE", "MIN_OBSERVABILITY"]

#: kinetic-energy share from which a component / motion group becomes a tag of a mode
TAG_SHARE = 0.15
#: least kinetic-energy share in the roving test's measured directions for a pairable mode
MIN_OBSERVABILITY = 0.05

#: the mode tags (kinetic-energy groups, basic directions 1-6 = x, y, z, rx, ry, rz)
TAGS = {
    "wing_bending": "wing out-of-plane bending (wing, aileron, pod: z, rx, ry; tip sensors "
                    "move together)",
    "wing_torsion": "wing torsion (the same DOFs; tip leading and trailing edge opposed)",
    "wing_inplane": "wing in-plane (wing, aileron, pod: x, y, rz)",
    "tailplane_bending": "tailplane out-of-plane (tailplane, elevators: z, rx, ry)",
    "fin_bending": "fin lateral bending (fin, rudder: y, rx; tailplane: y)",
    "tail_fore_aft": "T-tail fore-aft / yaw: fin torsion or chordwise bending, tailplane "
                     "in-plane (fin, rudder: x, z, ry, rz; tailplane, elevators: x, rz)",
    "fuselage": "fuselage (every direction)",
}

#: GVT modes with a description in the document (configuration 2, mass backward, table 3.4):
#: mode -> (description, tags, source).  ``wing_*:S`` / ``:A`` require that symmetry.
GVT_DESCRIPTIONS: dict[int, tuple[str, tuple[str, ...], str]] = {
    1: ("first wing bending, symmetric", ("wing_bending:S",),
        "table 3.6 (stick mode 1 = table 2.2 mode 5, sec. 2.3.2), table 4.7 (plate mode "
        "5, sec. 4.1.3) and table 4.11 (1-1)"),
    2: ("wing torsion, anti-symmetric", ("wing_torsion:A",),
        "tables 3.6 / 4.7 (stick / plate mode 6: first anti-symmetric torsion, sec. 2.3.2, "
        "4.1.3)"),
    3: ("wing torsion, symmetric", ("wing_torsion:S",),
        "tables 3.6 / 4.7 (stick / plate mode 7: symmetric torsion, sec. 2.3.2, 4.1.3)"),
    4: ("tail bending", ("tailplane_bending", "fin_bending"),
        "table 3.6 (stick mode 10, 8.94 Hz); sec. 4.1.3 describes the plate's modes 8 / 10 "
        "as fin bending / tailplane bending (the stick's are not described)"),
    5: ("fin torsion; tail + pod twist", ("tail_fore_aft",),
        "table 4.7 (plate mode 9: 'tail vertical plane torsional mode', sec. 4.1.3); table "
        "3.6 (stick mode 9); table 4.11 (5-5: 'tail movement plus pod twist')"),
    6: ("tailplane bending + wing in-plane/twist",
        ("tailplane_bending", "wing_inplane", "wing_torsion:S"),
        "table 4.7 (plate mode 11, sec. 4.1.3); table 4.11 (6-7: 'symmetrical tail bending "
        "plus wing twist with a prevalence of pod movement')"),
    7: ("bending of wing, tailplane and fuselage",
        ("wing_bending", "tailplane_bending", "fuselage"),
        "table 4.7 (plate mode 12, sec. 4.1.3); table 3.6 (stick mode 13); table 4.11 (7-8: "
        "'bending of wing and horizontal tail')"),
    8: ("tailplane bending + wing tip", ("tailplane_bending", "wing_bending"),
        "table 4.7 (plate mode 15, sec. 4.1.3); table 3.6 (stick mode 14); table 4.11 (8-11: "
        "'bending of wing (light) and horizontal tail')"),
    9: ("wing, tailplane in-plane; A bending",
        ("wing_inplane", "tail_fore_aft", "wing_bending:A"),
        "table 4.7 (plate mode 13, sec. 4.1.3: in-plane); table 4.11 (9-9, the updated plate "
        "model: 'anti-symmetric bending of wing and horizontal tail'; sec. 4.1.2: the z-only "
        "sensors see in-plane and out-of-plane bending alike)"),
    12: ("wing torsion + some tailplane", ("wing_torsion",),
         "table 4.11 (12-14, the updated plate model's mode 14 at 20.65 Hz: 'torsional wing "
         "with slight contribution from horizontal tail')"),
}

_LABELS = {"wing_bending": "wing bending", "wing_torsion": "wing torsion",
           "wing_inplane": "wing in-plane", "tailplane_bending": "tailplane bending",
           "fin_bending": "fin bending", "tail_fore_aft": "T-tail fore-aft/yaw",
           "fuselage": "fuselage"}
_MEASURED = ("wing_bending", "wing_torsion", "tailplane_bending", "fin_bending")


def component_of_point(pid: int) -> str:
    """The X-DIA component of a grid or scalar point, by the builder's id scheme
    (:mod:`flutterlab.examples.xdia.builder`, "Identification numbers"): ``"fuselage"``,
    ``"wing"`` (spar, spline and sensor grids, shell spar), ``"pod"``, ``"aileron"``,
    ``"fin"``, ``"rudder"``, ``"tailplane"``, ``"elevator"``, ``"hinge"`` (SPOINTs) or
    ``"other"``."""
    p = int(pid)
    sensors = {int(g) for side in SENSORS.values() for v in side.values()
               for g in (v if isinstance(v, tuple) else (v,))}
    if p in sensors or 3000 <= p < 5000:
        return "wing"
    if p == 99 or 100 <= p < 200:
        return "fuselage"
    if 9001 <= p <= 9005:
        return "hinge"
    if 700 <= p < 780:
        return "fin"
    if 780 <= p < 800:
        return "rudder"
    b = p - 1000 if 1000 <= p < 2000 else p
    for lo, hi, name in ((300, 392, "wing"), (500, 520, "pod"), (600, 620, "aileron"),
                         (800, 880, "tailplane"), (880, 900, "elevator")):
        if lo <= b < hi:
            return name
    return "other"


#: ((components, basic directions 1-6), ...) of every kinetic-energy group
_WING, _TP, _FIN = ("wing", "aileron", "pod"), ("tailplane", "elevator"), ("fin", "rudder")
_GROUPS = {
    "wing_out": ((_WING, (3, 4, 5)),),
    "wing_inplane": ((_WING, (1, 2, 6)),),
    "tailplane_bending": ((_TP, (3, 4, 5)),),
    "fin_bending": ((_FIN, (2, 4)), (_TP, (2,))),
    "tail_fore_aft": ((_FIN, (1, 3, 5, 6)), (_TP, (1, 6))),
    "fuselage": ((("fuselage",), (1, 2, 3, 4, 5, 6)),),
}


@dataclass(frozen=True)
class ModeDescription:
    """Where a model mode's energy lies.

    ``shares``: kinetic-energy share per group (keys of :data:`TAGS`); ``tags``: the groups
    with at least :data:`TAG_SHARE`, the wing's with their symmetry appended (``:S`` / ``:A``);
    ``observability``: kinetic-energy share in the roving test's measured directions;
    ``suspension_energy`` / ``hinge_energy``: strain-energy shares of the suspension and
    control-surface hinge springs; ``pairable``: may pair with a deformable GVT mode
    (``reason`` says why not)."""

    mode: int
    freq_hz: float
    shares: dict
    tags: tuple[str, ...]
    text: str
    observability: float
    suspension_energy: float
    hinge_energy: float
    pairable: bool
    reason: str = ""

    def to_dict(self) -> dict:
        return {"mode": self.mode, "freq_hz": self.freq_hz, "shares": dict(self.shares),
                "tags": list(self.tags), "text": self.text, "observability": self.observability,
                "suspension_energy": self.suspension_energy,
                "hinge_energy": self.hinge_energy, "pairable": self.pairable,
                "reason": self.reason}


@dataclass(frozen=True)
class GvtPair:
    """A GVT mode and the model mode paired with it; ``error_pct`` = 100 (f_model - f_gvt) /
    f_gvt; ``basis`` ``"frequency and description"`` or ``"frequency only"`` (no description
    of that GVT mode in the document); ``mac`` None (no GVT shapes)."""

    gvt_mode: int
    gvt_freq_hz: float
    model_mode: int
    model_freq_hz: float
    error_pct: float
    basis: str
    gvt_description: str
    model_description: str
    mac: float | None = None

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("gvt_mode", "gvt_freq_hz", "model_mode",
                                              "model_freq_hz", "error_pct", "basis",
                                              "gvt_description", "model_description", "mac")}


@dataclass(frozen=True)
class GvtPairing:
    """Result of :func:`pair_gvt`.

    ``pairs`` in GVT order; ``unmatched_gvt``: GVT modes without a pair; ``unpaired_model``:
    pairable model modes left over; ``excluded_model``: ``(mode, reason)`` of the modes that
    may not pair; ``band_hz``, ``tolerance_pct``: the issue-17 count's band and tolerance;
    ``n_band`` GVT modes lie in the band, ``n_band_within`` of them are paired within the
    tolerance."""

    config: str
    table: str
    pairs: tuple[GvtPair, ...]
    unmatched_gvt: tuple[int, ...]
    unpaired_model: tuple[int, ...]
    excluded_model: tuple[tuple[int, str], ...]
    modes: tuple[ModeDescription, ...]
    window: float
    band_hz: tuple[float, float]
    tolerance_pct: float
    n_band: int
    n_band_within: int

    def pair_of(self, gvt_mode: int) -> GvtPair | None:
        """The pair of a GVT mode (1-based), or None."""
        return next((p for p in self.pairs if p.gvt_mode == gvt_mode), None)

    def to_dict(self) -> dict:
        return {"config": self.config, "table": self.table,
                "pairs": [p.to_dict() for p in self.pairs],
                "unmatched_gvt": list(self.unmatched_gvt),
                "unpaired_model": list(self.unpaired_model),
                "excluded_model": [list(e) for e in self.excluded_model],
                "modes": [m.to_dict() for m in self.modes], "window": self.window,
                "band_hz": list(self.band_hz), "tolerance_pct": self.tolerance_pct,
                "n_band": self.n_band, "n_band_within": self.n_band_within,
                "mac": "none: the package ships no GVT mode shapes"}


def _to_basic(modes) -> sp.csr_matrix:
    """Sparse rotation of g-set vectors (each grid's CD frame) to the basic frame."""
    n = modes.dof_point.size
    pos = np.searchsorted(modes.dof_point, modes.grid_ids)
    rows, cols, vals = [np.arange(n)], [np.arange(n)], [np.ones(n)]
    keep = np.ones(n, bool)
    for off in (0, 3):
        d = pos[:, None] + off + np.arange(3)                 # (ng, 3) dofs of the block
        keep[d.ravel()] = False
        rows.append(np.repeat(d, 3, axis=1).ravel())          # row i of block <- col j
        cols.append(np.tile(d, (1, 3)).ravel())
        vals.append(modes.grid_T.reshape(-1, 9))
    rows[0], cols[0], vals[0] = rows[0][keep], cols[0][keep], vals[0][keep]
    vals = [np.asarray(v, float).ravel() for v in vals]
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(n, n))


def _spring_energy(model: Model, modes, which: str) -> np.ndarray:
    """Strain energy phi^T K phi of the suspension (``"suspension"``) or hinge (``"hinge"``)
    CELAS springs per mode (springs act in the CD frame of their points, as the g-set)."""
    lay = xdia_layout()
    ends = {int(lay["suspension_grid"])} if which == "suspension" else \
        {int(s) for s in lay["hinge_spoints"].values()}
    index = {(int(p), int(c)): i for i, (p, c) in enumerate(zip(modes.dof_point,
                                                                modes.dof_comp, strict=True))}
    e = np.zeros(modes.n)
    for el in model.elements.values():
        if not isinstance(el, Celas) or el.g1 not in ends or el.k is None:
            continue
        u = modes.phi_g[index[(int(el.g1), int(el.c1))]]
        if el.g2 is not None:
            u = u - modes.phi_g[index[(int(el.g2), int(el.c2))]]
        e += float(el.k) * u**2
    return e


def describe_modes(model: Model, modes) -> tuple[ModeDescription, ...]:
    """Describe every mode of ``modes`` (a :class:`flutterlab.fem.Modes` of the X-DIA
    ``model``) by its kinetic and strain energy (see the module docstring, step 1-2).

    Raises
    ------
    ModelError
        ``modes`` do not belong to ``model`` (other g-set), or the tip sensors are missing.
    """
    from flutterlab.fem import assemble

    gm = assemble(model)
    if gm.Mgg.shape[0] != modes.phi_g.shape[0] or \
            not np.array_equal(gm.dofmap.dof_point, modes.dof_point):
        raise ModelError(f"the modes have {modes.phi_g.shape[0]} g-set DOFs, the model "
                         f"{gm.Mgg.shape[0]}: not the model's modes", field="modes")
    R = _to_basic(modes)
    phi = R @ modes.phi_g
    ke = phi * np.asarray(R @ (gm.Mgg @ (R.T @ phi)))
    ke_tot = ke.sum(axis=0)
    comp = np.array([component_of_point(p) for p in modes.dof_point])
    share = {}
    for name, parts in _GROUPS.items():
        sel = np.zeros(comp.size, bool)
        for comps, dirs in parts:
            sel |= np.isin(comp, comps) & np.isin(modes.dof_comp, dirs)
        share[name] = ke[sel].sum(axis=0) / ke_tot
    sb = modes.shapes_basic()
    row = {int(g): i for i, g in enumerate(modes.grid_ids)}
    try:
        le = [sb[row[SENSORS[s]["leading_edge_tip"]], 2] for s in ("right", "left")]
        te = [sb[row[SENSORS[s]["trailing_edge_tip"]], 2] for s in ("right", "left")]
    except KeyError as exc:
        raise ModelError(f"tip accelerometer grid {exc} is not in the model (fig. 3.6)",
                         field="modes") from None
    fore = [sb[row[SENSORS[s]["leading_edge_tip"]], 0] for s in ("right", "left")]
    bend = [0.5 * (a + b) for a, b in zip(le, te, strict=True)]
    twist = [a - b for a, b in zip(le, te, strict=True)]
    lam = np.where(np.abs(modes.eigenvalues) > 0, np.abs(modes.eigenvalues), 1.0)
    e_susp = _spring_energy(model, modes, "suspension") / lam
    e_hinge = _spring_energy(model, modes, "hinge") / lam
    out = []
    for j in range(modes.n):
        bending = abs(bend[0][j]) >= abs(twist[0][j])
        pick = bend if bending else twist
        sym = "S" if pick[0][j] * pick[1][j] > 0 else "A"
        # in-plane: the tips' fore-aft motion in basic x, the same sign when symmetric
        sym_in = "S" if fore[0][j] * fore[1][j] > 0 else "A"
        sh = {"wing_bending": float(share["wing_out"][j]) if bending else 0.0,
              "wing_torsion": 0.0 if bending else float(share["wing_out"][j])}
        sh.update({k: float(share[k][j]) for k in _GROUPS if k != "wing_out"})
        symmetry = {"wing_bending": sym, "wing_torsion": sym, "wing_inplane": sym_in}
        with_sym = symmetry.get
        tags = []
        for k, v in sorted(sh.items(), key=lambda t: -t[1]):
            if v >= TAG_SHARE or not tags:
                tags += [k, f"{k}:{with_sym(k)}"] if k in symmetry else [k]
        words = [f"{_LABELS[k]}{' ' + with_sym(k) if k in symmetry else ''} {100 * v:.0f} %"
                 for k, v in sorted(sh.items(), key=lambda t: -t[1]) if v >= TAG_SHARE]
        obs = float(sum(sh[k] for k in _MEASURED))
        reason = ""
        if e_susp[j] > 0.5:
            reason = f"suspension mode ({100 * e_susp[j]:.0f} % of the strain energy in the " \
                     "suspension springs)"
        elif e_hinge[j] > 0.5:
            reason = f"control-surface mode ({100 * e_hinge[j]:.0f} % of the strain energy " \
                     "in the hinge springs)"
        elif obs < MIN_OBSERVABILITY:
            reason = f"not seen by the roving test ({100 * obs:.1f} % of the kinetic energy " \
                     "in the measured directions)"
        text = " + ".join(words) if words else "other"
        if reason:
            text = reason.split(" (")[0] + "; " + text
        out.append(ModeDescription(j + 1, float(modes.freq_hz[j]), sh, tuple(tags), text, obs,
                                   float(e_susp[j]), float(e_hinge[j]), not reason, reason))
    return tuple(out)


def pair_gvt(model: Model, modes, config: str = "backward", *, window: float = 0.25,
             band_hz: tuple[float, float] = (10.0, 50.0), tolerance_pct: float = 5.0,
             descriptions: dict | None = None) -> GvtPairing:
    """Pair the modes of the X-DIA ``model`` with the GVT modes of the pod configuration
    ``config`` (table 3.4 backward, table 3.3 forward) by frequency and description.

    Parameters
    ----------
    model : Model
        The X-DIA model (:func:`~flutterlab.examples.xdia.build_xdia` or an updated one).
    modes : flutterlab.fem.Modes
        Its normal modes (all computed ones are candidates; suspension, control-surface and
        unobserved modes are excluded, see the module docstring).
    config : {"backward", "forward"}
    window : float
        Largest relative frequency difference of a pair.
    band_hz, tolerance_pct : the issue-17 count: GVT modes in the band paired within the
        tolerance.
    descriptions : dict, optional
        GVT mode -> (description, tags, source); default :data:`GVT_DESCRIPTIONS` for the
        backward configuration (the document's correlation tables 3.6 / 4.7 are of it) and
        none for the forward one (frequency only).

    Returns
    -------
    GvtPairing
    """
    from scipy.optimize import linear_sum_assignment

    if config not in CONFIGS:
        raise ModelError(f"config must be one of {', '.join(CONFIGS)}, got {config!r}",
                         field="config")
    if not (isinstance(window, int | float) and 0 < window < 1):
        raise ModelError(f"window must lie in (0, 1), got {window!r}", field="window")
    if descriptions is None:
        descriptions = GVT_DESCRIPTIONS if config == "backward" else {}
    f_gvt = load_gvt(config)["freq_hz"]
    desc = describe_modes(model, modes)
    # an unobserved mode may still pair with a described GVT mode that names its motion (the
    # document's GVT modes 6 and 9 hold wing in-plane motion the z sensors saw only through
    # its coupling, sec. 4.1.2)
    unseen = {d.mode for d in desc if not d.pairable and d.reason.startswith("not seen")}
    cand = [d for d in desc if (d.pairable or d.mode in unseen) and d.freq_hz > 0]
    big = 1e3
    cost = np.full((f_gvt.size, max(len(cand), 1)), big)
    for i, fg in enumerate(f_gvt):
        need = descriptions.get(i + 1)
        for j, d in enumerate(cand):
            if abs(d.freq_hz - fg) > window * fg:
                continue
            if need is not None and not set(need[1]) & set(d.tags):
                continue
            if need is None and d.mode in unseen:
                continue
            cost[i, j] = abs(np.log(d.freq_hz / fg))
    pairs = []
    used = set()
    if cand:
        r, c = linear_sum_assignment(cost)
        for i, j in zip(r, c, strict=True):
            if cost[i, j] >= big:
                continue
            d = cand[j]
            used.add(d.mode)
            need = descriptions.get(i + 1)
            pairs.append(GvtPair(
                int(i + 1), float(f_gvt[i]), d.mode, d.freq_hz,
                float(100.0 * (d.freq_hz - f_gvt[i]) / f_gvt[i]),
                "frequency only" if need is None else "frequency and description",
                "no description in the document" if need is None else need[0], d.text))
    pairs.sort(key=lambda p: p.gvt_mode)
    paired = {p.gvt_mode for p in pairs}
    lo, hi = band_hz
    band = [i + 1 for i, f in enumerate(f_gvt) if lo <= f <= hi]
    within = [p for p in pairs if p.gvt_mode in band and abs(p.error_pct) <= tolerance_pct]
    return GvtPairing(
        config, "table 3.4" if config == "backward" else "table 3.3", tuple(pairs),
        tuple(i + 1 for i in range(f_gvt.size) if i + 1 not in paired),
        tuple(d.mode for d in cand if d.mode not in used and d.pairable),
        tuple((d.mode, d.reason) for d in desc if not d.pairable and d.mode not in used),
        tuple(desc), float(window),
        (float(lo), float(hi)), float(tolerance_pct), len(band), len(within))


def format_gvt_pairing(p: GvtPairing, status: Mapping[int, str] | None = None) -> str:
    """The pairing as a text table (``flutterlab xdia``'s COMPARISON output).  ``status``: GVT
    mode -> ``"calibrated"`` for the GVT frequencies the model was fitted or tuned to (the
    caller knows which); with it, a status column marks every other pair a ``"prediction"``."""
    st = None if status is None else dict(status)
    scol = "" if st is None else f" {'status':10s}"
    lines = [f"GVT PAIRING ({p.table}, {GVT_FILES[p.config]}): model modes paired one-to-one "
             f"with the GVT modes by frequency (within {100 * p.window:.0f} %) and, for GVT "
             "modes it describes (1-9, 12), the document's description (tables 3.6 / 4.7 / 4.11, "
             "sec. 4.1.3); MAC: none "
             "(no GVT shapes shipped)",
             f"{'GVT':>3s} {'f GVT':>7s} {'model':>5s} {'f model':>8s} {'err %':>7s}{scol}  "
             f"{'GVT mode (document)':40s} model mode (kinetic energy)"]
    f_gvt = load_gvt(p.config)["freq_hz"]
    for g in range(1, f_gvt.size + 1):
        q = p.pair_of(g)
        if q is not None:
            sv = "" if st is None else f" {st.get(g, 'prediction'):10s}"
            lines.append(f"{q.gvt_mode:3d} {q.gvt_freq_hz:7.2f} {q.model_mode:5d} "
                         f"{q.model_freq_hz:8.3f} {q.error_pct:+7.2f}{sv}  "
                         f"{q.gvt_description:40s} {q.model_description}")
            continue
        d = GVT_DESCRIPTIONS.get(g, ("no description in the document",))[0] \
            if p.config == "backward" else "no description in the document"
        sv = "" if st is None else f" {'-':10s}"
        lines.append(f"{g:3d} {f_gvt[g - 1]:7.2f} {'-':>5s} {'-':>8s} {'-':>7s}{sv}  {d:40s} "
                     "no admissible model mode")
    by_mode = {m.mode: m for m in p.modes}
    if p.unpaired_model:
        lines.append("model modes left unpaired: " + "; ".join(
            f"{m} ({by_mode[m].freq_hz:.2f} Hz: {by_mode[m].text})" for m in p.unpaired_model))
    if p.excluded_model:
        lines.append("model modes that may not pair: " + "; ".join(
            f"{m} ({by_mode[m].freq_hz:.2f} Hz, {r})" for m, r in p.excluded_model))
    lo, hi = p.band_hz
    lines.append(f"{p.n_band_within} of the {p.n_band} GVT modes in {lo:g}-{hi:g} Hz paired "
                 f"within {p.tolerance_pct:g} % (issue 17 asks for at least 8 of 12)")
    return "\n".join(lines)
