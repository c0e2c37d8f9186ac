"""Design variables mapped onto model properties (the SOL 200 DESVAR / DVxREL1 / DLINK model),
and the mass-preserving density law of the reference document (eq. 4.5).

Semantics follow the MSC Nastran Design Sensitivity and Optimization User's Guide (DSO guide):

- a :class:`DesignVariable` is a DESVAR: a value ``x`` with bounds ``XLB <= x <= XUB`` and an
  initial value ``XINIT`` (default: the current value of its first target);
- a :class:`Relation` is a DVPREL1 / DVMREL1 / DVCREL1: a property, material or connectivity
  field ``p = C0 + sum_i COEF_i x_i``.  A variable's ``targets`` are the shorthand ``p = x``
  (one relation per target with COEF 1, C0 0);
- a :class:`Link` is a DLINK: a dependent variable ``x_d = C0 + CMULT sum_i C_i x_i`` of
  independent ones.  A dependent variable is not free; flutterlab still enforces its bounds
  (as linear inequality constraints of the optimizer), so that a design never leaves the range
  the user allowed;
- a :class:`DensityLaw` is the DVMREL2 + DEQATN construction of the thesis (sec. 4.3.2, eq. 4.5):
  when shell thicknesses of a material change, the material density is rescaled so that the
  mass of that material stays constant.

Young's modulus of a MAT1 is designed with Poisson's ratio held: G is scaled with E
(``G = G0 E / E0``, i.e. the QRG MAT1 completion ``G = E / (2 (1 + nu))`` for a card given by
E and NU).  All the maps above are affine in the free variables except the density law, which
is rational in the thicknesses; :mod:`flutterlab.update.sensitivity` uses that to decide where
the matrix derivatives are exact.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from flutterlab.errors import ModelError
from flutterlab.model import Model
from flutterlab.model.cards import Celas, Cmass, Conm2, Mat1, Pbar, Pelas, Pmass, Prod, Pshell

# --------------------------------------------------------------------------- designable fields


@dataclass(frozen=True)
class _FieldSpec:
    attr: str           # dataclass attribute in flutterlab.model.cards
    bdf_attr: str       # pyNastran attribute (for writing an updated deck)
    matrix: str         # "K", "M" or "KM": which matrices the field enters
    linear: bool        # the matrices it enters are affine in the field value
    positive: bool      # the value must stay > 0


_F = _FieldSpec
#: (card, field) -> spec.  Field names as the QRG prints them; aliases in ``_ALIASES``.
FIELDS: dict[str, dict[str, _FieldSpec]] = {
    "MAT1": {"E": _F("E", "e", "K", True, True), "RHO": _F("rho", "rho", "M", True, False)},
    "PSHELL": {"T": _F("t", "t", "KM", False, True), "NSM": _F("nsm", "nsm", "M", True, False),
               "TS/T": _F("ts_ratio", "tst", "K", False, True),
               "12I/T**3": _F("bend_ratio", "twelveIt3", "K", False, True)},
    "PBAR": {"A": _F("A", "A", "KM", True, True), "I1": _F("I1", "i1", "KM", True, True),
             "I2": _F("I2", "i2", "KM", True, True), "J": _F("J", "j", "K", True, True),
             "NSM": _F("nsm", "nsm", "M", True, False)},
    "PROD": {"A": _F("A", "A", "KM", True, True), "J": _F("J", "j", "K", True, True),
             "NSM": _F("nsm", "nsm", "M", True, False)},
    "PELAS": {"K": _F("k", "k", "K", True, False)},
    "CELAS2": {"K": _F("k", "k", "K", True, False)},
    "CONM2": {"M": _F("mass", "mass", "M", True, False)},
    "CMASS2": {"M": _F("mass", "mass", "M", True, False)},
    "PMASS": {"M": _F("mass", "mass", "M", True, False)},
}
_ALIASES = {"MASS": "M", "TST": "TS/T", "TS_RATIO": "TS/T", "12I/T3": "12I/T**3",
            "BEND_RATIO": "12I/T**3", "K1": "K", "KSPRING": "K"}
_CARD_ALIASES = {"CELAS": "CELAS2", "CMASS": "CMASS2"}
_CLASSES = {"MAT1": Mat1, "PSHELL": Pshell, "PBAR": Pbar, "PROD": Prod, "PELAS": Pelas,
            "PMASS": Pmass, "CELAS2": Celas, "CONM2": Conm2, "CMASS2": Cmass}
_TABLE = {"MAT1": "materials", "PSHELL": "properties", "PBAR": "properties",
          "PROD": "properties", "PELAS": "properties", "PMASS": "properties",
          "CELAS2": "elements", "CONM2": "masses", "CMASS2": "masses"}


@dataclass(frozen=True)
class Target:
    """One designable field of one card: ``Target("PSHELL", 11, "T")``.

    ``card`` is the bulk-data card (MAT1, PSHELL, PBAR, PROD, PELAS, CELAS2, CONM2, CMASS2,
    PMASS), ``id`` its MID / PID / EID and ``field`` the QRG field name (E, RHO; T, NSM, TS/T,
    12I/T**3; A, I1, I2, J, NSM; K; M).  Names are normalized to upper case and aliases
    (``MASS`` -> ``M``, ``CELAS`` -> ``CELAS2``, ``TST`` -> ``TS/T``) resolved.
    """

    card: str
    id: int
    field: str

    def __post_init__(self):
        card = str(self.card).strip().upper()
        card = _CARD_ALIASES.get(card, card)
        fld = str(self.field).strip().upper()
        fld = _ALIASES.get(fld, fld)
        object.__setattr__(self, "card", card)
        object.__setattr__(self, "field", fld)
        object.__setattr__(self, "id", int(self.id))

    @property
    def label(self) -> str:
        return f"{self.card} {self.id} {self.field}"

    @property
    def spec(self) -> _FieldSpec:
        return FIELDS[self.card][self.field]


@dataclass(frozen=True)
class DesignVariable:
    """DESVAR: a design variable with bounds, optionally driving ``targets`` directly (p = x).

    Parameters
    ----------
    name : str
        Label (DESVAR LABEL), unique in a design space.
    lower, upper : float
        Bounds XLB <= x <= XUB.
    init : float, optional
        XINIT; default the current model value of the first target (an error when the variable
        has no target of its own, e.g. when it only appears in relations or links).
    targets : tuple of Target
        Fields set equal to this variable (each a DVPREL1 with COEF 1).
    """

    name: str
    lower: float
    upper: float
    init: float | None = None
    targets: tuple[Target, ...] = ()


@dataclass(frozen=True)
class Relation:
    """DVPREL1 / DVMREL1 / DVCREL1: ``target = c0 + sum(coef * x[name] for name, coef in terms)``."""

    target: Target
    terms: tuple[tuple[str, float], ...]
    c0: float = 0.0


@dataclass(frozen=True)
class Link:
    """DLINK: ``x[dependent] = c0 + cmult * sum(c * x[name] for name, c in terms)``.

    The independent variables must themselves be free (DSO guide: a dependent variable may
    not be the independent variable of another DLINK).
    """

    dependent: str
    terms: tuple[tuple[str, float], ...]
    c0: float = 0.0
    cmult: float = 1.0


@dataclass(frozen=True)
class DensityLaw:
    """Mass-preserving density law for MAT1 ``material`` (thesis sec. 4.3.2, eq. 4.5).

    The density of the material becomes a dependent variable of the designed thicknesses of the
    PSHELLs whose mass comes from it.  With ``V(t)`` the volume of every element made of the
    material (shells, bars, rods, solids; undesigned ones count at their fixed size):

    - ``form="exact"`` (default): ``rho = rho_nom V(t_nom) / V(t)``, which keeps the material
      mass ``rho V`` equal to its nominal value exactly;
    - ``form="eq4.5"``: the thesis' DEQATN, ``rho = sum_i c_i / t_i`` with
      ``c_i = (V_nom,i / V_tot) t_nom,i rho_nom`` (undesigned elements enter as a constant part).
      It equals the exact law to first order in the thickness changes only: the mass drifts by
      a second-order amount (by the Cauchy-Schwarz inequality it never decreases).
    """

    material: int
    form: Literal["exact", "eq4.5"] = "exact"


# --------------------------------------------------------------------------- values


def target_value(model: Model, t: Target) -> float:
    """Current value of ``t`` in ``model`` (raises ModelError for a missing card or bad field)."""
    card = _card(model, t, what="target")
    val = getattr(card, t.spec.attr)
    if val is None:
        raise ModelError(f"field {t.field} is blank and cannot be designed", card=t.card,
                         id=t.id, field=t.field)
    return float(val)


def _card(model: Model, t: Target, *, what: str = "design variable", name: str = ""):
    who = f"{what} {name!r}" if name else what
    if t.card not in FIELDS:
        raise ModelError(f"{who}: card type {t.card} cannot be designed (designable: "
                         f"{', '.join(sorted(FIELDS))})", card=t.card, id=t.id, field=t.field)
    if t.field not in FIELDS[t.card]:
        raise ModelError(f"{who}: field {t.field} of {t.card} cannot be designed (designable: "
                         f"{', '.join(FIELDS[t.card])})", card=t.card, id=t.id, field=t.field)
    table = getattr(model, _TABLE[t.card])
    card = table.get(t.id)
    kind = "material" if t.card == "MAT1" else ("element" if _TABLE[t.card] != "properties"
                                                 else "property")
    if card is None:
        raise ModelError(f"{who} references {t.card} {t.id}, which is not in the model "
                         f"(no {kind} {t.id})", card=t.card, id=t.id, field=t.field)
    cls = _CLASSES[t.card]
    if not isinstance(card, cls) or (t.card in ("CELAS2", "CMASS2") and card.card[:5] !=
                                     t.card[:5]):
        got = getattr(card, "card", type(card).__name__.upper())
        raise ModelError(f"{who} references {t.card} {t.id}, but {kind} {t.id} is a {got}",
                         card=t.card, id=t.id, field=t.field)
    if t.card in ("CELAS2", "CMASS2") and card.pid is not None:
        pcard = "PELAS" if t.card == "CELAS2" else "PMASS"
        raise ModelError(f"{who}: {card.card} {t.id} takes its value from {pcard} {card.pid}; "
                         f"design {pcard} {card.pid} instead", card=t.card, id=t.id,
                         field=t.field)
    return card


# --------------------------------------------------------------------------- the design space


@dataclass
class _BoundLaw:
    law: DensityLaw
    rho_nom: float
    pids: np.ndarray          # designed PSHELL ids whose mass material is the law's material
    t_nom: np.ndarray         # their nominal thickness
    slope: np.ndarray         # dV/dt of each designed PSHELL's elements
    v_nom_parts: np.ndarray   # nominal volume of each designed PSHELL's elements
    v_fixed: float            # volume of every other element of the material

    @property
    def v_nom(self) -> float:
        return float(self.v_nom_parts.sum() + self.v_fixed)

    def density(self, t: np.ndarray) -> float:
        if self.law.form == "exact":
            v = self.v_nom + float(self.slope @ (t - self.t_nom))
            return self.rho_nom * self.v_nom / v
        frac = self.v_nom_parts / self.v_nom
        return self.rho_nom * (float(frac @ (self.t_nom / t)) + self.v_fixed / self.v_nom)


@dataclass(frozen=True)
class DesignValues:
    """Values of every design variable and every designed field at one design point."""

    names: tuple[str, ...]
    values: np.ndarray
    targets: tuple[Target, ...]
    target_values: np.ndarray
    law_targets: tuple[Target, ...] = ()


@dataclass(frozen=True)
class _FieldMap:
    """The designed fields as affine functions of all variable values: ``p = p0 + R v``
    (one row per relation, DVxREL1)."""

    relations: tuple[Relation, ...]
    R: np.ndarray
    p0: np.ndarray

    @property
    def targets(self) -> tuple[Target, ...]:
        return tuple(r.target for r in self.relations)


@dataclass(frozen=True)
class _VariableMap:
    """All variable values from the free ones: ``v = v0 + L x`` (DLINK)."""

    free: tuple[str, ...]
    dependent: tuple[str, ...]
    L: np.ndarray
    v0: np.ndarray


def _variable_names(variables: tuple[DesignVariable, ...]) -> tuple[str, ...]:
    """The DESVAR labels: at least one variable, each named once."""
    if not variables:
        raise ModelError("a design space needs at least one design variable", card="DESVAR")
    seen = set()
    for v in variables:
        if not isinstance(v.name, str) or not v.name:
            raise ModelError("a design variable needs a name", card="DESVAR", field="LABEL")
        if v.name in seen:
            raise ModelError(f"design variable {v.name!r} is defined twice", card="DESVAR",
                             field="LABEL")
        seen.add(v.name)
    return tuple(v.name for v in variables)


def _field_map(model: Model, variables: tuple[DesignVariable, ...],
               relations: Sequence[Relation], index: Mapping[str, int]) -> _FieldMap:
    """The relations (the explicit ones, then each variable's own targets as ``p = x``),
    checked: known variables, designable fields of cards in the model, no field driven twice."""
    rels = list(relations)
    for v in variables:
        rels += [Relation(t, ((v.name, 1.0),)) for t in v.targets]
    driven: dict[Target, str] = {}
    for r in rels:
        owner = r.terms[0][0] if r.terms else "?"
        if not r.terms:
            raise ModelError(f"relation on {r.target.label} has no design variable",
                             card=r.target.card, id=r.target.id, field=r.target.field)
        for n, _c in r.terms:
            if n not in index:
                raise ModelError(f"relation on {r.target.label} uses design variable {n!r}, "
                                 "which is not defined", card=r.target.card,
                                 id=r.target.id, field=r.target.field)
        _card(model, r.target, name=owner)
        if r.target in driven:
            raise ModelError(f"{r.target.label} is driven by design variables "
                             f"{driven[r.target]!r} and {owner!r}: combine them in one "
                             "Relation (DVPREL1 with several terms)", card=r.target.card,
                             id=r.target.id, field=r.target.field)
        driven[r.target] = owner
    R = np.zeros((len(rels), len(index)))
    p0 = np.zeros(len(rels))
    for k, r in enumerate(rels):
        p0[k] = r.c0
        for n, c in r.terms:
            R[k, index[n]] += c
    return _FieldMap(tuple(rels), R, p0)


def _dependent_links(links: tuple[Link, ...], index: Mapping[str, int]) -> dict[str, Link]:
    """The DLINKs by dependent variable: known variables, one link per dependent variable,
    independent variables that are free (links do not chain)."""
    dep: dict[str, Link] = {}
    for lk in links:
        if lk.dependent not in index:
            raise ModelError(f"DLINK dependent variable {lk.dependent!r} is not defined",
                             card="DLINK", field="DDVID")
        if lk.dependent in dep:
            raise ModelError(f"design variable {lk.dependent!r} is the dependent variable "
                             "of two links", card="DLINK", field="DDVID")
        if not lk.terms:
            raise ModelError(f"DLINK on {lk.dependent!r} has no independent variable",
                             card="DLINK", field="IDV1")
        dep[lk.dependent] = lk
    for lk in links:
        for n, _c in lk.terms:
            if n not in index:
                raise ModelError(f"DLINK on {lk.dependent!r} uses design variable {n!r}, "
                                 "which is not defined", card="DLINK", field="IDV")
            if n in dep:
                raise ModelError(f"DLINK on {lk.dependent!r} uses {n!r}, which is itself "
                                 "a dependent variable (links do not chain)",
                                 card="DLINK", field="IDV")
    return dep


def _variable_map(names: tuple[str, ...], index: Mapping[str, int],
                  dep: Mapping[str, Link]) -> _VariableMap:
    """``v = v0 + L x_free``: the identity on the free variables, the DLINKs on the others."""
    free = tuple(n for n in names if n not in dep)
    fidx = {n: i for i, n in enumerate(free)}
    L = np.zeros((len(names), len(free)))
    v0 = np.zeros(len(names))
    for n in free:
        L[index[n], fidx[n]] = 1.0
    for n, lk in dep.items():
        i = index[n]
        v0[i] = lk.c0
        for m, c in lk.terms:
            L[i, fidx[m]] += lk.cmult * c
    return _VariableMap(free, tuple(n for n in names if n in dep), L, v0)


def _bounds(variables: tuple[DesignVariable, ...]) -> tuple[np.ndarray, np.ndarray]:
    """``(XLB, XUB)`` of each variable, finite and non-empty."""
    lower = np.array([float(v.lower) for v in variables])
    upper = np.array([float(v.upper) for v in variables])
    for v, lo, hi in zip(variables, lower, upper, strict=True):
        if not (np.isfinite(lo) and np.isfinite(hi)) or lo >= hi:
            raise ModelError(f"design variable {v.name!r}: bounds [{lo:g}, {hi:g}] are empty "
                             "or not finite (need XLB < XUB)", card="DESVAR", field="XLB")
    return lower, upper


def _start_point(model: Model, variables: tuple[DesignVariable, ...],
                 index: Mapping[str, int], dep: Mapping[str, Link], vmap: _VariableMap,
                 lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The free variables' XINIT (default: the model value of the first target), checked: a
    dependent variable's XINIT agrees with its DLINK, every variable starts inside its bounds."""
    init = np.empty(len(variables))
    for i, v in enumerate(variables):
        if v.init is not None:
            init[i] = float(v.init)
        elif v.targets:
            init[i] = target_value(model, v.targets[0])
        elif v.name in dep:
            init[i] = np.nan  # from the link
        else:
            raise ModelError(f"design variable {v.name!r} has no target of its own: give "
                             "its initial value (XINIT)", card="DESVAR", field="XINIT")
    x0 = np.array([init[index[n]] for n in vmap.free])
    full0 = vmap.v0 + vmap.L @ x0
    for i, v in enumerate(variables):
        if v.name in dep and v.init is not None and not np.isclose(full0[i], v.init,
                                                                   rtol=1e-9, atol=0.0):
            raise ModelError(f"design variable {v.name!r}: XINIT {v.init:g} disagrees with "
                             f"its DLINK value {full0[i]:g}", card="DLINK", field="XINIT")
    tol = 1e-12 * np.maximum(np.abs(lower), np.abs(upper))
    for i, v in enumerate(variables):
        if not (lower[i] - tol[i] <= full0[i] <= upper[i] + tol[i]):
            raise ModelError(f"design variable {v.name!r}: start point {full0[i]:g} is "
                             f"outside its bounds [{lower[i]:g}, {upper[i]:g}]",
                             card="DESVAR", field="XINIT")
    return x0


class DesignSpace:
    """Design variables, relations, links and laws bound to a base model.

    Parameters
    ----------
    model : Model
        The model to update; never modified (:meth:`apply` returns a new model).
    variables : sequence of DesignVariable
    relations : sequence of Relation, optional
    links : sequence of Link, optional
    laws : sequence of DensityLaw, optional

    Raises
    ------
    ModelError
        A variable that references a missing card (or a card of the wrong kind, or a field that
        cannot be designed), a start point outside the bounds, empty bounds, duplicate names, a
        field driven twice, a link to an unknown or dependent variable, or a law without designed
        thicknesses.  The message names the variable and the card, id and field.

    Notes
    -----
    Built in checked steps: the names (:func:`_variable_names`), the relations and their map
    ``p = p0 + R v`` (:func:`_field_map`), the links (:func:`_dependent_links`) and their map
    ``v = v0 + L x`` (:func:`_variable_map`), the bounds (:func:`_bounds`), the start point
    (:func:`_start_point`), the positivity of the fields over the box, the density laws.
    """

    def __init__(self, model: Model, variables: Sequence[DesignVariable], *,
                 relations: Sequence[Relation] = (), links: Sequence[Link] = (),
                 laws: Sequence[DensityLaw] = ()):
        self.model = model
        self.variables = tuple(variables)
        self.links = tuple(links)
        self.laws = tuple(laws)
        self.names = _variable_names(self.variables)
        self._index = {n: i for i, n in enumerate(self.names)}
        fields = _field_map(model, self.variables, relations, self._index)
        self.relations, self.targets = fields.relations, fields.targets
        self._R, self._p0 = fields.R, fields.p0
        self._dep = _dependent_links(self.links, self._index)
        vmap = _variable_map(self.names, self._index, self._dep)
        self.free, self.dependent = vmap.free, vmap.dependent
        self._L, self._v0 = vmap.L, vmap.v0
        self.lower, self.upper = _bounds(self.variables)
        self.x0 = _start_point(model, self.variables, self._index, self._dep, vmap,
                               self.lower, self.upper)
        # positivity of the fields at both bounds (affine maps: check the box corners cheaply)
        self._check_positive()
        self._laws = [self._bind_law(law) for law in self.laws]
        self._law_targets = tuple(Target("MAT1", b.law.material, "RHO") for b in self._laws)
        mids = [b.law.material for b in self._laws]
        if len(set(mids)) != len(mids):
            raise ModelError("two density laws on the same material", card="MAT1",
                             id=mids[0], field="RHO")

    # ------------------------------------------------------------------ maps
    @property
    def n_free(self) -> int:
        return len(self.free)

    def free_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        idx = [self._index[n] for n in self.free]
        return self.lower[idx], self.upper[idx]

    def all_values(self, x: np.ndarray) -> np.ndarray:
        """Values of every variable (``names`` order) for free values ``x``."""
        x = np.asarray(x, float)
        if x.shape != (self.n_free,):
            raise ModelError(f"expected {self.n_free} free design values, got {x.shape}",
                             card="DESVAR")
        return self._v0 + self._L @ x

    def dependent_constraints(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, lb, ub): the bounds of the dependent variables as ``lb <= A x <= ub``."""
        idx = [self._index[n] for n in self.dependent]
        A = self._L[idx]
        return A, self.lower[idx] - self._v0[idx], self.upper[idx] - self._v0[idx]

    def values(self, x: np.ndarray) -> DesignValues:
        """Every variable and designed field (law-driven densities included) at ``x``."""
        v = self.all_values(x)
        p = self._p0 + self._R @ v
        law_vals = self._law_values(p)
        return DesignValues(self.names, v, self.targets + self._law_targets,
                            np.concatenate([p, law_vals]), self._law_targets)

    def initial_values(self) -> DesignValues:
        return self.values(self.x0)

    def scale(self) -> np.ndarray:
        """A typical magnitude of each free variable (for a well-scaled optimization)."""
        lo, hi = self.free_bounds()
        s = np.abs(self.x0)
        return np.where(s > 0, s, np.maximum(np.abs(lo), np.abs(hi)))

    def apply(self, x: np.ndarray) -> Model:
        """A new model with the design ``x`` (free variables) applied; the base is untouched."""
        dv = self.values(x)
        return apply_values(self.model, dv.targets, dv.target_values)

    def depends_linearly(self, name: str) -> bool:
        """True when K and M are affine (or, through products of fields on one element,
        polynomial of degree <= 2) in free variable ``name``: no thickness, TS/T or 12I/T**3,
        no PBAR section field with shear flexibility (a density law acts only through
        thicknesses, so it is excluded too)."""
        j = self.free.index(name)
        col = self._R @ self._L[:, j]
        for k in np.flatnonzero(col != 0.0):
            t = self.targets[k]
            if not t.spec.linear:
                return False      # PSHELL T, TS/T, 12I/T**3 (hence also every density law)
            if t.card == "PBAR":
                p = self.model.properties[t.id]
                if t.field in ("A", "I1", "I2") and (p.K1 != 0.0 or p.K2 != 0.0):
                    return False  # Timoshenko: phi = 12 EI / (K G A L^2)
        return True

    # ------------------------------------------------------------------ internals
    def _check_positive(self) -> None:
        nf = self.n_free
        if nf == 0:
            return
        # each field is affine in x: its minimum over the box is at a corner per coefficient
        lo, hi = self.free_bounds()
        G = self._R @ self._L
        c = self._p0 + self._R @ self._v0
        pmin = c + np.where(G > 0, G * lo, G * hi).sum(axis=1)
        for k, t in enumerate(self.targets):
            if t.spec.positive and pmin[k] <= 0.0:
                owner = self.relations[k].terms[0][0]
                raise ModelError(f"design variable {owner!r}: its bounds allow {t.label} = "
                                 f"{pmin[k]:g}, but the field must stay positive",
                                 card=t.card, id=t.id, field=t.field)

    def _bind_law(self, law: DensityLaw) -> _BoundLaw:
        mid = int(law.material)
        m = self.model.materials.get(mid)
        if m is None:
            raise ModelError(f"density law references MAT1 {mid}, which is not in the model",
                             card="MAT1", id=mid, field="RHO")
        if not isinstance(m, Mat1):
            raise ModelError(f"density law references material {mid}, which is not a MAT1",
                             card="MAT1", id=mid, field="RHO")
        if law.form not in ("exact", "eq4.5"):
            raise ModelError(f"density law form {law.form!r} is not 'exact' or 'eq4.5'",
                             card="MAT1", id=mid, field="RHO")
        if Target("MAT1", mid, "RHO") in self.targets:
            raise ModelError("MAT1 RHO is both a design field and set by a density law",
                             card="MAT1", id=mid, field="RHO")
        if m.rho <= 0.0:
            raise ModelError("density law on a material without density (RHO = 0)",
                             card="MAT1", id=mid, field="RHO")
        pids = []
        for t in self.targets:
            if t.card == "PSHELL" and t.field == "T":
                p = self.model.properties[t.id]
                mass_mid = p.mid1 if p.mid1 else p.mid2
                if mass_mid == mid:
                    pids.append(t.id)
        if not pids:
            raise ModelError(f"density law on MAT1 {mid}: no designed PSHELL thickness takes its "
                             "mass from this material", card="MAT1", id=mid, field="RHO")
        pids_a = np.array(pids, int)
        t_nom = np.array([self.model.properties[p].t for p in pids], float)
        vol = material_volumes(self.model, mid, pids_a)
        v_parts, slope, v_fixed = vol
        return _BoundLaw(law, float(m.rho), pids_a, t_nom, slope, v_parts, v_fixed)

    def _law_values(self, p: np.ndarray) -> np.ndarray:
        out = np.empty(len(self._laws))
        for i, b in enumerate(self._laws):
            t = np.array([p[self.targets.index(Target("PSHELL", int(pid), "T"))]
                          for pid in b.pids])
            out[i] = b.density(t)
        return out


# --------------------------------------------------------------------------- helpers


def apply_values(model: Model, targets: Iterable[Target], values: Iterable[float]) -> Model:
    """A copy of ``model`` with the given fields set (cards copied, tables shallow-copied).

    MAT1 E keeps Poisson's ratio: G is scaled by the same factor as E.
    """
    new = copy.copy(model)
    for name in ("materials", "properties", "elements", "masses"):
        setattr(new, name, dict(getattr(model, name)))
    changes: dict[tuple[str, int], dict[str, float]] = {}
    for t, val in zip(targets, values, strict=True):
        changes.setdefault((t.card, t.id), {})[t.field] = float(val)
    for (card, id_), fields in changes.items():
        table = getattr(new, _TABLE[card])
        old = table.get(id_)
        if old is None:
            raise ModelError(f"{card} {id_} is not in the model", card=card, id=id_)
        kw = {FIELDS[card][f].attr: v for f, v in fields.items()}
        if card == "MAT1" and "E" in fields:
            if old.E == 0.0:
                raise ModelError("MAT1 E is zero: cannot scale G with E", card="MAT1", id=id_,
                                 field="E")
            kw["G"] = old.G * fields["E"] / old.E
        table[id_] = dataclasses.replace(old, **kw)
    return new


def material_volumes(model: Model, mid: int, pids: np.ndarray):
    """Volumes of the elements whose mass density is MAT1 ``mid``.

    Returns ``(v_parts, slope, v_fixed)``: the volume of the elements of each PSHELL in
    ``pids`` at its current thickness, its derivative with respect to the PSHELL T (exact: the
    shell mass is affine in T, corner thicknesses given on the element being fixed), and the
    volume of every other element of the material.  Volumes are measured through the
    assembled mass matrix (unit density, no NSM, no lumped masses: ``M0[0,0]`` of the GPWG
    rigid-body mass, divided by WTMASS), so that they are exactly the volumes the element
    mass matrices integrate.
    """
    unit = {k: dataclasses.replace(m, rho=1.0 if k == mid else 0.0)
            for k, m in model.materials.items()}
    props = {k: _without_nsm(p) for k, p in model.properties.items()}
    structural = {e_id: _without_nsm(e) for e_id, e in model.elements.items()
                  if not isinstance(e, Celas)}

    def volume(elements: Mapping, properties: Mapping) -> float:
        sub = _submodel(model, unit, properties, elements, {})
        from flutterlab.fem.assembly import assemble
        from flutterlab.fem.dofs import rigid_body_matrix
        gm = assemble(sub)
        D = rigid_body_matrix(gm.dofmap, gm.geom, np.zeros(3))[:, 0]
        return float(D @ (gm.Mgg @ D)) / gm.wtmass

    pid_set = {int(p) for p in pids}
    parts = np.empty(len(pids))
    slope = np.empty(len(pids))
    for i, pid in enumerate(pids):
        els = {k: e for k, e in structural.items() if getattr(e, "pid", None) == pid}
        t0 = props[pid].t
        v1 = volume(els, props)
        props2 = dict(props)
        props2[pid] = dataclasses.replace(props[pid], t=2.0 * t0)
        v2 = volume(els, props2)
        parts[i], slope[i] = v1, (v2 - v1) / t0
    others = {k: e for k, e in structural.items() if getattr(e, "pid", None) not in pid_set}
    v_fixed = volume(others, props) if others else 0.0
    return parts, slope, v_fixed


def _without_nsm(card):
    """``card`` with its non-structural mass fields zeroed (NSM of every property or element
    that has one, PBEAM's NSM / NSI at both ends): what is left is the material's mass."""
    changes = {}
    for name in ("nsm", "nsi"):
        v = getattr(card, name, None)
        if v is not None:
            changes[name] = tuple(0.0 for _ in v) if isinstance(v, tuple) else 0.0
    return dataclasses.replace(card, **changes) if changes else card


def _submodel(model: Model, materials, properties, elements, masses) -> Model:
    """A model on the same points (identical g-set) holding only the given cards."""
    return Model(grids=model.grids, spoints=model.spoints, coords=model.coords,
                 materials=dict(materials), properties=dict(properties),
                 elements=dict(elements), masses=dict(masses), params=dict(model.params))


def affected_cards(model: Model, changed: Iterable[Target]) -> tuple[set[int], set[int]]:
    """Element ids and mass ids whose matrices depend on the ``changed`` fields."""
    mids, pids, eids, meids = set(), set(), set(), set()
    for t in changed:
        if t.card == "MAT1":
            mids.add(t.id)
        elif _TABLE[t.card] == "properties":
            pids.add(t.id)
        elif t.card == "CELAS2":
            eids.add(t.id)
        else:
            meids.add(t.id)
    for pid, p in model.properties.items():
        refs = {getattr(p, "mid", None), getattr(p, "mid1", None), getattr(p, "mid2", None),
                getattr(p, "mid3", None)}
        if refs & mids:
            pids.add(pid)
    for eid, e in model.elements.items():
        if getattr(e, "pid", None) in pids or eid in eids:
            eids.add(eid)
        elif getattr(e, "pid", 0) is None and getattr(e, "mid", None) in mids:  # CONROD
            eids.add(eid)
    for eid, m in model.masses.items():
        if eid in meids or (isinstance(m, Cmass) and m.pid in pids):
            meids.add(eid)
    return eids, meids


@dataclass(frozen=True)
class SavedDesign:
    """A design saved to YAML: the variable values and every field they set, so that a model
    builder (or :func:`apply_design`) can reapply it to the nominal model."""

    variables: tuple[tuple[str, float], ...]
    fields: tuple[tuple[Target, float, float], ...]   # (target, initial, updated)
    source_model: str = ""
    converged: bool = True
    notes: tuple[str, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict:
        return {"flutterlab_design": 1, "source_model": self.source_model,
                "converged": bool(self.converged),
                "variables": {n: float(v) for n, v in self.variables},
                "fields": [{"card": t.card, "id": t.id, "field": t.field,
                            "initial": float(a), "value": float(b)} for t, a, b in self.fields],
                "notes": list(self.notes)}

    @classmethod
    def from_dict(cls, d: Mapping) -> SavedDesign:
        if not isinstance(d, Mapping) or "fields" not in d:
            raise ModelError("not a flutterlab design file (no 'fields')", card="DESIGN")
        try:
            fields = tuple((Target(f["card"], int(f["id"]), f["field"]),
                            float(f.get("initial", np.nan)), float(f["value"]))
                           for f in d["fields"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelError(f"design file: bad field entry ({exc})", card="DESIGN") from None
        return cls(tuple((str(k), float(v)) for k, v in (d.get("variables") or {}).items()),
                   fields, str(d.get("source_model", "")), bool(d.get("converged", True)),
                   tuple(d.get("notes", ())))


def apply_design(model: Model, design: SavedDesign) -> Model:
    """Reapply a saved design to ``model`` (its fields are set to the saved values).

    Raises ModelError naming the card when a saved field is not in ``model``.
    """
    for t, _a, _b in design.fields:
        _card(model, t, what="saved design field")
    return apply_values(model, [f[0] for f in design.fields], [f[2] for f in design.fields])


def save_design(path, design: SavedDesign, *, force: bool = False):
    """Write ``design`` as YAML atomically (never overwriting unless ``force``)."""
    from pathlib import Path

    import yaml

    from flutterlab.io.results import atomic_write

    text = yaml.safe_dump(design.to_dict(), sort_keys=False)
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text), force=force)


def load_design(path) -> SavedDesign:
    """Read a design written by :func:`save_design`."""
    from pathlib import Path

    import yaml

    p = Path(path)
    if not p.is_file():
        raise ModelError(f"design file not found: {p}", card="DESIGN")
    return SavedDesign.from_dict(yaml.safe_load(p.read_text()) or {})


def write_updated_deck(model: Model, design: SavedDesign, path, *, force: bool = False):
    """Write the deck ``model`` was read from with the designed fields replaced (pyNastran).

    The deck is written atomically.  Requires a model read by :func:`flutterlab.io.read_bdf`
    (``model.bdf`` set); raises ModelError otherwise.
    """
    from flutterlab.io.results import atomic_write
    from flutterlab.io.write_bdf import large_field_card

    if model.bdf is None:
        raise ModelError("the model was not read from a deck: save the design (YAML) instead",
                         card="DESIGN")
    bdf = copy.deepcopy(model.bdf)
    tables = {"MAT1": bdf.materials, "PSHELL": bdf.properties, "PBAR": bdf.properties,
              "PROD": bdf.properties, "PELAS": bdf.properties,
              "PMASS": getattr(bdf, "properties_mass", {}), "CELAS2": bdf.elements,
              "CONM2": bdf.masses, "CMASS2": bdf.masses}
    for t, _a, val in design.fields:
        card = tables[t.card].get(t.id)
        if card is None or card.type != t.card:
            raise ModelError(f"{t.label} is not in the deck {model.source}", card=t.card,
                             id=t.id, field=t.field)
        spec = t.spec
        if t.card == "MAT1" and t.field == "E":
            old_e = float(card.e)
            if card.g is not None:
                card.g = float(card.g) * val / old_e
        if t.card == "PSHELL" and t.field == "T" and card.t:
            # fiber distances left at their defaults -T/2, +T/2 follow the new thickness
            for attr, sign in (("z1", -1.0), ("z2", 1.0)):
                z = getattr(card, attr, None)
                if z is not None and np.isclose(z, sign * card.t / 2, rtol=1e-9):
                    setattr(card, attr, sign * val / 2)
        setattr(card, spec.bdf_attr, val)
        large_field_card(card)
    # large-field cards: 8-character fields would round the updated values
    return atomic_write(path, lambda tmp: bdf.write_bdf(tmp, size=16, enddata=True),
                        force=force)


__all__ = ["FIELDS", "Target", "DesignVariable", "Relation", "Link", "DensityLaw",
           "DesignSpace", "DesignValues", "SavedDesign", "apply_values", "apply_design",
           "save_design", "load_design", "write_updated_deck", "target_value",
           "material_volumes", "affected_cards"]
