r"""The X-DIA-like aeroservoelastic demonstrator: a parametric stick model (first fidelity level).

Source: the reference document (``shared/spec/000_9bc9668ea5b11ab1.txt``, a thesis on the X-DIA
wind-tunnel model), chapter 2.2 (stick model), 2.3 (modal analysis, tables 2.2/2.3), 3.1 (GVT,
table 3.2 frames, fig. 3.6 sensors) and 4.1-4.3 (plate model, table 4.3 bolt springs, table 4.4
masses, fig. 4.7 CG, sec. 4.1.2 inertia).  Figures taken from it are in ``data/reference.yaml``;
the planform is *not* given by the document and comes from ``data/geometry_estimates.yaml``
(engineering estimates, i.e. assumptions).  Every number of the model is a field of
:class:`XdiaParams`, with its status in :data:`PARAM_STATUS`:

``document``
    a figure of the reference document (table / section cited);
``derived``
    follows from document figures (cited) by a stated rule;
``estimate``
    an engineering estimate (geometry_estimates.yaml or this module), an assumption;
``tuned``
    an estimate adjusted within a physically sensible range so that the nominal model shows
    the document's behaviour (first wing bending then two close torsions in 5-9 Hz, tables
    2.2/2.3; bending-torsion flutter with the pod mass backward below 60 m/s, sec. 2.4; none
    with it forward below 50 m/s).  The model-updating step (:mod:`flutterlab.update`) ties
    the model to the GVT afterwards.

Frames and units
----------------
SI units.  Basic frame = the GVT global frame of table 3.2: x along the fuselage towards the
tail, y towards the right wing tip, z up, origin at the wing-fuselage intersection.  The document
gives the CG "in the global frame of the FEM" (fig. 4.7, x = -0.779 m); this model *assumes*
that frame is the table 3.2 frame.

What is built (thesis sec. 2.2)
-------------------------------
* Fuselage: a CBAR beam (a 100 x 100 x 5 mm aluminium tube, sec. 2.1.1) on the x axis at
  ``fuselage_z``; balance CONM2s distributed along it carry most of the mass, so that the total
  mass, CG, pitch inertia and Ixz equal the document's (table 4.4, fig. 4.7, sec. 4.1.2) and the
  fuselage's bending modes carry them (:func:`_balance`).
* Wings: an 18-degree swept CBAR spar stick (the beam on the elastic axis, sec. 2.2.2) from the
  root station (table 3.2) to the tip; 6 aerodynamic sectors per wing as CONM2s (sec. 2.1.2 and
  2.2.1: "aerodynamic covers reproduced by CONM2 elements"), cables as NSM.  The wing-fuselage
  junction is an RBE2 (sec. 2.2.2).  Second fidelity level (the omega-section spar in shells,
  sec. 4.1.1, fig. 4.2): ``XdiaParams.wing_fidelity = "shell"`` meshes upper web, vertical webs
  and side flanges in CQUAD4 on three PSHELLs (mid-surface widths ``spar_web_width`` /
  ``spar_web_height``, tuned to table 4.5 modes 5-7, and ``spar_flange_width``, an estimate;
  the document gives the thicknesses only), tied to the same station grids by RBE3 (RBE2 at
  the tip), see :func:`_wing_spar`; its wing root is the document's solid clamp
  (``XdiaParams.clamp = "solid"``: CHEXA semi-clamps glued to the spar's end, RBE2 to the
  fuselage beam, :func:`_solid_clamp`; the clamp alone: :func:`build_xdia_clamp`) or, with
  ``"rigid"``, the root ring RBE2-clamped to the fuselage; its wing splines are the document's
  (``XdiaParams.shell_splines = "surface"``, figs. 4.3 / 4.4: SPLINE1 on a node per sector at
  the cover's bolt, RBE3 on the surrounding shell rings, and the sector's corners,
  :func:`_sector_spline_points`) or, with ``"beam"``, the stick level's.
* Ailerons (sec. 2.2.4, fig. 2.17, table 2.1): a rigid body (RBE2) with a lumped CONM2; two
  coincident grid pairs at the hinge ends, in a hinge frame with y along the hinge; the *hinge*
  end ties Tx, Ty, Tz, the *sleeve* end Tx, Tz; the relative rotation about the hinge is the
  SPOINT (MPC), held by the actuator stiffness (CELAS2, sec. 6.1.2: 200 N m/rad).  Elevators and
  rudder are built the same way.
* Wing-tip pods (sec. 2.2.5, fig. 2.19, table 4.3): 4 lumped masses on a rigid pod, the sliding
  mass (0.2 kg) on the forward or the backward node (0.15 m apart), attached to the rigid spar
  tip through 2 bolts per pod, each a CELAS2 of 5e5 N/m in z; the pod's other relative motions
  are rigid (RBE2), as the document constrains the duplicated bolt nodes.
* T-tail: CBAR sticks for the fin and the tailplane (RBE2 junctions), elevators, rudder.
* Suspension (sec. 2.2.2, fig. 2.14): grounded CELAS2 springs at a grid on the CG, soft in the
  lateral, roll, yaw and fore-aft directions (the 4 rigid modes of table 2.2) and stiff in heave
  and pitch (the vertical cables are "rigid" in the document).
* Sensors (fig. 3.6): accelerometer grids 2901, 2902, 2905, 2906 (left) and 22, 23, 25, 26
  (right), RBE2-dependent on the spar.
* Aerodynamics (sec. 2.2.3, 2.2.4): CAERO1 wing 24 x 10 boxes per side (split into an inboard
  panel that crosses the fuselage, the panel ahead of the aileron and an outboard panel, so that
  the strips stay aligned with the aileron's), aileron 10 x 6 boxes, tailplane, elevators, fin,
  rudder; SPLINE2 beam splines (the fin: SPLINE1) on offset grids tied to the stick by RBE2;
  AESURF per control surface; AERO REFC 0.244 m, RHOREF 1.225 kg/m^3; MKAERO1 at Mach 0; FLUTTER
  PK over 10-60 m/s.  The pods' aerodynamics (sec. 2.2.5, CAERO2 / PAERO2 in the document)
  is switchable: ``XdiaParams.pod_aero = "on"`` (``flutterlab xdia --pod-aero on``) adds a
  slender and interference body per pod (:func:`_pod_aero`), solved with NASTRAN's
  interference elements (``pod_interference_method = "nastran"``, :mod:`flutterlab.aero.dlb`);
  off by default, because the shipped updated designs were computed without it.

Nominal behaviour (flutterlab, this version; document figures in brackets)
-------------------------------------------------------------------------
Mass 59.42 kg and CG (-0.779, 0, 0.077) m exactly [table 4.4, fig. 4.7]; Iyy 61.90, Ixz -0.63
exactly, carried by the fuselage's masses, Ixx 3.8 and Izz 64.8 kg m^2 [14.52, 73.09; see
``match_inertia``].  Backward: rigid 0.307 / 1.185 / 2.454 / 3.345 Hz [0.307 / 1.209 / 2.497 /
3.348], first bending 5.189 [5.196], torsions 7.231 (anti-symmetric) / 7.572 (symmetric) [7.334
/ 7.472], tail 8.04 / 8.68 / 9.02 [8.079 / 8.793 / 8.938], fuselage bending 12.86 [GVT 12.49];
forward: 5.314, 7.295 / 7.330 Hz [5.225, 7.107 / 7.136].  Flutter (PK, sea level, GVT damping):
backward 37.2 m/s at 6.6 Hz, the symmetric torsion coalescing with the bending (anti-symmetric
branch 56.6 m/s) [stick 45.5, wind tunnel 41.5 m/s]; 33.0 m/s without structural damping;
forward none up to 60 m/s [none].  Shell level (``wing_fidelity="shell"``): 5.489 / 6.700 /
7.011 Hz [table 4.5: 5.589 / 6.851 / 6.867, the section tuned to them], flutter 25.4 m/s with
the surface splines of fig. 4.4, 25.9 with the stick's beam splines [plate model 32.5].

Minor modelling constants (estimates, in the code): sector thickness 0.08 c in the sector
inertia; the aileron actuator 0.02 m inboard of the aileron at 10 % chord behind the spar; the
sensor positions (tip sensors at 10 % / 90 % chord, 30 % of the outboard strip from the tip;
near-aileron sensors 5 % chord ahead of the hinge, 0.01 m inside the aileron ends); control
surface inertia as a block 0.6 c x span x 0.15 c; Poisson ratio 0.33 of the fuselage and tail.

Identification numbers
----------------------
Grids: fuselage 100-199 (suspension grid 99); right wing spar 300-329, its spline offset grids
330-389 and centreline 390-391, right pod 500-519, right aileron 600-619; left wing the same +1000;
fin 700-779, rudder 780-799; tailplane right 800-879, right elevator 880-899, left +1000;
sensors 22, 23, 25, 26, 2901, 2902, 2905, 2906.  SPOINTs 9001 (right aileron), 9002 (left),
9003/9004 (right/left elevator), 9005 (rudder).  Elements: CBAR 10001+, CONM2 20001+, CELAS2
30001+, RBE2 40001+, splines 50001+.  CAERO1 panels (box ids from the panel id):
right wing 100001 (inboard), 101001 (ahead of the aileron), 102001 (aileron), 103001
(outboard); left wing 200001-203001 likewise; tailplane 300001/310001 and elevators
301001/311001 (right/left); fin 320001, rudder 321001 (:func:`xdia_layout`).  Shell level:
spar shell grids 3000+ (right) / 4000+ (left), CQUAD4 60001+ / 65001+; surface-spline nodes
330-359 / 1330-1359 (5 per sector, instead of the offset grids) and the centreline 390-391 /
1390-1391; solid clamp grids
5000+ / 6000+, CHEXA 70001+ / 75001+, glue CELAS2 80001+ / 85001+ (:data:`CLAMP_IDS`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from flutterlab.errors import ModelError
from flutterlab.model import Model
from flutterlab.model.aero import (
    AeroModel,
    AeroRef,
    Aesurf,
    Caero1,
    Caero2,
    Flutter,
    Paero2,
    Spline,
)
from flutterlab.model.cards import (
    Cbar,
    Celas,
    Conm2,
    CoordSys,
    Cshell,
    Csolid,
    Eigrl,
    Mat1,
    Mpc,
    Pbar,
    Pshell,
    Psolid,
    Rbe2,
    Rbe3,
    Subcase,
)

__all__ = ["XdiaParams", "PARAM_STATUS", "build_xdia", "build_xdia_clamp", "model_from_ref",
           "SENSORS", "CONFIGS",
           "data_path", "load_reference", "load_geometry_estimates", "load_gvt", "read_csv",
           "xdia_layout"]

#: pod configurations: where the 0.2 kg anti-flutter mass sits (sec. 2.1.2, 2.2.5)
CONFIGS = ("backward", "forward")

#: accelerometer grid ids (fig. 3.6; data/reference.yaml ``sensors``)
SENSORS = {
    "left": {"leading_edge_tip": 2901, "trailing_edge_tip": 2902, "near_aileron": (2905, 2906)},
    "right": {"leading_edge_tip": 22, "trailing_edge_tip": 23, "near_aileron": (25, 26)},
}

MPC_SID = 1
METHOD_SID = 10
FLUTTER_SID = 30
SDAMP_SID = 40
GVT_FILES = {"backward": "gvt_config2_backward.csv", "forward": "gvt_config1_forward.csv"}


# --------------------------------------------------------------------------- parameters


@dataclass
class XdiaParams:
    """Every number of the X-DIA demonstrator (SI units).  Status and source of each field:
    :data:`PARAM_STATUS` (``document`` / ``derived`` / ``estimate`` / ``tuned``).

    Geometry (data/geometry_estimates.yaml unless stated)
        semi_span, wing_root_x, wing_root_y, spar_sweep_deg, root_chord (at the centreline:
        with the tip chord it gives a mean aerodynamic chord of 0.2435 m, the document's
        reference chord 0.244 m), tip_chord, dihedral_deg, spar_chord_fraction (chordwise
        position of the spar / elastic axis), aileron_span (fractions of the exposed span
        root station -> tip), aileron_chord_fraction; tail and fuselage planform.
    Wing structure
        half_wing_mass (table 4.4, spar + sectors + aileron + actuator + cables; the pod is
        separate), spar_E and spar_density (fig. 4.2 / reference.yaml), spar_area, spar_nsm,
        EI_flap, EI_chord, GJ (the stick's section properties), sector CG and radius of
        gyration as chord fractions.
    Pod
        4 housing masses at positions along the pod axis (``pod_lumps``: (x offset from the
        spar tip, mass)), sliding mass and travel, the slide centre, bolt stiffness (table
        4.3) and spacing.
    Fuselage, mass balance, suspension, aerodynamics, flutter
        See :data:`PARAM_STATUS`.

    ``match_inertia``: when True the fuselage balance masses get the lateral spread that
    reproduces the document's Ixx and Izz (sec. 4.1.2) as well.  The nominal model does not:
    a roll inertia that large at the wing station holds the wing roots in roll, so the
    antisymmetric wing bending falls to 5.7 Hz, between the symmetric bending and the torsions,
    which contradicts the document's modal tables (tables 2.2, 2.3, 4.5: one bending, then the
    two torsions; antisymmetric bending described as mode 14, near 14 Hz, in sec. 4.1.3).  The
    nominal Ixx and Izz are therefore about 4 and 65 kg m^2 instead of 14.52 and 73.09.  No
    physical mass distribution reaches them: the tensor needs sum m y^2 = (Ixx + Izz - Iyy) / 2
    = 12.86 kg m^2, and the document's wing and pod masses with the whole fuselage mass at the
    wing root station give at most 8.1 (9.9 at the largest estimated span;
    :mod:`flutterlab.examples.xdia.inertia`): the lumped roll inertia of ``match_inertia`` is no
    body's of the fuselage's width.
    """

    # --- geometry (wing) ------------------------------------------------------------
    semi_span: float = 1.10
    wing_root_x: float = 0.065
    wing_root_y: float = 0.29
    spar_sweep_deg: float = 18.0
    root_chord: float = 0.335
    tip_chord: float = 0.117
    dihedral_deg: float = 3.0
    spar_chord_fraction: float = 0.33
    aileron_span: tuple[float, float] = (0.65, 0.90)
    aileron_chord_fraction: float = 0.28
    n_spar_elements: int = 12
    n_sectors: int = 6
    wing_fidelity: str = "stick"
    clamp: str = "solid"
    shell_splines: str = "surface"
    clamp_E: float = 72.0e9
    spar_web_width: float = 0.0155
    spar_web_height: float = 0.012
    spar_flange_width: float = 0.005
    # --- wing structure -------------------------------------------------------------
    half_wing_mass: float = 1.33
    spar_E: float = 72.0e9
    spar_nu: float = 0.33
    spar_density: float = 2717.0
    spar_area: float = 2.2e-4
    spar_nsm: float = 0.03
    EI_flap: float = 234.6
    EI_chord: float = 2500.0
    GJ: float = 23.3
    sector_cg_chord: float = 0.36
    sector_gyration_chord: float = 0.27
    aileron_mass: float = 0.05
    aileron_cg_fraction: float = 0.40
    aileron_actuator_mass: float = 0.08
    hinge_stiffness: float = 200.0
    # --- pod ------------------------------------------------------------------------
    pod_lumps: tuple[tuple[float, float], ...] = ((-0.175, 0.125), (-0.11, 0.125),
                                                  (0.11, 0.125), (0.175, 0.125))
    pod_dy: float = 0.025
    pod_length: float = 0.35
    pod_diameter: float = 0.045
    pod_aero: str = "off"
    pod_body_elements: int = 10
    pod_nose_length: float = 0.05
    pod_interference_scale: float = 1.0
    pod_interference_method: str = "nastran"
    sliding_mass: float = 0.200
    slide_travel: float = 0.15
    slide_center: float = 0.0
    bolt_stiffness: float = 5.0e5
    bolt_spacing: float = 0.03
    # --- tail -----------------------------------------------------------------------
    vt_root_le: tuple[float, float, float] = (0.92, 0.0, 0.31)
    vt_root_chord: float = 0.35
    vt_tip_chord: float = 0.22
    ht_root_le: tuple[float, float, float] = (1.36, 0.0, 0.705)
    ht_semi_span: float = 0.375
    ht_root_chord: float = 0.20
    ht_tip_chord: float = 0.10
    ht_qc_sweep_deg: float = 30.0
    tail_spar_chord_fraction: float = 0.40
    tail_sector_cg_chord: float = 0.42
    fin_tip_qc_offset: float = 0.06
    elevator_chord_fraction: float = 0.30
    rudder_chord_fraction: float = 0.30
    vt_mass: float = 0.45
    ht_half_mass: float = 0.20
    elevator_mass: float = 0.04
    rudder_mass: float = 0.06
    tail_actuator_mass: float = 0.08
    vt_EI_lateral: float = 384.0
    vt_EI_chord: float = 2.0e4
    vt_GJ: float = 133.0
    ht_EI_flap: float = 6.0
    ht_EI_chord: float = 1.0e4
    ht_GJ: float = 15.0
    tail_E: float = 72.0e9
    tail_spar_area: float = 1.0e-4
    tail_density: float = 2717.0
    n_vt_elements: int = 5
    n_ht_elements: int = 5
    # --- fuselage and mass balance --------------------------------------------------
    fuselage_x: tuple[float, float] = (-1.40, 1.28)
    fuselage_z: float = 0.08
    fuselage_station: float = 0.10
    fuselage_E: float = 70.0e9
    fuselage_I: float = 2.866e-6
    fuselage_J: float = 4.287e-6
    fuselage_A: float = 1.9e-3
    total_mass: float = 59.42
    cg: tuple[float, float, float] = (-0.779, 0.0, 0.077)
    inertia_cg: tuple[tuple[float, float, float], ...] = ((14.52, 0.0, -0.63),
                                                         (0.0, 61.90, 0.0),
                                                         (-0.63, 0.0, 73.09))
    fuselage_lateral_spread: float = 0.3
    fuselage_balance: str = "distributed"
    match_inertia: bool = False
    # --- suspension -----------------------------------------------------------------
    suspension_hz: tuple[float, float, float, float, float, float] = (3.348, 0.307, 30.0,
                                                                      1.209, 35.0, 2.497)
    # --- aerodynamics and flutter ---------------------------------------------------
    refc: float = 0.244
    rho: float = 1.225
    mach: float = 0.0
    wing_boxes: tuple[int, int] = (24, 10)
    aileron_boxes: tuple[int, int] = (10, 6)
    wing_outboard_strips: int = 2
    ht_boxes: tuple[int, int] = (6, 4)
    vt_boxes: tuple[int, int] = (5, 4)
    tail_surface_chord_boxes: int = 2
    kfreqs: tuple[float, ...] = (0.01, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0,
                                 3.0, 4.0)
    velocities: tuple[float, float, float] = (10.0, 60.0, 1.0)
    n_modes: int = 20
    structural_damping: str = "gvt"

    # ------------------------------------------------------------------ (de)serialization
    def replace(self, **changes) -> XdiaParams:
        """A copy with ``changes`` (unknown names raise :class:`ModelError`)."""
        names = {f.name for f in dataclasses.fields(self)}
        bad = sorted(set(changes) - names)
        if bad:
            raise ModelError(f"unknown X-DIA parameter(s): {', '.join(bad)}")
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """Plain dictionary (tuples as lists), e.g. for a yaml file."""
        def plain(v):
            if isinstance(v, tuple):
                return [plain(x) for x in v]
            return v
        return {f.name: plain(getattr(self, f.name)) for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, values: dict) -> XdiaParams:
        """Nominal parameters with ``values`` applied (lists become tuples)."""
        if not isinstance(values, dict):
            raise ModelError("X-DIA parameters must be a mapping of name -> value")

        def tup(v):
            return tuple(tup(x) for x in v) if isinstance(v, list) else v
        return cls().replace(**{k: tup(v) for k, v in values.items()})

    @classmethod
    def from_yaml(cls, path: str | Path) -> XdiaParams:
        """Parameters from a yaml file: a mapping ``name: value`` (or ``parameters:`` holding
        one), e.g. the result of an update study."""
        import yaml

        path = Path(path)
        if not path.is_file():
            raise ModelError(f"X-DIA parameter file not found: {path}")
        doc = yaml.safe_load(path.read_text()) or {}
        if isinstance(doc, dict) and "parameters" in doc:
            doc = doc["parameters"]
        return cls.from_dict(doc)


def _s(status: str, source: str) -> tuple[str, str]:
    return status, source


#: (status, source) of every :class:`XdiaParams` field
PARAM_STATUS: dict[str, tuple[str, str]] = {
    "semi_span": _s("estimate", "geometry_estimates.yaml wing.semi_span_total (range 0.95-1.40)"),
    "wing_root_x": _s("derived", "table 3.2, wing frame origin x"),
    "wing_root_y": _s("derived", "table 3.2, wing and pod frames at y = +/-0.29"),
    "spar_sweep_deg": _s("derived", "table 3.2, wing frames rotated 72 deg about z"),
    "root_chord": _s("estimate", "geometry_estimates.yaml (taken at the centreline: MAC "
                     "0.2435 m = reference chord 0.244 m)"),
    "tip_chord": _s("estimate", "geometry_estimates.yaml"),
    "dihedral_deg": _s("estimate", "geometry_estimates.yaml"),
    "spar_chord_fraction": _s("tuned", "elastic axis at 33 % chord (estimate 30-40 %; "
                              "flutter speed with the mass backward, sec. 2.4)"),
    "aileron_span": _s("estimate", "geometry_estimates.yaml, fractions of the exposed span "
                       "(the last two of six sectors are cut for the aileron, sec. 2.1.2)"),
    "aileron_chord_fraction": _s("estimate", "geometry_estimates.yaml"),
    "n_spar_elements": _s("estimate", "modelling choice (beam elements per wing)"),
    "n_sectors": _s("document", "sec. 2.1.2: six sectors per wing"),
    "wing_fidelity": _s("document", "sec. 2.2 stick model ('stick'); sec. 4.1.1 shell spar "
                        "('shell': omega spar in CQUAD4/PSHELL, _shell_spar)"),
    "clamp": _s("document", "the shell level's wing-fuselage clamp: 'solid' (sec. 4.1.1, table "
                "4.1: a CHEXA semi-clamp per wing, GLUE to the spar along the insert, RBE2 to "
                "the fuselage beam; _solid_clamp, dimensions data/clamp_estimates.yaml) or "
                "'rigid' (the spar's root ring RBE2 to the fuselage beam grid); the stick "
                "level ignores it (sec. 2.2.2: RBE2 junction)"),
    "shell_splines": _s("document", "the shell level's wing splines: 'surface' (sec. 4.1.1, "
                        "figs. 4.3 / 4.4: SPLINE1 on a node per sector at its bolt, an RBE3 on "
                        "the spar's surrounding shell rings, and the sector's 4 corners RBE2 on "
                        "it; _sector_spline_points) or 'beam' (the stick level's SPLINE2 on the "
                        "offset grids, sec. 2.2.3); the stick level ignores it"),
    "clamp_E": _s("document", "sec. 4.2: the clamp's Young modulus, 72 GPa 'the default value "
                  "associated with aluminum' (the document's updating lowers it to 45 GPa); "
                  "solid clamp only"),
    "spar_web_width": _s("tuned", "shell level: mid-surface width of the omega spar's upper "
                         "web (between the vertical webs), m; fig. 4.2 gives thicknesses only. "
                         "With spar_web_height, tuned (estimate range 10-35 mm) to the "
                         "document's plate model, table 4.5 modes 5-7 (5.589 / 6.851 / 6.867 "
                         "Hz, which are then calibrated, not evidence): the narrow, tall section "
                         "raises EI (297 N m^2) and lowers the open section's GJ (18.9 N m^2) "
                         "against the former 30 x 10 mm estimate (249 / 21.5). Not a target: "
                         "table 4.9's post-update frequencies with table 4.8's thicknesses"),
    "spar_web_height": _s("tuned", "shell level: mid-surface height of the omega spar's "
                          "vertical webs (flange plane to upper web), m; tuned with "
                          "spar_web_width (see there; estimate range 8-14 mm: the spar, 15.4 mm "
                          "over the skins, fits a ~13 % thick section at the 0.117 m tip chord)"),
    "spar_flange_width": _s("estimate", "shell level: mid-surface width of each side flange of "
                            "the omega spar (outboard of the vertical webs), m; fig. 4.2 gives "
                            "thicknesses only"),
    "half_wing_mass": _s("document", "table 4.4, real model 1.33 kg"),
    "spar_E": _s("document", "reference.yaml wing_spar.youngs_modulus_pa (sec. 4.3)"),
    "spar_nu": _s("estimate", "aluminium"),
    "spar_density": _s("document", "fig. 4.2, 2717 kg/m^3"),
    "spar_area": _s("estimate", "omega section of 3-3.4 mm walls (fig. 4.2 thicknesses)"),
    "spar_nsm": _s("estimate", "cables along the spar (sec. 2.2.1: distributed NSM)"),
    "EI_flap": _s("tuned", "first wing bending 5.20 Hz (table 2.2: 5.196, GVT table 3.4: "
                  "5.20)"),
    "EI_chord": _s("estimate", "in-plane stiffness of the omega section, ~10x flap"),
    "GJ": _s("tuned", "torsions 7.33/7.47 Hz (table 2.2)"),
    "sector_cg_chord": _s("tuned", "sector CG chord fraction (flutter with mass backward, "
                          "sec. 2.4)"),
    "sector_gyration_chord": _s("estimate", "radius of gyration of an airfoil block ~0.27 c"),
    "aileron_mass": _s("estimate", "X-Form aileron block"),
    "aileron_cg_fraction": _s("estimate", "CG of the ailerons, elevators and rudder aft of "
                              "the hinge, fraction of the surface chord"),
    "aileron_actuator_mass": _s("estimate", "harmonic-drive motor (sec. 2.1.3)"),
    "hinge_stiffness": _s("document", "sec. 6.1.2 actuator stiffness 200 N m/rad (the "
                          "aileron servo; used for the elevators and rudder too: estimate)"),
    "pod_lumps": _s("tuned", "sec. 2.2.5: 4 lumped masses of the housing, 0.5 kg in all "
                    "(geometry_estimates.yaml), placed towards the ends of the 0.35 m pod: the "
                    "pod's pitch inertia sets the backward flutter speed (sec. 2.4)"),
    "pod_dy": _s("estimate", "pod axis outboard of the spar tip (pod radius 0.0225 m)"),
    "pod_length": _s("estimate", "geometry_estimates.yaml pod.length (lump inertia)"),
    "pod_diameter": _s("estimate", "geometry_estimates.yaml pod.diameter (lump inertia and "
                       "the CAERO2 body's radius)"),
    "pod_aero": _s("document", "sec. 2.2.5: the pod's aerodynamics as a CAERO2 / PAERO2 "
                   "slender and interference body ('on'; 'off' = no pod aerodynamics)"),
    "pod_body_elements": _s("estimate", "slender-body elements along the pod (CAERO2 NSB)"),
    "pod_interference_scale": _s("estimate", "tube radius of the pod's interference elements "
                                 "/ pod radius: 1 (the document reduced the interference "
                                 "surface by a percentage it does not state, ch. 8); 0: no "
                                 "interference elements"),
    "pod_interference_method": _s("document", "sec. 2.2.5: MSC/NASTRAN's interference body "
                                  "('nastran': NASTRAN's interference elements, "
                                  "flutterlab.aero.dlb; 'tube': flutterlab's ring of DLM "
                                  "boxes); the wing panels' PAERO1 name no body (no images: "
                                  "the document does not say it set them)"),
    "pod_nose_length": _s("estimate", "length of the pod's rounded nose and tail (elliptic "
                          "radius profile; the document gives no pod drawing in numbers)"),
    "sliding_mass": _s("document", "sec. 2.1.2, 200 g"),
    "slide_travel": _s("document", "sec. 2.1.2, about 15 cm"),
    "slide_center": _s("estimate", "geometry_estimates.yaml: travel about the elastic axis"),
    "bolt_stiffness": _s("document", "table 4.3, 5e5 N/m in z per bolt"),
    "bolt_spacing": _s("estimate", "distance between the forward and backward bolts of a pod "
                       "(pitch stiffness of the pod on its bolts)"),
    "vt_root_le": _s("derived", "table 3.2 vertical-tail frame origin"),
    "vt_root_chord": _s("estimate", "geometry_estimates.yaml"),
    "vt_tip_chord": _s("estimate", "fin tip chord under the tailplane"),
    "ht_root_le": _s("derived", "table 3.2 horizontal-tail frame origin"),
    "ht_semi_span": _s("estimate", "geometry_estimates.yaml span 0.75 m (total)"),
    "ht_root_chord": _s("estimate", "geometry_estimates.yaml"),
    "ht_tip_chord": _s("estimate", "geometry_estimates.yaml"),
    "ht_qc_sweep_deg": _s("estimate", "geometry_estimates.yaml"),
    "tail_spar_chord_fraction": _s("estimate", "cross-shaped tail spars (sec. 2.1.1) at 40 %"),
    "tail_sector_cg_chord": _s("estimate", "CG of the fin and tailplane sectors, chord "
                               "fraction"),
    "fin_tip_qc_offset": _s("estimate", "fin tip quarter chord this far ahead of the "
                            "tailplane root quarter chord (T-tail junction)"),
    "elevator_chord_fraction": _s("estimate", "elevator chord fraction"),
    "rudder_chord_fraction": _s("estimate", "rudder chord fraction"),
    "vt_mass": _s("estimate", "fin spar + Styrofoam/carbon sectors (sec. 2.1.2)"),
    "ht_half_mass": _s("estimate", "tailplane half: spar + X-Form sectors"),
    "elevator_mass": _s("estimate", "per elevator"),
    "rudder_mass": _s("estimate", "rudder"),
    "tail_actuator_mass": _s("estimate", "elevator linear actuator / rudder motor (sec. 2.1.3)"),
    "vt_EI_lateral": _s("tuned", "with vt_GJ and ht_EI_flap, modes 8-10 at table 2.2's 8.08 / "
                          "8.79 / 8.94 Hz (frequencies only: the model's modes there are two "
                          "tailplane bendings and a fin bending, sec. 4.1.3 describes fin "
                          "bending, fin torsion, tailplane bending; test_xdia_modes.py)"),
    "vt_EI_chord": _s("estimate", "fin in-plane stiffness"),
    "vt_GJ": _s("tuned", "table 2.2 modes 8-10 (see vt_EI_lateral): it sets the model's "
                  "mode 8, the tailplane's anti-symmetric bending, which loads the swept fin "
                  "in torsion; the fin's torsion (tailplane yaw) is shared by modes 10 and 12"),
    "ht_EI_flap": _s("tuned", "tailplane bending, table 2.2 modes 8-10 (see vt_EI_lateral)"),
    "ht_EI_chord": _s("estimate", "tailplane in-plane stiffness"),
    "ht_GJ": _s("estimate", "tailplane torsion"),
    "tail_E": _s("estimate", "aluminium (sec. 2.1.1)"),
    "tail_spar_area": _s("estimate", "cross-shaped tail spar area"),
    "tail_density": _s("estimate", "aluminium"),
    "n_vt_elements": _s("estimate", "modelling choice"),
    "n_ht_elements": _s("estimate", "modelling choice"),
    "fuselage_x": _s("estimate", "geometry_estimates.yaml fuselage length 2.5 m, the nose "
                     "moved to x = -1.40 m (2.68 m): balance masses on the fuselage carry the "
                     "pitch inertia of sec. 4.1.2 only with the nose at x <= -1.33 m (with the "
                     "CG of fig. 4.7; fuselage_balance='distributed')"),
    "fuselage_z": _s("estimate", "low wing: fuselage axis above the wing plane"),
    "fuselage_station": _s("estimate", "modelling choice (fuselage element length)"),
    "fuselage_E": _s("estimate", "aluminium tube (sec. 2.1.1)"),
    "fuselage_I": _s("estimate", "rectangular aluminium tube (sec. 2.1.1), 100 x 100 x 5 mm "
                     "(estimate): (0.1^4 - 0.09^4) / 12"),
    "fuselage_J": _s("estimate", "the same tube, Bredt: 4 A_m^2 t / s with the 95 mm mid-line "
                     "square"),
    "fuselage_A": _s("estimate", "the same tube, 0.1^2 - 0.09^2 (massless: mass in the "
                     "balance CONM2s)"),
    "total_mass": _s("document", "table 4.4, real model 59.42 kg"),
    "cg": _s("document", "fig. 4.7 (assumed in the table 3.2 frame)"),
    "inertia_cg": _s("document", "sec. 4.1.2 rigid inertia matrix (physics convention, "
                     "I_xz = -sum m x z)"),
    "fuselage_lateral_spread": _s("tuned", "roll inertia of the fuselage balance masses "
                                  "(antisymmetric wing bending above the torsions, tables "
                                  "2.2/4.5)"),
    "fuselage_balance": _s("estimate", "how the fuselage balance masses close the inertia "
                           "(_balance): 'distributed' (the point masses carry Iyy and Ixz, as "
                           "the document's stick model, sec. 2.3.1, carries every component's "
                           "inertia in its own masses) or 'lumped' (one massless CONM2 inertia "
                           "at the CG grid, the X-DIA before issue 17)"),
    "match_inertia": _s("estimate", "option: also match Ixx/Izz of sec. 4.1.2"),
    "suspension_hz": _s("derived", "table 2.2 modes 1-4 (0.307, 1.209, 2.497, 3.348 Hz) "
                        "assigned to lateral, roll, yaw, fore-aft (table 3.1: yaw 2.58, "
                        "front/back 3.24 Hz in the GVT); heave and pitch 30/35 Hz (estimate: "
                        "'rigid' vertical cables, sec. 2.2.2); order x, y, z, roll, pitch, yaw"),
    "refc": _s("document", "reference.yaml reference_chord_m (sec. 4.1.3)"),
    "rho": _s("estimate", "sea-level ISA 1.225 kg/m^3: the document does not state the "
              "tunnel's air density (its analyses are at wind-tunnel conditions, sec. 4.1.3)"),
    "mach": _s("document", "low speed (wind tunnel, < 60 m/s)"),
    "wing_boxes": _s("document", "sec. 2.2.3: 24 spanwise x 10 chordwise"),
    "aileron_boxes": _s("document", "sec. 2.2.4: 10 spanwise x 6 chordwise"),
    "wing_outboard_strips": _s("estimate", "strips outboard of the aileron (24 in all)"),
    "ht_boxes": _s("estimate", "tailplane boxes ahead of the elevator, per side"),
    "vt_boxes": _s("estimate", "fin boxes ahead of the rudder"),
    "tail_surface_chord_boxes": _s("estimate", "elevator/rudder chordwise boxes"),
    "kfreqs": _s("derived", "k 0.01-1 around the range of interest 0.058-0.287 (sec. 4.1.3)"),
    "velocities": _s("estimate", "PK sweep 10-60 m/s, step 1 m/s (issue 5)"),
    "n_modes": _s("document", "sec. 4.1.3: the first 20 modes; tables 2.2/2.3 list 20"),
    "structural_damping": _s("document", "'gvt': SDAMP -> TABDMP1 (CRIT) of the measured "
                             "damping ratios, tables 3.1 (suspension) and 3.3/3.4 (the pod "
                             "configuration's GVT), held constant beyond the table; 'none': "
                             "g = 0"),
}


# --------------------------------------------------------------------------- data files


def data_path(name: str) -> Path:
    """Path of a data file shipped with the package (``flutterlab/examples/xdia/data``)."""
    p = Path(str(resources.files("flutterlab.examples.xdia").joinpath("data", name)))
    if not p.is_file():
        raise ModelError(f"X-DIA data file {name!r} is not in the package ({p})")
    return p


def load_reference() -> dict:
    """``data/reference.yaml``: the document's figures."""
    import yaml
    return yaml.safe_load(data_path("reference.yaml").read_text())


def load_gvt(config: str) -> dict[str, np.ndarray]:
    """The GVT modes of a pod configuration (tables 3.3 / 3.4) and the suspension modes (table
    3.1), from the packaged CSV files: ``{"freq_hz", "damping_ratio", "rigid_freq_hz",
    "rigid_damping_ratio"}`` (damping ratios as fractions, not percent)."""
    if config not in CONFIGS:
        raise ModelError(f"config must be one of {', '.join(CONFIGS)}, got {config!r}",
                         field="config")
    el = read_csv(GVT_FILES[config])
    rg = read_csv("gvt_rigid_modes.csv")
    return {"freq_hz": np.asarray(el["undamped_freq_hz"], float),
            "damping_ratio": np.asarray(el["damping_ratio_pct"], float) / 100.0,
            "rigid_freq_hz": np.asarray(rg["freq_hz"], float),
            "rigid_damping_ratio": np.asarray(rg["damping_ratio_pct"], float) / 100.0}


def read_csv(name: str) -> dict[str, list[str]]:
    """Columns of a packaged CSV file (``#`` lines are comments; first other line: header)."""
    import csv

    lines = [ln for ln in data_path(name).read_text().splitlines()
             if ln.strip() and not ln.lstrip().startswith("#")]
    rows = list(csv.reader(lines))
    if not rows:
        raise ModelError(f"X-DIA data file {name!r} holds no table")
    head, body = rows[0], rows[1:]
    return {h.strip(): [r[i].strip() if i < len(r) else "" for r in body]
            for i, h in enumerate(head)}


def _gvt_damping_table(config: str) -> tuple[np.ndarray, np.ndarray]:
    """TABDMP1 (CRIT) points: the measured damping ratios against frequency (tables 3.1 and
    3.3/3.4), flat beyond both ends (explicit end points at 0 and 1000 Hz)."""
    g = load_gvt(config)
    f = np.concatenate([g["rigid_freq_hz"], g["freq_hz"]])
    z = np.concatenate([g["rigid_damping_ratio"], g["damping_ratio"]])
    order = np.argsort(f)
    f, z = f[order], z[order]
    return np.concatenate([[0.0], f, [1000.0]]), np.concatenate([[z[0]], z, [z[-1]]])


def load_geometry_estimates() -> dict:
    """``data/geometry_estimates.yaml``: the planform estimates (assumptions)."""
    import yaml
    return yaml.safe_load(data_path("geometry_estimates.yaml").read_text())


# --------------------------------------------------------------------------- helpers


class _Ids:
    def __init__(self):
        self.next = {"bar": 10001, "mass": 20001, "spring": 30001, "rigid": 40001,
                     "spline": 50001}

    def __call__(self, kind: str) -> int:
        i = self.next[kind]
        self.next[kind] += 1
        return i


def _unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    n = np.linalg.norm(v)
    if n == 0:
        raise ModelError("zero-length direction in the X-DIA geometry")
    return v / n


def _frame(cid: int, origin, y_axis, x_hint) -> CoordSys:
    """Rectangular frame with y along ``y_axis``, x as close to ``x_hint`` as possible."""
    ey = _unit(y_axis)
    ex = _unit(np.asarray(x_hint, float) - np.dot(x_hint, ey) * ey)
    ez = np.cross(ex, ey)
    return CoordSys(cid, "R", np.asarray(origin, float), np.column_stack([ex, ey, ez]))


def _bar_property(model: Model, pid: int, mid: int, E: float, nu: float, A: float, EI1: float,
                  EI2: float, GJ: float, nsm: float = 0.0) -> None:
    G = E / (2 * (1 + nu))
    model.add_property(Pbar(pid, mid, A=A, I1=EI1 / E, I2=EI2 / E, J=GJ / G, nsm=nsm))


def _stick(model: Model, ids: _Ids, gids, points, pid: int, v) -> None:
    for gid, xyz in zip(gids, points, strict=True):
        model.add_grid(gid, xyz)
    for a, b in zip(gids[:-1], gids[1:], strict=True):
        model.add_element(Cbar(ids("bar"), pid, a, b, x=np.asarray(v, float)))


def _rbe2(model: Model, ids: _Ids, gn: int, gm, cm: str = "123456") -> None:
    model.add_rigid(Rbe2(ids("rigid"), gn, cm, tuple(int(g) for g in gm)))


def _conm2(model: Model, ids: _Ids, nid: int, mass: float, at=None, inertia=(0.0,) * 6) -> None:
    """CONM2 on grid ``nid``; ``at`` = basic position of the CG (offset from the grid)."""
    X = np.zeros(3) if at is None else np.asarray(at, float) - model.grid_xyz_basic(nid)
    model.add_mass(Conm2(ids("mass"), nid, 0, float(mass), X, np.asarray(inertia, float)))


def _block_inertia(m: float, lx: float, ly: float, lz: float) -> tuple:
    """CONM2 I11..I33 of a uniform block with edge lengths lx, ly, lz (basic axes)."""
    return (m * (ly**2 + lz**2) / 12, 0.0, m * (lx**2 + lz**2) / 12, 0.0, 0.0,
            m * (lx**2 + ly**2) / 12)


# --------------------------------------------------------------------------- planforms


@dataclass
class _Planform:
    """A straight-tapered lifting surface: leading edge, chord and the stick line."""

    le0: np.ndarray          # leading edge at eta = 0
    le1: np.ndarray          # leading edge at eta = span
    c0: float
    c1: float
    span: float
    spar_fraction: float

    def le(self, eta):
        t = np.asarray(eta, float)[..., None] / self.span
        return self.le0 + t * (self.le1 - self.le0)

    def chord(self, eta):
        return self.c0 + (self.c1 - self.c0) * np.asarray(eta, float) / self.span

    def at(self, eta, frac):
        """Point at chord fraction ``frac`` (streamwise, +x) of station ``eta``."""
        return self.le(eta) + (np.asarray(frac, float) * self.chord(eta))[..., None] * \
            np.array([1.0, 0.0, 0.0])

    def spar(self, eta):
        return self.at(eta, self.spar_fraction)


def _wing_planform(p: XdiaParams, side: int) -> _Planform:
    """Wing planform of one side (side = +1 right, -1 left); eta = |y|."""
    t_sw = np.tan(np.radians(p.spar_sweep_deg))
    t_di = np.tan(np.radians(p.dihedral_deg))

    def le(eta):
        c = p.root_chord + (p.tip_chord - p.root_chord) * eta / p.semi_span
        x = p.wing_root_x + (eta - p.wing_root_y) * t_sw - p.spar_chord_fraction * c
        return np.array([x, side * eta, (eta - p.wing_root_y) * t_di])

    return _Planform(le(0.0), le(p.semi_span), p.root_chord, p.tip_chord, p.semi_span,
                     p.spar_chord_fraction)


def _ht_planform(p: XdiaParams, side: int) -> _Planform:
    x0, _, z0 = p.ht_root_le
    tq = np.tan(np.radians(p.ht_qc_sweep_deg))
    b = p.ht_semi_span
    le0 = np.array([x0, 0.0, z0])
    xle1 = x0 + 0.25 * p.ht_root_chord + b * tq - 0.25 * p.ht_tip_chord
    return _Planform(le0, np.array([xle1, side * b, z0]), p.ht_root_chord, p.ht_tip_chord, b,
                     p.tail_spar_chord_fraction)


def _vt_planform(p: XdiaParams) -> _Planform:
    """Fin: eta = height above the fin root (table 3.2 root station, up to the tailplane
    plane); its tip quarter chord lies ``fin_tip_qc_offset`` ahead of the tailplane root's."""
    x0, y0, z0 = p.vt_root_le
    h = p.ht_root_le[2] - z0
    if h <= 0:
        raise ModelError("the tailplane root must lie above the fin root",
                         field="ht_root_le")
    xle1 = p.ht_root_le[0] + 0.25 * (p.ht_root_chord - p.vt_tip_chord) - p.fin_tip_qc_offset
    return _Planform(np.array([x0, y0, z0]), np.array([xle1, y0, z0 + h]), p.vt_root_chord,
                     p.vt_tip_chord, h, p.tail_spar_chord_fraction)


# --------------------------------------------------------------------------- validation


def _check(p: XdiaParams, config: str) -> None:
    if config not in CONFIGS:
        raise ModelError(f"config must be one of {', '.join(CONFIGS)}, got {config!r}",
                         field="config")
    positive = ["semi_span", "root_chord", "tip_chord", "half_wing_mass", "spar_E",
                "spar_density", "spar_area", "EI_flap", "EI_chord", "GJ", "aileron_mass",
                "hinge_stiffness", "sliding_mass", "slide_travel", "bolt_stiffness",
                "bolt_spacing", "vt_root_chord", "vt_tip_chord", "ht_semi_span", "ht_root_chord",
                "ht_tip_chord", "vt_mass", "ht_half_mass", "elevator_mass", "rudder_mass",
                "vt_EI_lateral", "vt_EI_chord", "vt_GJ", "ht_EI_flap", "ht_EI_chord", "ht_GJ",
                "tail_E", "tail_spar_area", "fuselage_E", "fuselage_I", "fuselage_J",
                "fuselage_A", "fuselage_station", "total_mass", "refc", "rho"]
    for name in positive:
        v = getattr(p, name)
        if not (isinstance(v, int | float) and np.isfinite(v) and v > 0):
            raise ModelError(f"must be a finite positive number, got {v!r}", field=name)
    nonneg = ["spar_nsm", "aileron_actuator_mass", "tail_actuator_mass", "mach",
              "fuselage_lateral_spread", "pod_dy"]
    for name in nonneg:
        v = getattr(p, name)
        if not (isinstance(v, int | float) and np.isfinite(v) and v >= 0):
            raise ModelError(f"must be a finite number >= 0, got {v!r}", field=name)
    if not p.mach < 1.0:
        raise ModelError("the DLM is subsonic: mach must be < 1", field="mach")
    if p.structural_damping not in ("gvt", "none"):
        raise ModelError(f"structural_damping must be 'gvt' or 'none', got "
                         f"{p.structural_damping!r}", field="structural_damping")
    if p.wing_fidelity not in ("stick", "shell"):
        raise ModelError(f"wing_fidelity must be 'stick' or 'shell', got {p.wing_fidelity!r}",
                         field="wing_fidelity")
    if p.clamp not in ("solid", "rigid"):
        raise ModelError(f"clamp must be 'solid' or 'rigid', got {p.clamp!r}", field="clamp")
    if p.shell_splines not in ("surface", "beam"):
        raise ModelError(f"shell_splines must be 'surface' or 'beam', got {p.shell_splines!r}",
                         field="shell_splines")
    if p.fuselage_balance not in ("distributed", "lumped"):
        raise ModelError(f"fuselage_balance must be 'distributed' or 'lumped', got "
                         f"{p.fuselage_balance!r}", field="fuselage_balance")
    if not (isinstance(p.clamp_E, int | float) and np.isfinite(p.clamp_E) and p.clamp_E > 0):
        raise ModelError(f"must be a finite positive number, got {p.clamp_E!r}", field="clamp_E")
    if not p.wing_root_y < p.semi_span:
        raise ModelError("the wing root station must lie inboard of the tip", field="semi_span")
    a0, a1 = p.aileron_span
    if not 0.0 < a0 < a1 < 1.0:
        raise ModelError(f"aileron_span must satisfy 0 < start < end < 1, got {p.aileron_span}",
                         field="aileron_span")
    for name in ("spar_chord_fraction", "aileron_chord_fraction", "sector_cg_chord",
                 "tail_spar_chord_fraction", "elevator_chord_fraction", "rudder_chord_fraction",
                 "aileron_cg_fraction", "sector_gyration_chord", "tail_sector_cg_chord"):
        v = getattr(p, name)
        if not (isinstance(v, int | float) and 0.0 < v < 1.0):
            raise ModelError(f"must be a chord fraction in (0, 1), got {v!r}", field=name)
    if not p.spar_chord_fraction < 1.0 - p.aileron_chord_fraction:
        raise ModelError("the spar must lie ahead of the aileron hinge",
                         field="spar_chord_fraction")
    for name in ("pod_length", "pod_diameter", "pod_nose_length"):
        if not (isinstance(getattr(p, name), int | float) and getattr(p, name) > 0):
            raise ModelError("must be a positive number", field=name)
    if p.pod_aero not in ("on", "off"):
        raise ModelError(f"pod_aero must be 'on' or 'off', got {p.pod_aero!r}", field="pod_aero")
    if p.pod_interference_method not in ("nastran", "tube"):
        raise ModelError(f"pod_interference_method must be 'nastran' or 'tube', got "
                         f"{p.pod_interference_method!r}", field="pod_interference_method")
    if not (isinstance(p.pod_interference_scale, int | float)
            and 0.0 <= p.pod_interference_scale <= 1.0):
        raise ModelError("must be a number in [0, 1] (the tube radius / the pod's radius)",
                         field="pod_interference_scale")
    if not (isinstance(p.pod_body_elements, int) and p.pod_body_elements >= 2):
        raise ModelError("must be an integer >= 2", field="pod_body_elements")
    if not 2 * p.pod_nose_length <= p.pod_length:
        raise ModelError("the pod's nose and tail (2 x pod_nose_length) must fit in pod_length",
                         field="pod_nose_length")
    if len(p.pod_lumps) != 4 or any(len(q) != 2 or q[1] <= 0 for q in p.pod_lumps):
        raise ModelError("pod_lumps must hold 4 (x offset, mass > 0) pairs (sec. 2.2.5: 4 "
                         "lumped masses)", field="pod_lumps")
    if len(p.suspension_hz) != 6 or any(not (f > 0) for f in p.suspension_hz):
        raise ModelError("suspension_hz must hold 6 positive frequencies (x, y, z, roll, "
                         "pitch, yaw)", field="suspension_hz")
    for name in ("n_spar_elements", "n_sectors", "n_vt_elements", "n_ht_elements", "n_modes",
                 "wing_outboard_strips", "tail_surface_chord_boxes"):
        v = getattr(p, name)
        if not (isinstance(v, int) and v >= 1):
            raise ModelError(f"must be an integer >= 1, got {v!r}", field=name)
    ns, nc = p.wing_boxes
    na, nca = p.aileron_boxes
    if not (ns > na + p.wing_outboard_strips and nc >= 1 and nca >= 1):
        raise ModelError("wing_boxes spanwise must exceed the aileron and outboard strips",
                         field="wing_boxes")
    for name, (a, b) in (("wing_boxes", p.wing_boxes), ("aileron_boxes", p.aileron_boxes),
                         ("ht_boxes", p.ht_boxes), ("vt_boxes", p.vt_boxes)):
        if not (isinstance(a, int) and isinstance(b, int) and a >= 1 and b >= 1
                and a * b < 1000 and a * p.tail_surface_chord_boxes < 1000):
            raise ModelError("box counts must be integers >= 1 with fewer than 1000 boxes per "
                             "panel (box id scheme)", field=name)
    for name, top in (("n_vt_elements", 19), ("n_ht_elements", 19), ("n_spar_elements", 26)):
        if getattr(p, name) > top:
            raise ModelError(f"at most {top} (grid id scheme)", field=name)
    if p.wing_fidelity == "shell" and p.shell_splines == "surface" and p.n_sectors > 12:
        raise ModelError("at most 12 with the shell level's surface splines (grid id scheme: "
                         "5 spline nodes per sector)", field="n_sectors")
    c = np.asarray(p.cg, float)
    inertia = np.asarray(p.inertia_cg, float)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise ModelError("cg must be 3 finite numbers", field="cg")
    if inertia.shape != (3, 3) or not np.allclose(inertia, inertia.T) or \
            np.any(np.linalg.eigvalsh(inertia) <= 0):
        raise ModelError("inertia_cg must be a symmetric positive definite 3x3 matrix",
                         field="inertia_cg")
    fx0, fx1 = p.fuselage_x
    if not (fx0 < p.cg[0] < fx1 and fx0 < p.wing_root_x < fx1 and fx0 < p.vt_root_le[0] < fx1):
        raise ModelError("the fuselage must span the CG, the wing root and the fin root",
                         field="fuselage_x")
    k = np.asarray(p.kfreqs, float)
    if k.size < 2 or np.any(k <= 0) or np.any(np.diff(k) <= 0):
        raise ModelError("kfreqs must be > 0 and increasing", field="kfreqs")
    v0, v1, dv = p.velocities
    if not (0 < v0 < v1 and dv > 0):
        raise ModelError("velocities must be (start > 0, stop > start, step > 0)",
                         field="velocities")


# --------------------------------------------------------------------------- components


@dataclass
class _Side:
    """What the wing builder of one side hands to the pod, aileron, sensor and aero parts."""

    side: int
    name: str
    planform: _Planform
    eta: np.ndarray                 # spar stations (|y|)
    spar: list[int]                 # spar grid ids, root -> tip
    spline_grids: list[int] = field(default_factory=list)
    # shell level: the spar's shell rings (grid ids, root -> tip) and their stations |y|
    rings: list[list[int]] = field(default_factory=list)
    ring_eta: list[float] = field(default_factory=list)
    # shell level with surface splines: per sector (|y| from, |y| to, its 5 spline nodes), and
    # the centreline nodes (RBE2 on the fuselage) of the boxes that cross the fuselage
    sectors: list[tuple[float, float, tuple[int, ...]]] = field(default_factory=list)
    centreline: tuple[int, ...] = ()
    # grids and components the builder ties to the fuselage beam grid by an RBE2 (None: the
    # root station grid, 123456); the solid clamp's fuselage-side end section (123)
    root: tuple[tuple[int, ...], str] | None = None

    def nearest(self, eta: float) -> int:
        return self.spar[int(np.argmin(np.abs(self.eta - eta)))]


def _wing_stations(p: XdiaParams) -> np.ndarray:
    """Spar stations |y|: uniform from the root station to the tip, with the uniform station
    nearest to each aileron end moved onto it (or the end inserted when none is near)."""
    r, b = p.wing_root_y, p.semi_span
    eta = np.linspace(r, b, p.n_spar_elements + 1)
    h = (b - r) / p.n_spar_elements
    for f in p.aileron_span:
        e = r + f * (b - r)
        j = int(np.argmin(np.abs(eta - e)))
        if abs(eta[j] - e) < 0.5 * h and 0 < j < eta.size - 1:
            eta[j] = e
        else:
            eta = np.sort(np.append(eta, e))
    return eta


def _wing_spar(model: Model, ids: _Ids, p: XdiaParams, side: int, base: int) -> _Side:
    """The wing's structural spar.  Fidelity level 1 (``'stick'``): a CBAR on the elastic
    axis (sec. 2.2.2).  Level 2 (``'shell'``: the omega section in CQUAD4s, sec. 4.1.1, see
    :func:`_shell_spar`) returns the same :class:`_Side` interface: one grid per station on
    the spar axis (same ids and positions as the stick's) to which the pods, ailerons, sensors,
    sectors and spline grids attach."""
    if p.wing_fidelity == "shell":
        return _shell_spar(model, ids, p, side, base)
    pf = _wing_planform(p, side)
    eta = _wing_stations(p)
    gids = [base + i for i in range(eta.size)]
    if len(gids) > 29:
        raise ModelError("too many spar stations for the id scheme (n_spar_elements <= 26)",
                         field="n_spar_elements")
    _stick(model, ids, gids, pf.spar(eta), pid=2, v=(0.0, 0.0, 1.0))
    return _Side(side, "right" if side > 0 else "left", pf, eta, gids)


#: omega-section spar of the second fidelity level (sec. 4.1.1, fig. 4.2).  The document
#: gives the wall thicknesses (fig. 4.2: upper web 3.2, vertical webs 3.6, side flanges 3.6 mm,
#: fittings included; read from reference.yaml ``model.wing_spar.fem_thickness_mm``) but not
#: the section's widths and heights: the mid-surface dimensions are the XdiaParams fields
#: ``spar_web_width`` / ``spar_web_height`` (tuned to table 4.5 modes 5-7) and
#: ``spar_flange_width`` (estimate): 15.5 / 12 / 5 mm give EI 297 N m^2, St Venant GJ 18.9 N m^2
#: and an area of 1.72e-4 m^2, below the stick's spar_area (the rest of the stick's spar mass
#: goes to PSHELL NSM).  ``n_sub``: CQUAD4 rings per spar element (a modelling choice).
SHELL_SPAR = {"n_sub": 3}
#: PSHELL ids of the spar parts (one per part, the design variables of sec. 4.2: upper web,
#: vertical webs, side flanges)
SHELL_PIDS = {"upper_web": 5, "vertical_webs": 6, "side_flanges": 7}


def _shell_thicknesses() -> dict[str, float]:
    """Spar wall thicknesses in m (fig. 4.2 via reference.yaml, fittings included)."""
    t = load_reference()["model"]["wing_spar"]["fem_thickness_mm"]
    return {k: float(t[k]) * 1e-3 for k in SHELL_PIDS}


def _shell_section(p: XdiaParams) -> tuple[np.ndarray, list[str], float]:
    """Ring of the omega section in section coordinates (c chordwise, n normal to the wing
    plane, origin at the section's centroid): 9 mid-surface points from the leading-edge flange
    tip to the trailing-edge flange tip, the part of each of the 8 segments, and the spar's
    structural area."""
    for name in ("spar_web_width", "spar_web_height", "spar_flange_width"):
        v = getattr(p, name)
        if not (isinstance(v, int | float) and np.isfinite(v) and v > 0):
            raise ModelError(f"must be a finite positive number, got {v!r}", field=name)
    b, h, f = p.spar_web_width, p.spar_web_height, p.spar_flange_width
    t = _shell_thicknesses()
    area = t["upper_web"] * b + 2 * t["vertical_webs"] * h + 2 * t["side_flanges"] * f
    zb = (t["upper_web"] * b * h + t["vertical_webs"] * h * h) / area   # centroid above flanges
    cn = np.array([(-b / 2 - f, 0.0), (-b / 2, 0.0), (-b / 2, h / 2), (-b / 2, h), (0.0, h),
                   (b / 2, h), (b / 2, h / 2), (b / 2, 0.0), (b / 2 + f, 0.0)])
    cn[:, 1] -= zb
    parts = ["side_flanges", "vertical_webs", "vertical_webs", "upper_web", "upper_web",
             "vertical_webs", "vertical_webs", "side_flanges"]
    return cn, parts, area


def _shell_frame(pf: _Planform, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Section frame of the shell spar: ``es`` along the (straight) axis root -> tip, ``ec``
    chordwise in the wing plane, ``en`` normal to it (up)."""
    pts = pf.spar(eta)
    es = _unit(pts[-1] - pts[0])
    ec = _unit(np.array([1.0, 0.0, 0.0]) - es[0] * es)
    en = np.cross(ec, es)
    if en[2] < 0:
        en = -en
    return es, ec, en


def _shell_rings(eta: np.ndarray) -> tuple[list[float], list[int]]:
    """Stations |y| of the shell spar's rings (``n_sub`` per spar element) and the ring index
    of each spar station."""
    nsub = int(SHELL_SPAR["n_sub"])
    ring_eta = [float(eta[0])]
    station_ring = [0]
    for e0, e1 in zip(eta[:-1], eta[1:], strict=True):
        ring_eta += [float(e0 + (e1 - e0) * k / nsub) for k in range(1, nsub + 1)]
        station_ring.append(len(ring_eta) - 1)
    return ring_eta, station_ring


def _shell_spar(model: Model, ids: _Ids, p: XdiaParams, side: int, base: int) -> _Side:
    """Second fidelity level (sec. 4.1.1, fig. 4.2): the omega (open) section spar in CQUAD4s,
    one PSHELL per part (:data:`SHELL_PIDS`), on the stick's swept axis and span, the section
    normal to the axis and centred on it (centroid on the axis).

    Grids: the stick's station grids ``base + i`` (same ids and positions); shell grids
    3000 + 9 j + k (right; left +1000), ring j, point k.  CQUAD4 ids 60001+ (right), 65001+
    (left).  Links: with ``p.clamp == "solid"`` (the default) the spar's root is held by the
    solid semi-clamp of sec. 4.1.1 (:func:`_solid_clamp`: the spar continues inboard of the
    root station into the clamp's insert, glued to it; the clamp's end section is an RBE2 on
    the fuselage beam), and the root station grid is an RBE3 reference grid as the other
    stations; with ``"rigid"`` the root section is an RBE2 on the root station grid, which the
    builder ties to the fuselage (RBE2): the wing is clamped rigidly at the root station.  The
    tip section is an RBE2 on the tip station grid (the "rigid section" the pod bolts act on,
    sec. 4.1.1); every other station grid is an RBE3 reference grid (123456) on the ring's
    translations (sec. 4.1.1: RBE3, not RBE2, so that the shell's drilling rotations are not
    used).  Mass: shells of density spar_density plus a uniform PSHELL NSM carry the stick's
    spar mass (spar_area * spar_density + spar_nsm per length); the section's centroid is on
    the axis, so the mass, CG and everything the builder closes on them stay as the stick
    model's (the solid clamp and the spar's part in its insert are massless, see
    :func:`_solid_clamp`).
    """
    pf = _wing_planform(p, side)
    eta = _wing_stations(p)
    gids = [base + i for i in range(eta.size)]
    if len(gids) > 29:
        raise ModelError("too many spar stations for the id scheme (n_spar_elements <= 26)",
                         field="n_spar_elements")
    cn, parts, area = _shell_section(p)
    t = _shell_thicknesses()
    perimeter = float(np.sum(np.linalg.norm(np.diff(cn, axis=0), axis=1)))
    nsm_len = p.spar_area * p.spar_density + p.spar_nsm - area * p.spar_density
    if nsm_len < 0:
        raise ModelError(f"the shell spar ({area * p.spar_density:.4f} kg/m) outweighs the "
                         f"stick's spar mass per length", field="spar_area")
    nsm = nsm_len / perimeter
    for part, pid in SHELL_PIDS.items():
        if pid not in model.properties:
            model.add_property(Pshell(pid, 1, t[part], 1, 1.0, None, nsm=nsm,
                                      source=f"X-DIA spar {part} (fig. 4.2)"))
    # section frame: s along the axis, c chordwise in the wing plane, n normal (up)
    pts = pf.spar(eta)
    es, ec, en = _shell_frame(pf, eta)
    # rings: n_sub per spar element, the station rings on the station grids
    ring_eta, station_ring = _shell_rings(eta)
    npt = cn.shape[0]
    g0 = 3000 if side > 0 else 4000
    if len(ring_eta) * npt > 1000:
        raise ModelError("too many shell spar grids for the id scheme", field="n_spar_elements")
    rings = []
    for j, e in enumerate(ring_eta):
        c = pf.spar(e)
        ring = [g0 + npt * j + k for k in range(npt)]
        for g, (x, z) in zip(ring, cn, strict=True):
            model.add_grid(g, c + x * ec + z * en)
        rings.append(ring)
    eid = 60001 if side > 0 else 65001
    for ra, rb in zip(rings[:-1], rings[1:], strict=True):
        for k, part in enumerate(parts):
            # node order: normal = (outward along the section) consistent on both wings
            model.add_element(Cshell(eid, SHELL_PIDS[part], (ra[k], ra[k + 1], rb[k + 1], rb[k])))
            eid += 1
    # station grids and their links
    solid = p.clamp == "solid"
    for i, (g, xyz) in enumerate(zip(gids, pts, strict=True)):
        model.add_grid(g, xyz)
        ring = rings[station_ring[i]]
        if i == len(gids) - 1 or (i == 0 and not solid):
            _rbe2(model, ids, g, ring)
        else:
            model.add_rigid(Rbe3(ids("rigid"), g, "123456", [(1.0, "123", tuple(ring))]))
    s = _Side(side, "right" if side > 0 else "left", pf, eta, gids, rings=rings,
              ring_eta=ring_eta)
    if solid:
        s.root = (_solid_clamp(model, p, side, rings, eid), "123")
    return s


#: solid semi-clamp of the shell level (sec. 4.1.1): MAT1 / PSOLID ids of the clamp, the
#: massless MAT1 and PSHELLs (:data:`SHELL_PIDS` + 10) of the spar's part in the insert, the
#: first clamp grid id (right; left +1000), first CHEXA id and first glue CELAS2 id (right;
#: left +5000)
CLAMP_IDS = {"mat": 4, "pid": 8, "insert_mat": 5, "insert_pid_offset": 10, "grid": 5000,
             "chexa": 70001, "glue": 80001}


def _clamp_estimates() -> dict[str, float]:
    """The clamp's dimensions and constants (``data/clamp_estimates.yaml``, all estimates)."""
    import yaml
    c = yaml.safe_load(data_path("clamp_estimates.yaml").read_text())["clamp"]
    return {k: float(c[k]["value"]) for k in ("wall_thickness", "insert_length", "inner_end_y",
                                              "body_element_length", "density",
                                              "glue_stiffness")}


@dataclass(frozen=True)
class _ClampMesh:
    """CHEXA mesh of one semi-clamp in the basic frame: grid positions ``xyz`` (n, 3),
    connectivity ``hexa`` (e, 8, indices into ``xyz``, NASTRAN order with a positive
    Jacobian), the fuselage-side end section ``end`` (indices); ``insert_s``: the axial
    positions (from the spar's root station, < 0 inboard) of the insert's planes, from its
    inboard end to the root station, and ``glue``: for each of them the indices of the grids
    at the spar section's 9 points (:func:`_shell_section`).  ``origin`` and ``frame`` (es,
    ec, en): the root station and the section frame (:func:`_shell_frame`)."""

    xyz: np.ndarray
    hexa: np.ndarray
    end: np.ndarray
    insert_s: np.ndarray
    glue: tuple[np.ndarray, ...]
    origin: np.ndarray
    frame: tuple[np.ndarray, np.ndarray, np.ndarray]


def _clamp_mesh(p: XdiaParams, side: int) -> _ClampMesh:
    """Geometry of the semi-clamp (estimates of ``data/clamp_estimates.yaml``).

    In the spar's section frame (:func:`_shell_frame`: s along the axis from the root
    station, c and n as :func:`_shell_section`) the clamp is a straight block along the spar
    axis, from its fuselage-side end section (centre at ``|y| = inner_end_y``, the fuselage
    beam's side) to the wing's root station (s = 0, where the sectors and the free spar
    begin, as the stick model's clamp).  Its section is the spar section's envelope
    (mid-surface of the flange tips, skin of the flanges and of the upper web) plus
    ``wall_thickness`` all round.  The section mesh (6 x 4 CHEXA) has the omega's 9
    mid-surface points as grids; the outboard ``insert_length`` holds the spar's end (the
    spar continues inboard of the root station into the clamp) in planes at about the spar's
    ring pitch: the spar's mid-surface lies on inner faces of the block, the insert (inside
    the omega) and the clamp (round it) both glued to it, as the document's insert and GLUE
    (sec. 4.1.1).  Inboard of the insert the block is solid, in layers of at most
    ``body_element_length``.
    """
    d = _clamp_estimates()
    tw, L_ins = d["wall_thickness"], d["insert_length"]
    if not (tw > 0 and L_ins > 0 and d["body_element_length"] > 0):
        raise ModelError("the clamp's wall_thickness, insert_length and body_element_length "
                         "must be positive (clamp_estimates.yaml)", field="clamp")
    pf = _wing_planform(p, side)
    eta = _wing_stations(p)
    es, ec, en = _shell_frame(pf, eta)
    origin = pf.spar(eta[0])
    cn, _parts, _area = _shell_section(p)
    t = _shell_thicknesses()
    cu, nu_ = np.unique(cn[:, 0]), np.unique(cn[:, 1])
    c_lines = np.concatenate([[cu[0] - tw], cu, [cu[-1] + tw]])
    n_lines = np.concatenate([[nu_[0] - 0.5 * t["side_flanges"] - tw], nu_,
                              [nu_[-1] + 0.5 * t["upper_web"] + tw]])
    # planes along the axis: the body from the fuselage side, the insert at the ring pitch
    ring_eta, _ = _shell_rings(eta)
    pitch = float((pf.spar(ring_eta[1]) - origin) @ es)
    L_tot = (p.wing_root_y - d["inner_end_y"]) / abs(float(es[1]))
    L_body = L_tot - L_ins
    if not L_body > 0:
        raise ModelError(f"the clamp (inner end |y| = {d['inner_end_y']} m, wing root station "
                         f"{p.wing_root_y} m: {L_tot:.4f} m along the spar) must be longer than "
                         f"its insert ({L_ins} m)", field="clamp")
    nb = int(np.ceil(L_body / d["body_element_length"] - 1e-9))
    ni = int(np.ceil(L_ins / pitch - 1e-9))
    insert_s = np.linspace(-L_ins, 0.0, ni + 1)
    s_planes = np.concatenate([np.linspace(-L_tot, -L_ins, nb + 1)[:-1], insert_s])
    ns, nc, nn = s_planes.size, c_lines.size, n_lines.size
    S, C, N = np.meshgrid(s_planes, c_lines, n_lines, indexing="ij")
    xyz = origin + S[..., None] * es + C[..., None] * ec + N[..., None] * en
    xyz = xyz.reshape(-1, 3)

    def idx(i, j, k):
        return (np.asarray(i) * nc + np.asarray(j)) * nn + np.asarray(k)

    i, j, k = np.meshgrid(np.arange(ns - 1), np.arange(nc - 1), np.arange(nn - 1),
                          indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    face = [(0, 0), (1, 0), (1, 1), (0, 1)]          # (c, n) steps, counter-clockwise in c-n
    if np.dot(np.cross(ec, en), es) < 0:             # G5-G8 on the +s side: positive det J
        face = face[::-1]
    hexa = np.column_stack([idx(i + di, j + dj, k + dk) for di in (0, 1) for dj, dk in face])
    end = idx(0, *np.meshgrid(np.arange(nc), np.arange(nn), indexing="ij")).ravel()
    jc = np.searchsorted(c_lines, cn[:, 0])
    kn = np.searchsorted(n_lines, cn[:, 1])
    glue = tuple(idx(nb + m, jc, kn) for m in range(insert_s.size))
    return _ClampMesh(xyz, hexa, end, insert_s, glue, origin, (es, ec, en))


def _add_clamp(model: Model, p: XdiaParams, side: int, rho: float) -> tuple[_ClampMesh,
                                                                              np.ndarray]:
    """The semi-clamp's MAT1 (``clamp_E``, ``spar_nu``, density ``rho``), PSOLID, grids (PS
    456: a solid grid has no rotational stiffness, and the model runs without AUTOSPC) and
    CHEXAs; returns the mesh and the grid ids of its points."""
    ci = CLAMP_IDS
    if ci["mat"] not in model.materials:
        model.add_material(Mat1(ci["mat"], p.clamp_E, None, p.spar_nu, rho=rho,
                                source="X-DIA clamp (sec. 4.1.1, 4.2: aluminium 72 GPa)"))
        model.add_property(Psolid(ci["pid"], ci["mat"], source="X-DIA clamp (sec. 4.1.1)"))
    mesh = _clamp_mesh(p, side)
    off = 0 if side > 0 else 1000
    if mesh.xyz.shape[0] > 1000:
        raise ModelError("too many clamp grids for the id scheme (body_element_length too "
                         "small)", field="clamp")
    gid = ci["grid"] + off + np.arange(mesh.xyz.shape[0])
    for g, xyz in zip(gid, mesh.xyz, strict=True):
        model.add_grid(int(g), xyz, ps="456")
    eid0 = ci["chexa"] + 5 * off
    for e, nodes in enumerate(gid[mesh.hexa]):
        model.add_element(Csolid(eid0 + e, ci["pid"], tuple(int(g) for g in nodes)))
    return mesh, gid


def _solid_clamp(model: Model, p: XdiaParams, side: int, rings: list[list[int]],
                 eid: int) -> tuple[int, ...]:
    """The shell level's wing-fuselage clamp (sec. 4.1.1 "Clamp", table 4.1): a CHEXA
    semi-clamp (:func:`_clamp_mesh`) per wing, the spar's end in its insert, and the glue;
    returns the clamp's fuselage-side end-section grids, which the builder makes dependent
    (123) of an RBE2 on the fuselage beam grid at the wing root (sec. 4.1.1: "a rigid
    connection between the nodes of the end section of the clamp, dependent nodes in the RBE2
    card, and a node of the beam").

    The spar continues inboard of the root station (ring 0 of ``rings``) over the insert:
    rings of the same section (grid ids after the spar's rings), CQUAD4s from ``eid`` on
    massless copies of the spar's PSHELLs (ids :data:`SHELL_PIDS` + 10, MAT1 RHO 0, no NSM:
    the stick model has no spar there, and its mass is in the fuselage balance).  The
    clamp-spar joint (GLUE along the entire insert in the document, an elastic connection of
    the two surfaces with MSC's default stiffness) is not a flutterlab card; it stands here
    as coincident-grid CELAS2 springs, one per translation, between each grid of the spar's
    rings in the insert (the root station's ring included) and the clamp grid at the same
    point (``glue_stiffness``, geometry_estimates.yaml): an elastic tie of the surfaces as
    GLUE, ~40 times the spar wall's membrane stiffness per grid, that ties translations only
    and leaves the shells' rotations free, as a surface contact does.  Ids:
    :data:`CLAMP_IDS`.

    Mass: the clamp is massless (MAT1 RHO 0): its mass stays in the fuselage balance masses
    of :func:`_balance`, where the stick and rigid-clamp models carry it, so the model's mass,
    CG and inertia are exactly the stick's; its first modes (above 1 kHz, table 4.1) are far
    above the wing's, so at the modes of interest it moves as a spring between the fuselage
    and the spar and its own mass acts only through the rigid-body inertia, which the
    balance closes.  The clamp alone with its density: :func:`build_xdia_clamp`.
    """
    mesh, gid = _add_clamp(model, p, side, rho=0.0)
    ci = CLAMP_IDS
    cn, parts, _area = _shell_section(p)
    t = _shell_thicknesses()
    if ci["insert_mat"] not in model.materials:
        model.add_material(Mat1(ci["insert_mat"], p.spar_E, None, p.spar_nu, rho=0.0,
                                source="X-DIA spar in the clamp's insert (massless)"))
        for part, pid in SHELL_PIDS.items():
            model.add_property(Pshell(pid + ci["insert_pid_offset"], ci["insert_mat"], t[part],
                                      ci["insert_mat"], 1.0, None, nsm=0.0,
                                      source=f"X-DIA spar {part} in the clamp's insert"))
    npt = cn.shape[0]
    g0 = rings[0][0]
    n0 = len(rings)
    es, ec, en = mesh.frame
    if (n0 + mesh.insert_s.size - 1) * npt > 1000:
        raise ModelError("too many shell spar grids for the id scheme", field="n_spar_elements")
    ins = []
    for m, s_m in enumerate(mesh.insert_s[:-1]):
        ring = [g0 + npt * (n0 + m) + k for k in range(npt)]
        for g, (x, z) in zip(ring, cn, strict=True):
            model.add_grid(g, mesh.origin + s_m * es + x * ec + z * en)
        ins.append(ring)
    ins.append(rings[0])
    for ra, rb in zip(ins[:-1], ins[1:], strict=True):
        for k, part in enumerate(parts):
            model.add_element(Cshell(eid, SHELL_PIDS[part] + ci["insert_pid_offset"],
                                     (ra[k], ra[k + 1], rb[k + 1], rb[k])))
            eid += 1
    k_glue = _clamp_estimates()["glue_stiffness"]
    e = ci["glue"] + (0 if side > 0 else 5000)
    for ring, pts in zip(ins, mesh.glue, strict=True):
        for g_spar, g_clamp in zip(ring, gid[pts], strict=True):
            for comp in (1, 2, 3):
                model.add_element(Celas(e, k_glue, int(g_spar), comp, int(g_clamp), comp,
                                        source="X-DIA clamp GLUE (sec. 4.1.1)"))
                e += 1
    return tuple(int(g) for g in gid[mesh.end])


def build_xdia_clamp(params: XdiaParams | None = None, *, support: str = "free") -> Model:
    """The right semi-clamp of the shell level alone, with its density, for the document's
    clamp modal test (sec. 4.1.1, table 4.1: "the modal analysis is performed on the half
    model, on the semi-clamp"; first frequency 1431 Hz with mesh 1, 1119 Hz with mesh 4).

    Parameters
    ----------
    params : XdiaParams, optional
        Model parameters (the clamp's modulus ``clamp_E`` and the spar geometry it holds).
    support : {"free", "fuselage"}
        ``"free"``: free-free, as the clamp "extracted from the CAD model" (the document names
        no constraint; the first six modes are rigid); ``"fuselage"``: the fuselage-side end
        section fixed (SPC1 123, set 1), as it is mounted.

    Returns
    -------
    Model
        Grids, CHEXA / PSOLID / MAT1 of :func:`_clamp_mesh` (density ``clamp_estimates.yaml``
        ``clamp.density``; without the spar), EIGRL 10 (12 roots) and one subcase.
    """
    p = XdiaParams() if params is None else params
    if not isinstance(p, XdiaParams):
        raise ModelError(f"params must be XdiaParams, got {type(p).__name__}", field="params")
    if support not in ("free", "fuselage"):
        raise ModelError(f"support must be 'free' or 'fuselage', got {support!r}",
                         field="support")
    _check(p, "backward")
    model = Model(source=f"flutterlab.examples.xdia semi-clamp ({support})")
    mesh, gid = _add_clamp(model, p, +1, rho=_clamp_estimates()["density"])
    spc = None
    if support == "fuselage":
        model.add_spc(1, gid[mesh.end], "123")
        spc = 1
    model.params["AUTOSPC"] = "NO"
    model.methods[METHOD_SID] = Eigrl(METHOD_SID, nd=12, norm="MASS")
    model.subcases = [Subcase(1, method=METHOD_SID, spc=spc)]
    return model


def _wing_masses(model: Model, ids: _Ids, p: XdiaParams, s: _Side) -> None:
    """Sectors (CONM2 with offset and inertia), aileron actuator; the sector total closes the
    half-wing mass of table 4.4."""
    pf = s.planform
    r, b = p.wing_root_y, p.semi_span
    spar_len = float(np.sum(np.linalg.norm(np.diff(pf.spar(s.eta), axis=0), axis=1)))
    spar_mass = (p.spar_area * p.spar_density + p.spar_nsm) * spar_len
    sectors = p.half_wing_mass - spar_mass - p.aileron_mass - p.aileron_actuator_mass
    if sectors <= 0:
        raise ModelError(f"the spar ({spar_mass:.3f} kg), aileron and actuator outweigh the "
                         f"half wing ({p.half_wing_mass} kg)", field="spar_area")
    edges = _sector_edges(p)
    mid = 0.5 * (edges[:-1] + edges[1:])
    width = np.diff(edges)
    ya0 = r + p.aileron_span[0] * (b - r)
    ya1 = r + p.aileron_span[1] * (b - r)
    # chord of each sector: the aileron part is cut away (sec. 2.1.2)
    cut = np.array([max(0.0, min(e1, ya1) - max(e0, ya0)) / (e1 - e0)
                    for e0, e1 in zip(edges[:-1], edges[1:], strict=True)])
    chord = pf.chord(mid)
    eff = chord * (1.0 - cut * p.aileron_chord_fraction)
    weight = eff**2 * width
    masses = sectors * weight / weight.sum()
    for m, e, w, c in zip(masses, mid, width, eff, strict=True):
        cg = pf.at(e, p.sector_cg_chord * c / pf.chord(e))
        kc = p.sector_gyration_chord * c
        inertia = (m * (w**2 / 12 + (0.08 * c) ** 2), 0.0, m * (kc**2 + (0.08 * c) ** 2), 0.0,
                   0.0, m * (kc**2 + w**2 / 12))
        _conm2(model, ids, s.nearest(e), m, at=cg, inertia=inertia)
    # aileron actuator inside the sector ahead of the aileron's inboard end
    e_act = ya0 + 0.02
    _conm2(model, ids, s.nearest(e_act), p.aileron_actuator_mass,
           at=pf.at(e_act, p.spar_chord_fraction + 0.1))


def _control_surface(model: Model, ids: _Ids, *, cid: int, gid: int, spoint: int,
                     hinge_a, hinge_b, te_a, te_b, parent_a: int, parent_b: int, mass: float,
                     cg_fraction: float, stiffness: float, y_axis=None) -> list[int]:
    """Control surface of sec. 2.2.4 (fig. 2.17, table 2.1).

    Hinge frame ``cid``: origin at ``hinge_a``, y along the hinge (``y_axis``, default from
    ``hinge_a`` to ``hinge_b``; positive rotation about it = trailing edge down when y points
    to the right of the stream), x towards the trailing edge.  ``hinge_a`` is the driven end:
    the hinge (Tx, Ty, Tz) and the relative rotation the actuator holds are there, so a
    mirrored surface is driven at its mirrored end.  Grids (CD = cid): ``gid``/``gid+1`` on
    the structure at the hinge ends (RBE2 on ``parent_a``/``parent_b``), ``gid+2``/``gid+3`` their coincident twins on the
    surface; ``gid+4`` the surface CG, ``gid+5``/``gid+6`` its trailing edge (spline grids).
    The surface is rigid (RBE2 from ``gid+2``).  MPC: the hinge end ties Tx, Ty, Tz, the
    sleeve end Tx, Tz (table 2.1); SPOINT ``spoint`` = the relative rotation about the hinge
    (R2 of the surface minus R2 of the structure), held by a CELAS2 of ``stiffness``.
    Returns the spline grids of the surface (hinge twins and trailing edge).
    """
    ha, hb = np.asarray(hinge_a, float), np.asarray(hinge_b, float)
    y = hb - ha if y_axis is None else np.asarray(y_axis, float)
    # d: the sleeve end's coordinate along the frame's y (-L where y points from b to a)
    L = float(np.linalg.norm(hb - ha)) * float(np.sign(np.dot(hb - ha, y)))
    frame = _frame(cid, ha, y, (1.0, 0.0, 0.0))
    model.add_coord(frame)
    wa, wb, sa, sb, gm, ta, tb = range(gid, gid + 7)
    for g, xyz in ((wa, ha), (wb, hb), (sa, ha), (sb, hb)):
        model.add_grid(g, xyz, cd=cid)
    te_a, te_b = np.asarray(te_a, float), np.asarray(te_b, float)
    cg = 0.5 * (ha + hb) + cg_fraction * 0.5 * ((te_a - ha) + (te_b - hb))
    model.add_grid(gm, cg)
    model.add_grid(ta, te_a)
    model.add_grid(tb, te_b)
    _rbe2(model, ids, parent_a, [wa])
    _rbe2(model, ids, parent_b, [wb])
    _rbe2(model, ids, sa, [sb, gm, ta, tb])
    chord = 0.5 * (np.linalg.norm(te_a - ha) + np.linalg.norm(te_b - hb))
    _conm2(model, ids, gm, mass, inertia=_block_inertia(mass, 0.6 * chord, abs(L),
                                                        0.15 * chord))
    model.add_spoint(spoint)
    for c in (1, 2, 3):                                       # hinge: Tx, Ty, Tz
        model.add_mpc(Mpc(MPC_SID, [(sa, c, 1.0), (wa, c, -1.0)]))
    # sleeve: Tx, Tz of the surface at the far end equal the structure's.  With the rigid
    # surface, u(sb) = u(sa) + theta(sa) x (L e_y) (L signed): Tx(sb) = Tx(sa) - L R3(sa),
    # Tz(sb) = Tz(sa) + L R1(sa); Tx(sa) = Tx(wa) and Tz(sa) = Tz(wa) by the hinge equations
    model.add_mpc(Mpc(MPC_SID, [(sa, 6, L), (wa, 1, -1.0), (wb, 1, 1.0)]))
    model.add_mpc(Mpc(MPC_SID, [(sa, 4, L), (wa, 3, 1.0), (wb, 3, -1.0)]))
    model.add_mpc(Mpc(MPC_SID, [(sa, 5, 1.0), (wa, 5, -1.0), (spoint, 0, -1.0)]))
    model.add_element(Celas(ids("spring"), float(stiffness), spoint, 0, None, 0))
    return [sa, sb, ta, tb]


def _aileron(model: Model, ids: _Ids, p: XdiaParams, s: _Side, base: int, cid: int,
             spoint: int) -> list[int]:
    pf = s.planform
    r, b = p.wing_root_y, p.semi_span
    e0 = r + p.aileron_span[0] * (b - r)
    e1 = r + p.aileron_span[1] * (b - r)
    hinge = 1.0 - p.aileron_chord_fraction
    # driven (hinge) end inboard on both wings, where the actuator is (the harmonic drive
    # ahead of the aileron's inboard end, sec. 2.1.3); frame y along +y basic on both sides:
    # positive rotation = trailing edge down
    ha, hb = pf.at(e0, hinge), pf.at(e1, hinge)
    return _control_surface(
        model, ids, cid=cid, gid=base, spoint=spoint, hinge_a=ha, hinge_b=hb,
        te_a=pf.at(e0, 1.0), te_b=pf.at(e1, 1.0), parent_a=s.nearest(e0),
        parent_b=s.nearest(e1), mass=p.aileron_mass, cg_fraction=p.aileron_cg_fraction,
        stiffness=p.hinge_stiffness, y_axis=s.side * (hb - ha))


def _pod(model: Model, ids: _Ids, p: XdiaParams, s: _Side, base: int, config: str) -> None:
    """Pod of sec. 2.2.5 and table 4.3 (grids base..base+11)."""
    tip = s.spar[-1]
    xt = model.grid_xyz_basic(tip)
    ref = xt + np.array([0.0, s.side * p.pod_dy, 0.0])
    ex = np.array([1.0, 0.0, 0.0])
    p0, bf, bb, qf, qb = base, base + 1, base + 2, base + 3, base + 4
    model.add_grid(p0, ref)
    half = 0.5 * p.bolt_spacing
    for g, dx in ((bf, -half), (bb, half), (qf, -half), (qb, half)):
        model.add_grid(g, ref + dx * ex)
    # pod relative to the rigid spar tip: x, y, roll and yaw rigid; heave and pitch on the bolts
    _rbe2(model, ids, tip, [p0], cm="1246")
    _rbe2(model, ids, tip, [bf, bb])
    for wing_side, pod_side in ((bf, qf), (bb, qb)):
        model.add_element(Celas(ids("spring"), float(p.bolt_stiffness), wing_side, 3,
                                pod_side, 3))
    lumps = [base + 5 + i for i in range(4)]
    for g, (dx, _m) in zip(lumps, p.pod_lumps, strict=True):
        model.add_grid(g, ref + dx * ex)
    sf, sb = base + 9, base + 10
    model.add_grid(sf, ref + (p.slide_center - 0.5 * p.slide_travel) * ex)
    model.add_grid(sb, ref + (p.slide_center + 0.5 * p.slide_travel) * ex)
    _rbe2(model, ids, p0, [qf, qb, *lumps, sf, sb])
    seg = p.pod_length / 4
    for g, (_dx, m) in zip(lumps, p.pod_lumps, strict=True):
        _conm2(model, ids, g, m, inertia=_block_inertia(m, seg, p.pod_diameter,
                                                        p.pod_diameter))
    _conm2(model, ids, sb if config == "backward" else sf, p.sliding_mass)


def _wing_spline_grids(model: Model, ids: _Ids, p: XdiaParams, s: _Side, base: int,
                       fuselage_grid: int) -> None:
    """Offset grids at the leading edge and the hinge line of every spar station (RBE2 on the
    spar, the sector attachment of sec. 2.2.1), and at the centreline (RBE2 on the fuselage)
    for the boxes that cross the fuselage (sec. 2.2.3, fig. 2.15)."""
    pf = s.planform
    hinge = 1.0 - p.aileron_chord_fraction
    g = base
    for e, spar in zip(s.eta, s.spar, strict=True):
        model.add_grid(g, pf.at(e, 0.0))
        model.add_grid(g + 1, pf.at(e, hinge))
        _rbe2(model, ids, spar, [g, g + 1])
        s.spline_grids += [g, g + 1]
        g += 2
    s.spline_grids += _centreline_grids(model, ids, p, s, base, fuselage_grid)


def _centreline_grids(model: Model, ids: _Ids, p: XdiaParams, s: _Side, base: int,
                      fuselage_grid: int) -> list[int]:
    """Spline grids ``base + 60`` / ``+ 61`` at the centreline (leading edge and hinge line),
    RBE2 on the fuselage, for the wing boxes that cross the fuselage (sec. 2.2.3, fig. 2.15)."""
    c = [base + 60, base + 61]
    for g, frac in zip(c, (0.0, 1.0 - p.aileron_chord_fraction), strict=True):
        model.add_grid(g, s.planform.at(0.0, frac))
    _rbe2(model, ids, fuselage_grid, c)
    return c


#: the shell level's surface-spline nodes (sec. 4.1.1, figs. 4.3 / 4.4), modelling choices:
#: ``inset``, the sector's corner nodes inside its span edges by this fraction of its width
#: (adjacent sectors' corners must not coincide: two rigid sectors would give one point two
#: displacements, a singular surface spline; the covers have gaps between them, sec. 2.1.2);
#: ``rings``, the bolt node's RBE3 holds the translations of the shell ring nearest to it and
#: of this many rings on either side ("the surrounding part of the spar")
SECTOR_SPLINE = {"inset": 0.05, "rings": 1}


def _sector_edges(p: XdiaParams) -> np.ndarray:
    """|y| of the aerodynamic sectors' edges, root station -> tip (sec. 2.1.2: equal widths)."""
    return np.linspace(p.wing_root_y, p.semi_span, p.n_sectors + 1)


def _sector_spline_points(model: Model, ids: _Ids, p: XdiaParams, s: _Side, base: int,
                          fuselage_grid: int) -> None:
    """The shell level's spline nodes (sec. 4.1.1, figs. 4.3 / 4.4): per aerodynamic sector a
    node on the spar axis at the sector's mid-span, "where the bolt connecting the cover and
    the spar should be", an RBE3 on the 3 translations of the surrounding shell rings (no
    rotations of the shell nodes are used); the sector's 4 corners (leading edge and trailing
    edge, or the aileron hinge line where the aileron cuts the sector) RBE2 on it, the sector
    being rigid.  These five nodes per sector (ids ``base + 5 k`` .. ``+ 4``) and the
    centreline nodes (:func:`_centreline_grids`) are the SPLINE1 grids of :func:`_wing_aero`."""
    pf = s.planform
    r, b = p.wing_root_y, p.semi_span
    ya0, ya1 = (r + f * (b - r) for f in p.aileron_span)
    hinge = 1.0 - p.aileron_chord_fraction
    ring_eta = np.asarray(s.ring_eta)
    nr = int(SECTOR_SPLINE["rings"])
    edges = _sector_edges(p)
    for k, (e0, e1) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
        bolt = base + 5 * k
        em = 0.5 * (e0 + e1)
        model.add_grid(bolt, pf.spar(em))
        j = int(np.argmin(np.abs(ring_eta - em)))
        near = [g for ring in s.rings[max(0, j - nr):j + nr + 1] for g in ring]
        model.add_rigid(Rbe3(ids("rigid"), bolt, "123456", [(1.0, "123", tuple(near))]))
        d = SECTOR_SPLINE["inset"] * (e1 - e0)
        corners = []
        for e in (e0 + d, e1 - d):
            te = hinge if ya0 < e < ya1 else 1.0
            for frac in (0.0, te):
                g = bolt + 1 + len(corners)
                model.add_grid(g, pf.at(e, frac))
                corners.append(g)
        _rbe2(model, ids, bolt, corners)
        s.sectors.append((float(e0), float(e1), (bolt, *corners)))
    s.centreline = tuple(_centreline_grids(model, ids, p, s, base, fuselage_grid))


def _sensors(model: Model, ids: _Ids, p: XdiaParams, s: _Side) -> None:
    """Accelerometer grids (fig. 3.6): leading and trailing edge at the tip (outboard of the
    aileron), and two ahead of the aileron hinge at its ends.  Positions are estimates."""
    pf = s.planform
    r, b = p.wing_root_y, p.semi_span
    e_tip = b - 0.3 * (1.0 - p.aileron_span[1]) * (b - r)
    e0 = r + p.aileron_span[0] * (b - r)
    e1 = r + p.aileron_span[1] * (b - r)
    names = SENSORS[s.name]
    hinge = 1.0 - p.aileron_chord_fraction - 0.05
    where = {names["leading_edge_tip"]: (e_tip, 0.10), names["trailing_edge_tip"]: (e_tip, 0.90),
             names["near_aileron"][0]: (e0 + 0.01, hinge), names["near_aileron"][1]:
             (e1 - 0.01, hinge)}
    for gid, (e, frac) in where.items():
        model.add_grid(gid, pf.at(e, frac))
        _rbe2(model, ids, s.nearest(e), [gid])


def _wing_aero(am: AeroModel, p: XdiaParams, s: _Side, eid0: int, set_wing, set_ail,
               cid_spline: int, cid_hinge: int, spline_id) -> np.ndarray:
    """CAERO1 panels of one wing: inboard (crossing the fuselage), ahead of the aileron,
    aileron, outboard; SPLINE2 on the offset grids, or (the shell level's surface splines,
    ``s.sectors`` set by :func:`_sector_spline_points`) SPLINE1 on the spline nodes of the
    sectors the panel overlaps (and the centreline nodes for the inboard panel); the aileron
    keeps its SPLINE2 on its own grids.  Returns the aileron box ids."""
    pf = s.planform
    r, b = p.wing_root_y, p.semi_span
    e0 = r + p.aileron_span[0] * (b - r)
    e1 = r + p.aileron_span[1] * (b - r)
    ns, nc = p.wing_boxes
    na, nca = p.aileron_boxes
    nout = p.wing_outboard_strips
    nin = ns - na - nout
    hinge = 1.0 - p.aileron_chord_fraction
    panels = [  # (eid, eta_a, eta_b, chord fraction from, to, nspan, nchord, set, spline cid)
        (eid0, 0.0, e0, 0.0, 1.0, nin, nc, set_wing, cid_spline),
        (eid0 + 1000, e0, e1, 0.0, hinge, na, nc, set_wing, cid_spline),
        (eid0 + 2000, e0, e1, hinge, 1.0, na, nca, set_ail, cid_hinge),
        (eid0 + 3000, e1, b, 0.0, 1.0, nout, nc, set_wing, cid_spline),
    ]
    for eid, ea, eb, f0, f1, nsp, nch, grids, cid in panels:
        surface = bool(s.sectors) and eid != eid0 + 2000
        if s.side < 0:            # left wing: point 1 outboard so that the normal is +z
            ea, eb = eb, ea
        p1 = pf.at(ea, f0)
        p4 = pf.at(eb, f0)
        x12 = float((f1 - f0) * pf.chord(ea))
        x43 = float((f1 - f0) * pf.chord(eb))
        am.caero1[eid] = Caero1(eid, 1, 0, p1, x12, p4, x43, nspan=nsp, nchord=nch)
        boxes = np.arange(eid, eid + nsp * nch)
        sid = spline_id()
        if surface:
            lo, hi = min(ea, eb), max(ea, eb)
            nodes = [g for e0, e1, gs in s.sectors if e0 < hi and e1 > lo for g in gs]
            if eid == eid0:                   # the inboard panel crosses the fuselage
                nodes += list(s.centreline)
            am.splines[sid] = Spline(sid, "SPLINE1", eid, boxes, np.asarray(nodes, int),
                                     dz=0.0)
            continue
        am.splines[sid] = Spline(sid, "SPLINE2", eid, boxes, np.asarray(grids, int), dz=0.0,
                                 dtor=1.0, cid=cid, dthx=-1.0, dthy=-1.0)
    return np.arange(eid0 + 2000, eid0 + 2000 + na * nca)


#: CAERO2 (and PAERO2) ids of the right (+1) and left (-1) pod bodies
POD_CAERO2 = {+1: 105001, -1: 205001}


def _pod_aero(model: Model, am: AeroModel, p: XdiaParams, base: int, eid: int,
              spline_id) -> None:
    """The pod's aerodynamics (sec. 2.2.5, fig. 2.20): a CAERO2 slender body (ORIENT ZY: it
    heaves and pitches with the wing tip and sways and yaws with it) of ``pod_body_elements``
    equal elements on the pod axis, circular, radius ``pod_diameter / 2`` with elliptic nose
    and tail of ``pod_nose_length``; attached by a SPLINE2 beam spline to the pod's grids
    (the document's "beam spline ... giving as structural points the nodes belonging to the
    mass and to the guide").  With ``pod_interference_scale`` > 0 the body also carries
    interference elements (one per slender element, 8 theta points, tube radius the pod's
    local radius times the scale; :mod:`flutterlab.aero.interference`: the document's
    "interference body", whose surface it "reduced by a percentage" it does not state,
    ch. 8); 0 leaves the slender-body loads alone."""
    xyz = model.grid_xyz_basic(base)
    L, R, ln = float(p.pod_length), 0.5 * float(p.pod_diameter), float(p.pod_nose_length)
    n = int(p.pod_body_elements)
    x = np.linspace(0.0, L, n + 1)
    d = np.minimum(np.minimum(x, L - x) / ln, 1.0)
    radius = R * np.sqrt(np.clip(1.0 - (1.0 - d) ** 2, 0.0, 1.0))
    src = "flutterlab.examples.xdia (pod)"
    tube = {}
    if p.pod_interference_scale > 0.0:  # interference tube on the pod, theta every 45 deg
        tube = dict(lrib=np.maximum(radius, 0.05 * R) * float(p.pod_interference_scale),
                    lth1=45.0 * (np.arange(8) + 0.5), thi=(1,), thn=(n,))
    am.caero2[eid] = Caero2(eid, eid, 0, xyz - np.array([0.5 * L, 0.0, 0.0]), L, lsb=x / L,
                            lint=x / L if tube else None, igid=1, source=src)
    am.paero2[eid] = Paero2(eid, "ZY", R, 1.0, lrsb=radius, source=src, **tube)
    sid = spline_id()
    grids = [base, *range(base + 5, base + 9)]
    # SPLINE2 on a body: CID and DTHX are not used (QRG), DTHY = 0 attaches the slope
    am.splines[sid] = Spline(sid, "SPLINE2", eid, np.arange(eid, eid + n),
                             np.asarray(grids, int), dz=0.0, dtor=1.0, cid=0, dthx=-1.0,
                             dthy=0.0)


# --------------------------------------------------------------------------- tail


def _tail(model: Model, ids: _Ids, p: XdiaParams, am: AeroModel, fus_grid_at, spline_id):
    """Fin and tailplane sticks, elevators, rudder and their aero panels (AESURF ELEV,
    RUDDER)."""
    # --- fin -----------------------------------------------------------------------
    vt = _vt_planform(p)
    nv = p.n_vt_elements
    eta_v = np.linspace(0.0, vt.span, nv + 1)

    vt_grids = [700 + i for i in range(nv + 1)]
    _stick(model, ids, vt_grids, vt.spar(eta_v), pid=3, v=(0.0, 1.0, 0.0))
    _rbe2(model, ids, fus_grid_at(vt.spar(0.0)[0]), [vt_grids[0]])
    # fin masses: sectors at the element mid points (estimate), rudder actuator at the root
    mids = 0.5 * (eta_v[:-1] + eta_v[1:])
    wts = vt.chord(mids) ** 2
    for e, m in zip(mids, p.vt_mass * wts / wts.sum(), strict=True):
        c = float(vt.chord(e))
        g = vt_grids[int(np.argmin(np.abs(eta_v - e)))]
        _conm2(model, ids, g, m, at=vt.at(e, p.tail_sector_cg_chord),
               inertia=_block_inertia(m, 0.55 * c, 0.03, vt.span / nv))
    _conm2(model, ids, vt_grids[0], p.tail_actuator_mass)
    # fin spline grids (LE, hinge line), RBE2 on the fin stick
    hv = 1.0 - p.rudder_chord_fraction
    vt_spl = []
    for i, (e, g) in enumerate(zip(eta_v, vt_grids, strict=True)):
        a, b = 720 + 2 * i, 721 + 2 * i
        model.add_grid(a, vt.at(e, 0.0))
        model.add_grid(b, vt.at(e, hv))
        _rbe2(model, ids, g, [a, b])
        vt_spl += [a, b]
    rud = _control_surface(
        model, ids, cid=60, gid=780, spoint=9005, hinge_a=vt.at(0.0, hv),
        hinge_b=vt.at(vt.span, hv), te_a=vt.at(0.0, 1.0), te_b=vt.at(vt.span, 1.0),
        parent_a=vt_grids[0], parent_b=vt_grids[-1], mass=p.rudder_mass,
        cg_fraction=p.aileron_cg_fraction,
        stiffness=p.hinge_stiffness)
    nvs, nvc = p.vt_boxes
    ncs = p.tail_surface_chord_boxes
    # --- tailplane -----------------------------------------------------------------
    nh = p.n_ht_elements
    eta_h = np.linspace(0.0, p.ht_semi_span, nh + 1)
    root = 800
    ht_grids = {}
    hh = 1.0 - p.elevator_chord_fraction
    elev_boxes = {}
    sides = ((+1, 0, 300001, 880, 9003, 50), (-1, 1000, 310001, 1880, 9004, 51))
    for side, off, eid0, egid, spt, ecid in sides:
        pf = _ht_planform(p, side)
        gids = [root] + [root + off + i for i in range(1, nh + 1)]
        pts = pf.spar(eta_h)
        for g, xyz in zip(gids, pts, strict=True):
            if g not in model.grids:
                model.add_grid(g, xyz)
        for a, b in zip(gids[:-1], gids[1:], strict=True):
            model.add_element(Cbar(ids("bar"), 4, a, b, x=np.array([0.0, 0.0, 1.0])))
        ht_grids[side] = gids
        mids = 0.5 * (eta_h[:-1] + eta_h[1:])
        wts = pf.chord(mids) ** 2
        for e, m in zip(mids, p.ht_half_mass * wts / wts.sum(), strict=True):
            c = float(pf.chord(e))
            g = gids[int(np.argmin(np.abs(eta_h - e)))]
            _conm2(model, ids, g, m, at=pf.at(e, p.tail_sector_cg_chord),
                   inertia=_block_inertia(m, 0.55 * c, p.ht_semi_span / nh, 0.02))
        spl = []
        for i, (e, g) in enumerate(zip(eta_h, gids, strict=True)):
            a, b = 820 + off + 2 * i, 821 + off + 2 * i
            model.add_grid(a, pf.at(e, 0.0))
            model.add_grid(b, pf.at(e, hh))
            _rbe2(model, ids, g, [a, b])
            spl += [a, b]
        # driven end at the root on both sides (one linear actuator moves both elevators,
        # sec. 2.1.3), frame y along +y basic: positive rotation = trailing edge down
        ha, hb = pf.at(0.0, hh), pf.at(p.ht_semi_span, hh)
        el = _control_surface(
            model, ids, cid=ecid, gid=egid, spoint=spt, hinge_a=ha, hinge_b=hb,
            te_a=pf.at(0.0, 1.0), te_b=pf.at(p.ht_semi_span, 1.0), parent_a=gids[0],
            parent_b=gids[-1], mass=p.elevator_mass, cg_fraction=p.aileron_cg_fraction,
            stiffness=p.hinge_stiffness, y_axis=side * (hb - ha))
        # aero: fixed part and elevator, point 1 inboard (right) / outboard (left)
        nhs, nhc = p.ht_boxes
        e1, e2 = (0.0, p.ht_semi_span) if side > 0 else (p.ht_semi_span, 0.0)
        frame = _frame(40 + (side < 0), pf.spar(e1), pf.spar(e2) - pf.spar(e1),
                       (1.0, 0.0, 0.0))
        model.add_coord(frame)
        for eid, f0, f1, nch, grids in ((eid0, 0.0, hh, nhc, spl),
                                        (eid0 + 1000, hh, 1.0, ncs, el)):
            am.caero1[eid] = Caero1(eid, 1, 0, pf.at(e1, f0), float((f1 - f0) * pf.chord(e1)),
                                    pf.at(e2, f0), float((f1 - f0) * pf.chord(e2)),
                                    nspan=nhs, nchord=nch)
            sid = spline_id()
            am.splines[sid] = Spline(sid, "SPLINE2", eid, np.arange(eid, eid + nhs * nch),
                                     np.asarray(grids, int), dz=0.0, dtor=1.0,
                                     cid=frame.cid, dthx=-1.0, dthy=-1.0)
        elev_boxes[side] = np.arange(eid0 + 1000, eid0 + 1000 + nhs * ncs)
    _rbe2(model, ids, vt_grids[-1], [root])
    # fin aero: fixed part + rudder (point 1 at the root), surface splines (sec. 2.2.3)
    for eid, f0, f1, nch, grids in ((320001, 0.0, hv, nvc, vt_spl),
                                    (321001, hv, 1.0, ncs, rud)):
        am.caero1[eid] = Caero1(eid, 1, 0, vt.at(0.0, f0), float((f1 - f0) * vt.chord(0.0)),
                                vt.at(vt.span, f0), float((f1 - f0) * vt.chord(vt.span)),
                                nspan=nvs, nchord=nch)
        sid = spline_id()
        am.splines[sid] = Spline(sid, "SPLINE1", eid, np.arange(eid, eid + nvs * nch),
                                 np.asarray(grids, int), dz=0.0)
    am.aesurf[3] = Aesurf(3, "ELEV", 50, elev_boxes[1], 51, elev_boxes[-1])
    am.aesurf[4] = Aesurf(4, "RUDDER", 60, np.arange(321001, 321001 + nvs * ncs))


# --------------------------------------------------------------------------- fuselage, mass


def _fuselage_stations(p: XdiaParams, extra) -> np.ndarray:
    x0, x1 = p.fuselage_x
    n = max(2, int(np.ceil((x1 - x0) / p.fuselage_station)))
    xs = list(np.linspace(x0, x1, n + 1))
    tol = 0.5 * (x1 - x0) / n
    for x in extra:
        j = int(np.argmin(np.abs(np.asarray(xs) - x)))
        if abs(xs[j] - x) < tol and j not in (0, len(xs) - 1):
            xs[j] = x
        else:
            xs.append(x)
    return np.unique(np.round(xs, 10))


def _partial_mass(model: Model) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, first moment and second-moment tensor J0 = sum m (r.r I - r r^T) + local inertia
    (about the basic origin) of the model built so far (GPWG of the assembled mass)."""
    from flutterlab.fem import assemble, mass_properties

    gm = assemble(model)
    mp = mass_properties(gm.Mgg, gm.dofmap, gm.geom, wtmass=gm.wtmass)
    m = mp.total
    c = mp.cg
    J0 = mp.inertia_cg + m * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    return m, m * c, J0


def _least_norm_masses(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """The non-negative m of least norm with A m = b: by the KKT conditions m = max(0, A^T lam),
    lam solving A max(0, A^T lam) = b, found by semi-smooth Newton from the unconstrained
    least-norm solution (Qi & Sun, Math. Programming 58, 1993; the Jacobian is A_S A_S^T on the
    active set S).  None when it does not converge (no such m, or a degenerate set)."""
    lam = np.linalg.lstsq(A @ A.T, b, rcond=None)[0]
    scale = max(float(np.abs(b).max()), 1.0)
    for _ in range(100):
        m = np.maximum(A.T @ lam, 0.0)
        r = A @ m - b
        if np.abs(r).max() <= 1e-12 * scale:
            return m
        S = (A.T @ lam) > 0
        if S.sum() < A.shape[0]:
            return None
        As = A[:, S]
        lam = lam - np.linalg.solve(As @ As.T, r)
    return None


def _balance(model: Model, ids: _Ids, p: XdiaParams, fus: dict[float, int], cg_grid: int):
    """Fuselage balance masses: CONM2 point masses on the fuselage grids that close the
    document's total mass, CG (table 4.4, fig. 4.7) and inertia (sec. 4.1.2).

    ``fuselage_balance="distributed"`` (default): the non-negative distribution of least norm
    (:func:`_least_norm_masses`) that closes the mass, CG x *and Iyy* exactly; the mass line
    tilted in z (z_i = z_b + s (x_i - x_b), s ~ 1e-2) closes CG z and Ixz; a CONM2 at the CG grid
    carries only the fuselage's lateral spread (Ixx, Izz: exactly the document's when
    ``match_inertia``).  The pitch inertia lies in the masses' distribution along the flexible
    fuselage beam, as the document's stick model has it (sec. 2.3.1: the inertia of every
    component in its own CONM2 / PBEAM), so the fuselage's bending modes carry it.
    ``"lumped"``: the masses close the mass and CG x only (least norm, >= 0), a common z offset
    CG z, and the CG grid's CONM2 the rest of Iyy and Ixz too (46 of the 61.9 kg m^2 as one
    massless inertia: the X-DIA before issue 17)."""
    m_p, S_p, J_p = _partial_mass(model)
    M = p.total_mass
    c = np.asarray(p.cg, float)
    mb = M - m_p
    if mb <= 0:
        raise ModelError(f"the wings, pods and tail ({m_p:.2f} kg) outweigh the total mass",
                         field="total_mass")
    xs = np.array(sorted(fus))
    target_mx = M * c[0] - S_p[0]
    x_b = target_mx / mb
    if not (xs[0] <= x_b <= xs[-1]):
        raise ModelError(f"the fuselage balance CG x = {x_b:.3f} m lies outside the fuselage "
                         f"{p.fuselage_x}", field="fuselage_x")
    z_b = (M * c[2] - S_p[2]) / mb               # the balance masses' CG z
    J_t = np.asarray(p.inertia_cg, float) + M * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    distributed = p.fuselage_balance == "distributed"
    need = J_t[1, 1] - J_p[1, 1]     # sum m (x^2 + z^2) left for the balance (about the origin)
    if distributed:
        # the most a distribution on the fuselage can hold about its CG: mb (x_b - x0)(x1 - x_b)
        # (all of it at the two ends)
        most = mb * (x_b - xs[0]) * (xs[-1] - x_b)
        if need - mb * (x_b**2 + z_b**2) > most:
            raise ModelError(
                f"the fuselage balance masses cannot carry the pitch inertia Iyy: they would "
                f"need {need - mb * (x_b**2 + z_b**2):.1f} kg m^2 about their CG, a fuselage "
                f"{p.fuselage_x} holds at most {most:.1f} (lengthen fuselage_x, or "
                "fuselage_balance='lumped')", field="fuselage_x")
    slope = 0.0
    for _ in range(4 if distributed else 1):     # the tilt's z^2 feeds back into Iyy: iterate
        z = z_b + slope * (xs - x_b)
        A = np.vstack([np.ones_like(xs), xs, xs**2 + z**2][:3 if distributed else 2])
        m_i = _least_norm_masses(A, np.array([mb, target_mx, need][:A.shape[0]]))
        if m_i is None:
            raise ModelError("no positive fuselage mass distribution closes the mass, CG and "
                             "Iyy" if distributed else "no positive fuselage mass distribution "
                             "reaches the CG", field="fuselage_x")
        r = np.column_stack([xs, np.zeros_like(xs), z])
        J_pts = np.einsum("i,ijk->jk", m_i, np.einsum("ij,ij->i", r, r)[:, None, None]
                          * np.eye(3) - r[:, :, None] * r[:, None, :])
        rest = J_t - J_p - J_pts
        if distributed:                          # tensor J_xz = -sum m x z: tilt to close it
            slope -= rest[0, 2] / float(m_i @ (xs - x_b) ** 2)
    Iyy = rest[1, 1]
    if Iyy < -1e-9 * J_t[1, 1]:
        raise ModelError(f"the fuselage mass distribution exceeds the pitch inertia by "
                         f"{-Iyy:.2f} kg m^2 (shorten fuselage_x)", field="fuselage_x")
    Iyy = max(Iyy, 0.0)
    if p.match_inertia:
        I11, I33 = rest[0, 0], rest[2, 2]
    else:
        I11 = p.fuselage_lateral_spread
        I33 = Iyy + p.fuselage_lateral_spread
    I13 = rest[0, 2]                  # tensor entry = -I31 of the CONM2 card
    if min(I11, I33) < 0 or I11 + Iyy < I33 - 1e-9 or I11 + I33 < Iyy - 1e-9:
        raise ModelError(f"the inertia left for the fuselage balance (Ixx {I11:.2f}, Iyy "
                         f"{Iyy:.2f}, Izz {I33:.2f}) is not physical", field="inertia_cg")
    for x, mi, zi in zip(xs, m_i, z, strict=True):
        if mi > 1e-12:
            _conm2(model, ids, fus[x], mi, at=(x, 0.0, zi))
    model.add_mass(Conm2(ids("mass"), cg_grid, 0, 0.0, np.zeros(3),
                         np.array([I11, 0.0, Iyy, -I13, 0.0, I33])))


def _suspension(model: Model, ids: _Ids, p: XdiaParams, grid: int) -> None:
    """Grounded CELAS2 springs at the CG grid: k = (mass or inertia of the model) * omega^2
    per direction (x, y, z, roll, pitch, yaw) for the frequencies of ``suspension_hz``."""
    m, _S, _J = _partial_mass(model)
    I = _J - m * (np.dot(p.cg, p.cg) * np.eye(3) - np.outer(p.cg, p.cg))
    inertia = [m] * 3 + [I[0, 0], I[1, 1], I[2, 2]]
    for comp, (f, mi) in enumerate(zip(p.suspension_hz, inertia, strict=True), start=1):
        k = mi * (2 * np.pi * f) ** 2
        model.add_element(Celas(ids("spring"), float(k), grid, comp, None, 0))


# --------------------------------------------------------------------------- main builder


def build_xdia(config: str = "backward", params: XdiaParams | None = None) -> Model:
    """The X-DIA demonstrator model with the pod's sliding mass ``config`` (``"backward"``:
    flutter-prone, configuration 2 of the GVT; ``"forward"``: safe, configuration 1).

    Parameters
    ----------
    config : {"backward", "forward"}
    params : XdiaParams, optional
        Model parameters (default: the nominal ones, see :data:`PARAM_STATUS`).

    Returns
    -------
    Model
        Structure, mass, suspension, MPC set 1 (hinges), EIGRL 10 (``n_modes`` roots), the
        aerodynamic cards in ``model.aero`` (FLUTTER 30, PK, sea level, Mach ``mach``), and
        one subcase selecting them: ready for :func:`flutterlab.fem.solve_modes` and
        :func:`flutterlab.flutter.sol145.run_sol145`.

    Raises
    ------
    ModelError
        Unknown configuration or a parameter out of range.
    """
    p = XdiaParams() if params is None else params
    if not isinstance(p, XdiaParams):
        raise ModelError(f"params must be XdiaParams, got {type(p).__name__}", field="params")
    _check(p, config)
    model = Model(source=f"flutterlab.examples.xdia ({config})")
    ids = _Ids()
    spline_ids = iter(range(50001, 50100))

    def spline_id() -> int:
        return next(spline_ids)

    # materials and properties
    model.add_material(Mat1(1, p.spar_E, None, p.spar_nu, rho=p.spar_density))
    model.add_material(Mat1(2, p.fuselage_E, None, 0.33, rho=0.0))
    model.add_material(Mat1(3, p.tail_E, None, 0.33, rho=p.tail_density))
    _bar_property(model, 1, 2, p.fuselage_E, 0.33, p.fuselage_A, p.fuselage_E * p.fuselage_I,
                  p.fuselage_E * p.fuselage_I, p.fuselage_E / 2.66 * p.fuselage_J)
    _bar_property(model, 2, 1, p.spar_E, p.spar_nu, p.spar_area, p.EI_flap, p.EI_chord, p.GJ,
                  nsm=p.spar_nsm)
    _bar_property(model, 3, 3, p.tail_E, 0.33, p.tail_spar_area, p.vt_EI_lateral, p.vt_EI_chord,
                  p.vt_GJ)
    _bar_property(model, 4, 3, p.tail_E, 0.33, p.tail_spar_area, p.ht_EI_flap, p.ht_EI_chord,
                  p.ht_GJ)

    # fuselage stick
    vt = _vt_planform(p)
    x_vt = float(vt.spar(0.0)[0])
    xs = _fuselage_stations(p, [p.wing_root_x, x_vt, p.cg[0]])
    if xs.size > 99:
        raise ModelError("too many fuselage stations for the id scheme", field="fuselage_station")
    fus = {float(x): 100 + i for i, x in enumerate(xs)}
    _stick(model, ids, list(fus.values()), [(x, 0.0, p.fuselage_z) for x in fus], pid=1,
           v=(0.0, 0.0, 1.0))

    def fus_grid_at(x: float) -> int:
        keys = np.array(list(fus))
        return fus[float(keys[np.argmin(np.abs(keys - x))])]

    wing_grid = fus_grid_at(p.wing_root_x)
    # wings, pods, ailerons, sensors
    am = AeroModel()
    am.ref = AeroRef(acsid=0, velocity=None, refc=p.refc, rhoref=p.rho, symxz=0, symxy=0)
    for side, off, cid_sp, cid_ail, spt, aes in ((+1, 0, 10, 20, 9001, 1),
                                                 (-1, 1000, 11, 21, 9002, 2)):
        s = _wing_spar(model, ids, p, side, 300 + off)
        root, cm = ((s.spar[0],), "123456") if s.root is None else s.root
        _rbe2(model, ids, wing_grid, root, cm=cm)
        _wing_masses(model, ids, p, s)
        _pod(model, ids, p, s, 500 + off, config)
        ail = _aileron(model, ids, p, s, 600 + off, cid_ail, spt)
        if p.wing_fidelity == "shell" and p.shell_splines == "surface":
            _sector_spline_points(model, ids, p, s, 330 + off, wing_grid)
        else:
            _wing_spline_grids(model, ids, p, s, 330 + off, wing_grid)
        _sensors(model, ids, p, s)
        xyz = s.planform.spar(s.eta)
        model.add_coord(_frame(cid_sp, xyz[0], xyz[-1] - xyz[0], (1.0, 0.0, 0.0)))
        boxes = _wing_aero(am, p, s, 100001 if side > 0 else 200001, s.spline_grids, ail,
                           cid_sp, cid_ail, spline_id)
        if p.pod_aero == "on":
            _pod_aero(model, am, p, 500 + off, POD_CAERO2[side], spline_id)
        am.aesurf[aes] = Aesurf(aes, "AILR" if side > 0 else "AILL", cid_ail, boxes)
    _tail(model, ids, p, am, fus_grid_at, spline_id)

    # mass balance and suspension
    cg_grid = fus[float(p.cg[0])] if float(p.cg[0]) in fus else fus_grid_at(p.cg[0])
    _balance(model, ids, p, fus, cg_grid)
    model.add_grid(99, p.cg)
    _rbe2(model, ids, cg_grid, [99])
    _suspension(model, ids, p, 99)

    # solution control: modes and flutter.  No AUTOSPC: the model has no singular DOF, and
    # flutterlab's AUTOSPC measures a scalar point against the stiffest DOF of the whole model,
    # which would remove the 200 N m/rad hinge springs (sec. 6.1.2).
    model.params["AUTOSPC"] = "NO"
    # No residual vectors: the document's ROM has the 20 normal modes (sec. 5.1) and the
    # shipped update was calibrated on them (flutterlab's SOL 145 default is MSC's RESVEC YES).
    model.params["RESVEC"] = "NO"
    model.methods[METHOD_SID] = Eigrl(METHOD_SID, nd=p.n_modes, norm="MASS")
    am.mkaero = sorted({(float(p.mach), float(k)) for k in p.kfreqs})
    v0, v1, dv = p.velocities
    vel = np.arange(v0, v1 + 0.5 * dv, dv)
    am.flutter[FLUTTER_SID] = Flutter(FLUTTER_SID, "PK", np.array([1.0]),
                                      np.array([float(p.mach)]), vel, imeth="L", eps=1e-4)
    sdamp = None
    if p.structural_damping == "gvt":
        am.tabdmp1[SDAMP_SID] = ("CRIT", *_gvt_damping_table(config))
        sdamp = SDAMP_SID
    if p.pod_aero == "on" and p.pod_interference_scale > 0.0:
        am.interference_method = p.pod_interference_method  # NASTRAN's elements, as sec. 2.2.5
    model.aero = am
    model.subcases = [Subcase(1, method=METHOD_SID, mpc=MPC_SID, fmethod=FLUTTER_SID,
                              sdamp=sdamp)]
    return model


def model_from_ref(ref: str) -> Model:
    """The built-in model a study file names as ``"xdia:<config>"`` (``xdia:backward``,
    ``xdia:forward``, any letter case; ``"xdia:<config>:shell"``: the shell level): the
    resolver that ``flutterlab update`` gives :func:`flutterlab.update.study.load_model`
    (``builtin=``).

    Raises
    ------
    ModelError
        Another built-in name, or an unknown configuration.
    """
    name, _, rest = str(ref).partition(":")
    config, _, wing = rest.partition(":")
    wing = wing.strip().lower() or "stick"
    if name.strip().lower() != "xdia" or wing not in ("stick", "shell"):
        raise ModelError(f"unknown built-in model {ref!r} (known: "
                         f"{', '.join('xdia:' + c for c in CONFIGS)}, each also with "
                         "':shell', the shell level)", card="STUDY", field="model")
    return build_xdia(config.strip().lower(), XdiaParams(wing_fidelity=wing))


def xdia_layout() -> dict:
    """Ids a user of the model needs: sensor grids (fig. 3.6), hinge SPOINTs, AESURF labels,
    CAERO1 panels, the suspension grid and the case-control set ids."""
    return {"sensors": SENSORS,
            "hinge_spoints": {"AILR": 9001, "AILL": 9002, "ELEVR": 9003, "ELEVL": 9004,
                              "RUDDER": 9005},
            "aesurf": {1: "AILR", 2: "AILL", 3: "ELEV", 4: "RUDDER"},
            "caero1": {"right_wing": (100001, 101001, 103001), "right_aileron": 102001,
                       "left_wing": (200001, 201001, 203001), "left_aileron": 202001,
                       "tailplane": (300001, 310001), "elevators": (301001, 311001),
                       "fin": 320001, "rudder": 321001},
            "suspension_grid": 99,
            "mpc_set": MPC_SID, "method": METHOD_SID, "flutter": FLUTTER_SID}
