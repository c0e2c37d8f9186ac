"""The built-in X-DIA model's structure and cards against the reference document's figures.

Numbers asserted here come from the document (``shared/spec``) through ``data/reference.yaml``
and ``data/geometry_estimates.yaml`` (the packaged copies of ``shared/xdia``; their identity
with the shared files is checked in ``tests/validation/test_xdia_modes.py``).  Section and table
numbers are the document's.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from flutterlab.errors import ModelError
from flutterlab.examples.xdia import (
    PARAM_STATUS,
    SENSORS,
    XdiaParams,
    build_xdia,
    data_path,
    load_geometry_estimates,
    load_reference,
    xdia_layout,
)
from flutterlab.model.cards import Celas, Conm2, Rbe2


@pytest.fixture(scope="module")
def ref():
    return load_reference()


@pytest.fixture(scope="module")
def backward():
    return build_xdia("backward")


@pytest.fixture(scope="module")
def forward():
    return build_xdia("forward")


# --------------------------------------------------------------------------- parameters


def test_every_parameter_has_a_status_and_a_source():
    names = {f.name for f in dataclasses.fields(XdiaParams)}
    assert names == set(PARAM_STATUS)
    for name, (status, source) in PARAM_STATUS.items():
        assert status in ("document", "derived", "estimate", "tuned"), name
        assert source.strip(), name


def test_document_parameters_are_the_documents_figures(ref):
    # table 4.4, fig. 4.7, sec. 4.1.2, sec. 2.1.2, table 4.3, fig. 4.2, sec. 6.1.2, sec. 4.1.3
    # (PyYAML reads "5.0e5" without a sign as a string, hence the float())
    p = XdiaParams()
    m = ref["model"]
    assert p.total_mass == m["mass_total_kg"] == 59.42
    assert p.half_wing_mass == m["mass_half_wing_kg"] == 1.33
    assert list(p.cg) == m["cg_m"]
    np.testing.assert_array_equal(np.asarray(p.inertia_cg), np.asarray(m["inertia_kgm2"]))
    assert p.refc == m["reference_chord_m"] == 0.244
    pod = m["pod_antiflutter_device"]
    assert p.sliding_mass == pod["sliding_mass_kg"] == 0.2
    assert p.slide_travel == pod["travel_m"] == 0.15
    assert p.bolt_stiffness == float(pod["attachment_springs_tz_n_per_m"]) == 5.0e5  # "5.0e5"
    assert p.spar_density == m["wing_spar"]["density_kg_m3"] == 2717
    assert p.spar_E == float(m["wing_spar"]["youngs_modulus_pa"]) == 72.0e9
    assert p.hinge_stiffness == ref["signal_chain"]["actuator"]["stiffness_nm_per_rad"] == 200
    assert p.wing_boxes == (m["aero_mesh"]["wing_boxes"]["spanwise"],
                            m["aero_mesh"]["wing_boxes"]["chordwise"]) == (24, 10)
    assert p.aileron_boxes == (m["aero_mesh"]["aileron_boxes"]["spanwise"],
                               m["aero_mesh"]["aileron_boxes"]["chordwise"]) == (10, 6)
    assert p.n_modes == ref["state_space_rom"]["modes"] == 20


def test_geometry_parameters_are_the_estimates_file():
    g = load_geometry_estimates()
    p = XdiaParams()
    w = g["wing"]
    assert (p.semi_span, p.wing_root_x, p.wing_root_y, p.spar_sweep_deg, p.root_chord,
            p.tip_chord, p.dihedral_deg) == (
        w["semi_span_total"]["value"], w["root_station_x"]["value"],
        w["root_station_y"]["value"], w["spar_sweep_deg"]["value"], w["root_chord"]["value"],
        w["tip_chord"]["value"], w["dihedral_deg"]["value"])
    assert list(p.aileron_span) == w["aileron"]["span_fraction"]
    assert p.aileron_chord_fraction == w["aileron"]["chord_fraction"]
    assert sum(m for _, m in p.pod_lumps) == pytest.approx(g["pod"]["housing_mass"]["value"])
    assert max(abs(x) for x, _ in p.pod_lumps) <= 0.5 * g["pod"]["length"]["value"]
    assert list(p.vt_root_le) == g["vertical_tail"]["root_station"]["value"]
    assert list(p.ht_root_le) == g["horizontal_tail"]["root_station"]["value"]
    assert 2 * p.ht_semi_span == g["horizontal_tail"]["span"]["value"]
    # the fuselage: the estimate's 2.5 m with the nose moved 0.18 m forward, so that the balance
    # masses can carry the pitch inertia (PARAM_STATUS["fuselage_x"]: nose at x <= -1.33 m)
    assert p.fuselage_x[1] - p.fuselage_x[0] == pytest.approx(
        g["fuselage"]["length"]["value"] + 0.18)
    assert "pitch inertia" in PARAM_STATUS["fuselage_x"][1]


def test_mean_aerodynamic_chord_is_the_reference_chord():
    # the planform estimates (root chord at the centreline, tip chord) give the document's
    # reference chord 0.244 m (sec. 4.1.3) as the mean aerodynamic chord: 0.2 % tolerance
    p = XdiaParams()
    lam = p.tip_chord / p.root_chord
    mac = 2.0 / 3.0 * p.root_chord * (1 + lam + lam**2) / (1 + lam)
    assert mac == pytest.approx(p.refc, rel=2e-3)


def test_params_yaml_round_trip(tmp_path):
    p = XdiaParams().replace(GJ=25.0, pod_lumps=((-0.1, 0.2), (0.0, 0.1), (0.05, 0.1),
                                                 (0.1, 0.1)))
    import yaml
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump({"parameters": p.to_dict()}))
    assert XdiaParams.from_yaml(f) == p


@pytest.mark.parametrize("kw, field", [
    (dict(EI_flap=-1.0), "EI_flap"), (dict(GJ=float("nan")), "GJ"),
    (dict(aileron_span=(0.9, 0.6)), "aileron_span"), (dict(spar_chord_fraction=0.9),
                                                      "spar_chord_fraction"),
    (dict(pod_lumps=((0.0, 0.5),)), "pod_lumps"), (dict(mach=1.2), "mach"),
    (dict(kfreqs=(0.5, 0.1)), "kfreqs"), (dict(fuselage_x=(0.0, 1.0)), "fuselage_x"),
    (dict(wing_boxes=(12, 10)), "wing_boxes"), (dict(structural_damping="modal"),
                                                "structural_damping"),
    (dict(inertia_cg=((1.0, 2.0, 0.0), (2.0, 1.0, 0.0), (0.0, 0.0, 1.0))), "inertia_cg"),
    (dict(n_spar_elements=40), "n_spar_elements"),
    (dict(fuselage_balance="spread"), "fuselage_balance"),
    # the masses of a fuselage this short cannot hold Iyy: the nose must reach x <= -1.33 m
    (dict(fuselage_x=(-1.25, 1.28)), "fuselage_x"),
])
def test_bad_parameters_raise_model_error_naming_the_field(kw, field):
    with pytest.raises(ModelError) as e:
        build_xdia("backward", XdiaParams().replace(**kw))
    assert e.value.field == field


def test_least_norm_masses_is_the_kkt_point():
    # m = max(0, A^T lam) with A m = b: the least-norm non-negative solution; against SciPy's
    # SLSQP on the same QP (min |m|^2, A m = b, m >= 0), 1e-6 of the largest mass (SLSQP's
    # tolerance)
    from scipy.optimize import minimize

    from flutterlab.examples.xdia.builder import _least_norm_masses

    x = np.linspace(-1.4, 1.28, 27)
    A = np.vstack([np.ones_like(x), x, x**2])
    w = np.where(x < -1.0, 4.0, 0.0) + np.where(x > 1.1, 3.0, 0.0)     # a feasible b
    b = A @ w
    m = _least_norm_masses(A, b)
    assert m is not None and m.min() >= 0.0
    # the solver's stopping rule, |A m - b| <= 1e-12 max |b| (Newton ends far below it)
    np.testing.assert_allclose(A @ m, b, rtol=0.0, atol=1e-12 * np.abs(b).max())
    ref = minimize(lambda v: v @ v, w, jac=lambda v: 2 * v, method="SLSQP",
                   bounds=[(0, None)] * x.size,
                   constraints={"type": "eq", "fun": lambda v: A @ v - b, "jac": lambda v: A},
                   options={"ftol": 1e-14, "maxiter": 500})
    np.testing.assert_allclose(m, ref.x, atol=1e-6 * m.max())
    # infeasible: the second moment beyond what masses on [x0, x1] can hold
    assert _least_norm_masses(A, np.array([1.0, 0.0, 10.0])) is None


def test_lumped_balance_is_the_former_model():
    # fuselage_balance="lumped": the masses close mass and CG only and one CONM2 at the CG grid
    # carries the rest of Iyy; "distributed": that CONM2 keeps only the lateral spread.  Both
    # close the document's mass, CG, Iyy and Ixz (table 4.4, fig. 4.7, sec. 4.1.2) to 1e-9
    from flutterlab.fem import assemble, mass_properties

    ref = load_reference()["model"]
    for balance, lumped_iyy in (("lumped", (40.0, 50.0)), ("distributed", (0.0, 1e-6))):
        m = build_xdia("backward", XdiaParams(fuselage_balance=balance))
        g = assemble(m)
        mp = mass_properties(g.Mgg, g.dofmap, g.geom, wtmass=g.wtmass)
        assert mp.total == pytest.approx(ref["mass_total_kg"], rel=1e-9)
        np.testing.assert_allclose(mp.cg, ref["cg_m"], atol=1e-9)
        assert mp.inertia_cg[1, 1] == pytest.approx(ref["inertia_kgm2"][1][1], rel=1e-9)
        assert mp.inertia_cg[0, 2] == pytest.approx(ref["inertia_kgm2"][0][2], rel=1e-9)
        cg_conm2 = [e for e in m.masses.values() if isinstance(e, Conm2) and e.mass == 0.0]
        assert len(cg_conm2) == 1
        assert lumped_iyy[0] <= cg_conm2[0].I[2] <= lumped_iyy[1]


def test_bad_config_unknown_parameter_and_fidelity():
    with pytest.raises(ModelError, match="config"):
        build_xdia("sideways")
    with pytest.raises(ModelError, match="unknown X-DIA parameter"):
        XdiaParams().replace(wingspan=2.0)
    with pytest.raises(ModelError, match="params must be XdiaParams"):
        build_xdia("backward", {"GJ": 1.0})
    with pytest.raises(ModelError, match="wing_fidelity") as e:
        build_xdia("backward", XdiaParams(wing_fidelity="plate"))
    assert e.value.field == "wing_fidelity"


def test_packaged_data_files_exist():
    for name in ("reference.yaml", "geometry_estimates.yaml", "component_frames.csv",
                 "gvt_config1_forward.csv", "gvt_config2_backward.csv", "gvt_rigid_modes.csv"):
        assert data_path(name).stat().st_size > 0
    with pytest.raises(ModelError):
        data_path("nope.csv")


# --------------------------------------------------------------------------- structure


def _dependents(model):
    out = {}
    for r in model.rigid.values():
        if isinstance(r, Rbe2):
            for g in r.gm:
                out[g] = r
    return out


def test_sensor_grids_have_the_documents_ids_and_follow_the_spar(backward, ref):
    # fig. 3.6 / reference.yaml sensors: 2901, 2902, 2905, 2906 left; 22, 23, 25, 26 right
    s = ref["sensors"]
    ids = {s["left_wing"]["leading_edge_tip"], s["left_wing"]["trailing_edge_tip"],
           *s["left_wing"]["near_aileron"], s["right_wing"]["leading_edge_tip"],
           s["right_wing"]["trailing_edge_tip"], *s["right_wing"]["near_aileron"]}
    assert ids == {2901, 2902, 2905, 2906, 22, 23, 25, 26}
    assert ids == {g for side in SENSORS.values() for v in side.values()
                   for g in np.atleast_1d(v)}
    dep = _dependents(backward)
    for g in ids:
        assert g in backward.grids
        assert dep[g].cm == "123456"
        side = 1 if g < 100 else -1
        assert np.sign(backward.grid_xyz_basic(g)[1]) == side
    # leading-edge sensors ahead of the trailing-edge ones (x towards the tail, table 3.2)
    assert backward.grid_xyz_basic(22)[0] < backward.grid_xyz_basic(23)[0]
    assert backward.grid_xyz_basic(2901)[0] < backward.grid_xyz_basic(2902)[0]


def test_four_bolt_springs_of_table_4_3(backward):
    # table 4.3: left/right forward/backward bolts, Tz, 5e5 N/m each
    bolts = [e for e in backward.elements.values() if isinstance(e, Celas) and e.g2 is not None]
    assert len(bolts) == 4
    for e in bolts:
        assert (e.c1, e.c2) == (3, 3) and e.k == 5.0e5
        assert np.allclose(backward.grid_xyz_basic(e.g1), backward.grid_xyz_basic(e.g2))


def _slide(model):
    return [m for m in model.masses.values() if isinstance(m, Conm2) and m.mass == 0.2]


def test_sliding_mass_on_one_of_two_nodes_015_m_apart(backward, forward):
    # sec. 2.1.2 / 2.2.5: 200 g on the backward or forward node, travel about 15 cm
    mb, mf = _slide(backward), _slide(forward)
    assert len(mb) == len(mf) == 2  # one per pod
    for a, b in zip(sorted(mb, key=lambda m: m.eid), sorted(mf, key=lambda m: m.eid),
                    strict=True):
        assert a.eid == b.eid and a.nid != b.nid
        d = backward.grid_xyz_basic(a.nid) - backward.grid_xyz_basic(b.nid)
        assert d[0] == pytest.approx(0.15, abs=1e-12) and abs(d[1]) + abs(d[2]) < 1e-12
    # everything else is the same model
    assert set(backward.grids) == set(forward.grids)
    assert set(backward.elements) == set(forward.elements)


def test_hinges_spoint_mpc_and_actuator_spring(backward):
    # sec. 2.2.4 / table 2.1: hinge end Tx, Ty, Tz; sleeve end Tx, Tz; the SPOINT is the
    # relative rotation (MPC); actuator stiffness 200 N m/rad (sec. 6.1.2)
    lay = xdia_layout()
    sp = lay["hinge_spoints"]
    assert backward.spoints == set(sp.values())
    mpcs = backward.mpcs[lay["mpc_set"]]
    assert len(mpcs) == 6 * len(sp)
    for s in sp.values():
        terms = [t for m in mpcs for t in m.terms if t[0] == s]
        assert terms == [(s, 0, -1.0)]
        springs = [e for e in backward.elements.values() if isinstance(e, Celas) and e.g1 == s]
        assert len(springs) == 1 and springs[0].k == 200.0 and springs[0].g2 is None
    # each surface: 3 hinge translation equations on coincident grids in the hinge frame
    for m in mpcs[:3]:
        (a, ca, _), (b, cb, _) = m.terms
        assert ca == cb and np.allclose(backward.grid_xyz_basic(a), backward.grid_xyz_basic(b))
        assert backward.grids[a].cd == backward.grids[b].cd != 0


def test_aero_mesh_boxes_and_reference_values(backward, ref):
    # sec. 2.2.3: wing 24 spanwise x 10 chordwise; sec. 2.2.4: aileron 10 x 6; AERO REFC
    # 0.244 (sec. 4.1.3), sea level, MKAERO at Mach 0 covering k 0.01-1, PK over 10-60 m/s
    am = backward.aero
    lay = xdia_layout()["caero1"]
    for side in ("right", "left"):
        wing = [am.caero1[i] for i in lay[f"{side}_wing"]]
        ail = am.caero1[lay[f"{side}_aileron"]]
        strips = sum(c.nspan for c in wing)
        # the panel ahead of the aileron shares its 10 strips with the aileron panel
        assert strips == 24 and all(c.nchord == 10 for c in wing)
        assert (ail.nspan, ail.nchord) == (10, 6)
        fwd = am.caero1[lay[f"{side}_wing"][1]]
        assert fwd.nspan == ail.nspan
        np.testing.assert_allclose(fwd.p1 + [fwd.x12, 0, 0], ail.p1, atol=1e-12)
    assert am.ref.refc == ref["model"]["reference_chord_m"]
    assert am.ref.rhoref == 1.225
    ks = am.kfreqs(0.0)
    assert list(am.machs) == [0.0] and ks.min() <= 0.01 and ks.max() >= 1.0
    fl = am.flutter[xdia_layout()["flutter"]]
    assert fl.method == "PK"
    assert fl.rfreq_or_velocity.min() == 10.0 and fl.rfreq_or_velocity.max() == 60.0
    assert {s.label for s in am.aesurf.values()} == {"AILR", "AILL", "ELEV", "RUDDER"}
    # every box is driven by a spline
    from flutterlab.aero.build import build_aero
    ag = build_aero(backward, am)
    assert ag.covered.all()


def test_gvt_damping_table_is_table_3_4(backward):
    # SDAMP -> TABDMP1 CRIT: the measured damping ratios (tables 3.1 and 3.4, configuration 2)
    sc = backward.subcases[0]
    kind, f, z = backward.aero.tabdmp1[sc.sdamp]
    assert kind == "CRIT"
    i = int(np.flatnonzero(f == 5.20)[0])
    assert z[i] == pytest.approx(0.0017)          # table 3.4 mode 1: 5.20 Hz, 0.17 %
    assert z[np.flatnonzero(f == 7.43)[0]] == pytest.approx(0.0114)
    assert z[np.flatnonzero(f == 2.58)[0]] == pytest.approx(0.0023)   # table 3.1 mode 2
    assert build_xdia("backward", XdiaParams(structural_damping="none")).subcases[0].sdamp \
        is None


@pytest.mark.parametrize("wing", ["stick", "shell"])
def test_the_model_is_mirror_symmetric(wing):
    # every left grid (wing, pod, aileron: right id + 1000; tailplane and elevator likewise) is
    # its right twin mirrored in y, and each mode moves the left hinges (SPOINTs 9002, 9004) as
    # its mirror image moves the right ones (9001, 9003): the control surfaces are driven at
    # the same (inboard) end on both sides.  The left ones were once driven at their outboard
    # end, and every left-aileron response was ~25 % off the right's.  Tolerance: round-off of
    # the eigenvectors, 1e-7 of the largest hinge rotation of the mode (seen: 4e-9 on the shell
    # level's ~1e4 DOFs with modes 1 % apart; the old asymmetry was 10-20 %)
    from flutterlab.fem import solve_modes

    m = build_xdia("backward", XdiaParams(wing_fidelity=wing))
    right = [g for g in m.grids if 300 <= g < 1000 and g + 1000 in m.grids]
    assert len(right) > 80
    for g in right:
        np.testing.assert_allclose(m.grid_xyz_basic(g + 1000),
                                   m.grid_xyz_basic(g) * [1.0, -1.0, 1.0], atol=1e-12)
    modes = solve_modes(m, 20)
    rows = {p: int(np.flatnonzero(modes.dof_point == p)[0]) for p in (9001, 9002, 9003, 9004)}
    for j in range(4, 20):
        h = {p: modes.phi_g[i, j] for p, i in rows.items()}
        scale = max(abs(v) for v in h.values())
        for r, left in ((9001, 9002), (9003, 9004)):
            assert abs(abs(h[r]) - abs(h[left])) <= 1e-7 * scale, (j + 1, h)
