"""The X-DIA model's second fidelity level: the omega-section wing spar in shells
(``XdiaParams(wing_fidelity="shell")``, reference document sec. 4.1.1, fig. 4.2), against the
document's plate model (table 4.5 frequencies, sec. 4.1.3 mode descriptions and flutter speed)
and against the stick model it replaces (interface grids, mass and CG).

Figures: fig. 4.2 wall thicknesses through ``data/reference.yaml`` (``model.wing_spar.
fem_thickness_mm``: side flanges 3.6, upper web 3.2, vertical webs 3.6 mm; density 2717
kg/m^3); table 4.5 (mass backward, plate model): rigid 0.307-3.369 Hz, first bending 5.589,
anti-symmetric torsion 6.851, symmetric torsion 6.867 Hz; sec. 4.1.3: plate-model flutter with
the mass backward at about 32 m/s (sec. 4.2: 32.5 m/s), none with it forward.  The wing root is the document's solid
clamp (sec. 4.1.1, ``XdiaParams.clamp = "solid"``, the default: CHEXA semi-clamps, GLUE as
coincident-grid springs, RBE2 to the fuselage; tests/examples/test_xdia_clamp.py).  The
document gives no section widths/heights: ``XdiaParams.spar_web_width`` / ``spar_web_height``
are *tuned* to table 4.5 modes 5-7 (PARAM_STATUS), so those three frequencies are calibrated
(held within 3 %), not predictions; ``spar_flange_width`` and the clamp's dimensions
(clamp_estimates.yaml ``clamp``) are estimates.  Not targets (predictions): table 4.9, the
document's first update (table 4.8 thicknesses), and the flutter speed.
"""

from __future__ import annotations

import numpy as np
import pytest

from flutterlab.examples.xdia import SENSORS, XdiaParams, build_xdia, load_reference
from flutterlab.examples.xdia.builder import CLAMP_IDS, SHELL_PIDS
from flutterlab.fem import assemble, solve_modes
from flutterlab.fem.mass_properties import mass_properties
from flutterlab.model.cards import Cbar, Cshell, Pshell, Rbe2, Rbe3

SHELL = XdiaParams(wing_fidelity="shell")
# table 4.5 (plate model, mass backward): modes 5, 6, 7
TABLE_4_5_BENDING, TABLE_4_5_TORSION_A, TABLE_4_5_TORSION_S = 5.589, 6.851, 6.867


@pytest.fixture(scope="module")
def shell():
    return build_xdia("backward", SHELL)


@pytest.fixture(scope="module")
def stick():
    return build_xdia("backward")


@pytest.fixture(scope="module")
def shell_modes(shell):
    return solve_modes(shell, 20)


def _kind(m, j):
    """Bending / torsion, symmetric / anti-symmetric, from the tip accelerometers (fig. 3.6:
    22/23 right, 2901/2902 left; z of the leading- and trailing-edge sensors)."""
    sb = m.shapes_basic()
    row = {g: i for i, g in enumerate(m.grid_ids)}
    z = {g: sb[row[g], 2, j] for g in (22, 23, 2901, 2902)}
    br, tr = 0.5 * (z[22] + z[23]), z[22] - z[23]
    bl, tl = 0.5 * (z[2901] + z[2902]), z[2901] - z[2902]
    if max(abs(br), abs(tr)) < 1e-3 * np.abs(m.phi_g[:, j]).max():
        return "other"
    if abs(br) > abs(tr):
        return "bending " + ("S" if br * bl > 0 else "A")
    return "torsion " + ("S" if tr * tl > 0 else "A")


def test_shell_spar_cards(shell, stick):
    # sec. 4.1.1: CQUAD4 + PSHELL, one PSHELL per spar part (the SOL 200 design variables of
    # sec. 4.2: side flanges, upper web, vertical webs); fig. 4.2 thicknesses, E 72 GPa, 2717
    t_mm = load_reference()["model"]["wing_spar"]["fem_thickness_mm"]
    assert (t_mm["upper_web"], t_mm["vertical_webs"], t_mm["side_flanges"]) == (3.2, 3.6, 3.6)
    quads = [e for e in shell.elements.values() if isinstance(e, Cshell)]
    assert quads and all(e.card == "CQUAD4" for e in quads)
    # the free spar's three PSHELLs; the spar's end inside the solid clamp's insert is on
    # massless copies (SHELL_PIDS + 10, test_xdia_clamp.py)
    off = CLAMP_IDS["insert_pid_offset"]
    assert {e.pid for e in quads} == {q for v in SHELL_PIDS.values() for q in (v, v + off)}
    quads = [e for e in quads if e.pid in SHELL_PIDS.values()]
    for part, pid in SHELL_PIDS.items():
        ps = shell.properties[pid]
        assert isinstance(ps, Pshell)
        assert ps.t == pytest.approx(t_mm[part] * 1e-3, rel=1e-12)
        mat = shell.materials[ps.mid1]
        assert mat.E == pytest.approx(72.0e9) and mat.rho == pytest.approx(2717.0)
    # 8 segments per ring (2 flanges, 2 x 2 vertical-web, 2 upper-web), both wings
    assert sum(e.pid == SHELL_PIDS["upper_web"] for e in quads) * 2 == \
        sum(e.pid == SHELL_PIDS["vertical_webs"] for e in quads)
    # no wing CBAR left (pid 2 = the stick's spar), fuselage and tail sticks unchanged
    assert not [e for e in shell.elements.values() if isinstance(e, Cbar) and e.pid == 2]
    assert len([e for e in stick.elements.values() if isinstance(e, Cbar) and e.pid == 2]) > 0


def test_interface_grids_as_the_stick(shell, stick):
    # same station, sensor (fig. 3.6), pod and aileron grid ids at the same positions
    keep = [g for g in stick.grids if 300 <= g < 330 or 1300 <= g < 1330
            or 500 <= g < 700 or 1500 <= g < 1700]
    keep += [g for side in SENSORS.values() for g in
             (side["leading_edge_tip"], side["trailing_edge_tip"], *side["near_aileron"])]
    for g in keep:
        assert g in shell.grids, g
        np.testing.assert_allclose(shell.grid_xyz_basic(g), stick.grid_xyz_basic(g),
                                   atol=1e-12)
    # each station grid: RBE2 on the tip section (the pod's rigid section), RBE3 elsewhere,
    # the root station too (its ring is glued to the solid clamp)
    rbe3_ref = {r.refgrid for r in shell.rigid.values() if isinstance(r, Rbe3)}
    for base in (300, 1300):
        st = sorted(g for g in stick.grids if base <= g < base + 30)
        assert set(st[:-1]) <= rbe3_ref and st[-1] not in rbe3_ref
    # the aero model has the stick's panels and splines (ids, boxes); the aileron, tail and
    # fin splines are the stick's; the wing's other panels are surface splines
    # (test_surface_splines_fig_4_4)
    assert set(shell.aero.caero1) == set(stick.aero.caero1)
    assert set(shell.aero.splines) == set(stick.aero.splines)
    for sid, sp in stick.aero.splines.items():
        sh = shell.aero.splines[sid]
        np.testing.assert_array_equal(sh.boxes, sp.boxes)
        if sh.card == sp.card:
            np.testing.assert_array_equal(sh.grids, sp.grids)
        else:
            assert (sh.card, sp.card) == ("SPLINE1", "SPLINE2")
            assert sh.caero % 100000 in (1, 1001, 3001)   # wing panels, not the aileron's


def test_beam_splines_are_the_sticks():
    # shell_splines="beam": the stick level's offset grids and SPLINE2 cards, unchanged
    shell = build_xdia("backward", SHELL.replace(shell_splines="beam"))
    stick = build_xdia("backward")
    for g in (g for g in stick.grids if 330 <= g < 392 or 1330 <= g < 1392):
        np.testing.assert_allclose(shell.grid_xyz_basic(g), stick.grid_xyz_basic(g),
                                   atol=1e-12)
    for sid, sp in stick.aero.splines.items():
        assert shell.aero.splines[sid].card == sp.card
        np.testing.assert_array_equal(shell.aero.splines[sid].grids, sp.grids)


def test_surface_splines_fig_4_4(shell):
    # Sec. 4.1.1, figs. 4.3 / 4.4: per sector a node at the cover's bolt (mid-span of the
    # sector, on the spar axis) held by an RBE3 on the translations of the surrounding spar
    # shell nodes only, its 4 corner nodes RBE2 on it; SPLINE1 on these nodes.
    from flutterlab.aero.build import build_aero
    from flutterlab.examples.xdia.builder import _wing_planform
    from flutterlab.fem.dofs import DofMap

    p = SHELL
    rbe3 = {r.refgrid: r for r in shell.rigid.values() if isinstance(r, Rbe3)}
    rbe2 = {r.gn: r for r in shell.rigid.values() if isinstance(r, Rbe2)}
    edges = np.linspace(p.wing_root_y, p.semi_span, p.n_sectors + 1)
    for base, side, shell_ids in ((330, +1, range(3000, 4000)), (1330, -1, range(4000, 5000))):
        pf = _wing_planform(p, side)
        for k, (e0, e1) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
            bolt = base + 5 * k
            np.testing.assert_allclose(shell.grid_xyz_basic(bolt), pf.spar(0.5 * (e0 + e1)),
                                       atol=1e-12)
            (w, comps, grids), = rbe3[bolt].groups
            assert comps == "123" and grids and set(grids) <= set(shell_ids)
            assert set(rbe2[bolt].gm) == {bolt + 1, bolt + 2, bolt + 3, bolt + 4}
            y = np.abs([shell.grid_xyz_basic(bolt + j)[1] for j in range(1, 5)])
            assert np.all((y > e0) & (y < e1))     # inside the sector: no coincident corners
    # each wing panel's surface spline carries a linear field of its nodes, a + b x + c y
    # along the panel's normal (3 deg dihedral), exactly to its boxes (the IPS reproduces
    # planes: Harder & Desmarais 1972): rigid heave and pitch reach the air; the boxes' R2
    # is the slope -b.  Tolerance: round-off of the IPS solve over ~30 nodes 9 mm..0.6 m
    # apart (condition below 1e8: 1e-9 of fields of 1e-2)
    dofmap = DofMap.from_model(shell)
    ag = build_aero(shell, shell.aero, dofmap)
    gids = np.array(sorted(shell.grids))
    xyz = np.array([shell.grid_xyz_basic(g) for g in gids])
    pts, normal = ag.box_points_basic(), ag.box_frames_basic()[:, 2]
    a, b, c = 0.01, -0.02, 0.03
    panels = 0
    for sp in shell.aero.splines.values():
        if sp.card != "SPLINE1" or sp.caero >= 320001:      # the fin's own surface splines
            continue
        rows = np.searchsorted(ag.mesh.box_id, sp.boxes)
        n = normal[rows[0]]
        np.testing.assert_allclose(normal[rows], np.broadcast_to(n, (rows.size, 3)), atol=1e-12)
        u = np.zeros(dofmap.ndof)
        u[dofmap.grid_dofs(gids)[:, :3]] = (a + b * xyz[:, :1] + c * xyz[:, 1:2]) * n
        uk = ag.Gkg @ u
        np.testing.assert_allclose(uk[2 * rows], a + b * pts[rows, 0] + c * pts[rows, 1],
                                   atol=1e-9)
        np.testing.assert_allclose(uk[2 * rows + 1], -b, atol=1e-9)
        panels += 1
    assert panels == 6                       # inboard, ahead of the aileron, outboard x 2
    assert ag.covered.all()


def _gpwg(model):
    # the GPWG of solve_modes (Modes.mass) without the eigensolution it does not depend on
    gm = assemble(model)
    return mass_properties(gm.Mgg, gm.dofmap, gm.geom, grdpnt=model.param("GRDPNT"),
                           wtmass=gm.wtmass)


@pytest.mark.parametrize("config", ["backward", "forward"])
def test_mass_and_cg_as_the_stick(config):
    # total mass (table 4.4, 59.42 kg) and CG (fig. 4.7) as the stick model's: the shells plus
    # the PSHELL NSM carry the stick's spar mass, the section's centroid on the axis (1e-6);
    # the solid clamp is massless (test_xdia_clamp.py)
    a, b = _gpwg(build_xdia(config, SHELL)), _gpwg(build_xdia(config))
    assert a.total == pytest.approx(b.total, rel=1e-6)
    assert a.total == pytest.approx(59.42, rel=1e-6)
    np.testing.assert_allclose(a.cg, b.cg, atol=1e-6)
    np.testing.assert_allclose(a.cg, [-0.779, 0.0, 0.077], atol=1e-6)


def test_rigid_suspension_modes(shell_modes):
    # table 4.5 modes 1-4: 0.307-3.369 Hz; suspension springs as the stick's: 0.2-4 Hz
    f = shell_modes.freq_hz
    assert np.all((f[:4] > 0.2) & (f[:4] < 4.0))
    assert f[4] > 4.0


def test_bending_and_torsions_calibrated_to_table_4_5(shell_modes):
    # table 4.5: first bending 5.589, torsions 6.851 (anti-symmetric) / 6.867 Hz (symmetric),
    # sec. 4.1.3 mode descriptions.  CALIBRATED, not predictions: the section's widths
    # (spar_web_width 15.5 mm, spar_web_height 12 mm; PARAM_STATUS "tuned") were set to these
    # three frequencies.  flutterlab (this version, solid clamp): 5.49, 6.70 (A), 7.01 (S) Hz
    # (-1.8 / -2.2 / +2.1 %; the former 30 x 10 mm estimate: 5.21 / 7.19 / 7.52, -6.8 / +5.0 /
    # +9.5 %); with the rigid clamp (clamp="rigid") 5.74, 6.73, 7.10 Hz.
    # Tolerance 3 % (issue 17): no section brings both torsions closer, as the model's
    # torsions stay 0.31 Hz apart (the document's 0.016 Hz): the backward sliding mass couples
    # the symmetric torsion with the symmetric bending (0.06 Hz apart with the mass removed,
    # 0.09 Hz with the slide's travel centred 5 cm ahead of the spar, slide_center -0.05).
    f = shell_modes.freq_hz
    # modes 5-7 as in table 4.5 / sec. 4.1.3: bending, anti-symmetric torsion, symmetric
    # torsion (mode 8, the fin bending, carries "slight bending + torsion of the wing")
    kinds = [_kind(shell_modes, j) for j in range(4, 7)]
    assert kinds == ["bending S", "torsion A", "torsion S"], kinds
    ta, ts = 5, 6
    assert f[4] == pytest.approx(TABLE_4_5_BENDING, rel=0.03)
    assert f[ta] == pytest.approx(TABLE_4_5_TORSION_A, rel=0.03)
    assert f[ts] == pytest.approx(TABLE_4_5_TORSION_S, rel=0.03)
    assert f[4] < min(f[ta], f[ts])                     # bending below both torsions
    assert abs(f[ta] - f[ts]) / f[ta] < 0.10            # two close torsions


def test_first_update_thicknesses_table_4_9(monkeypatch):
    # PREDICTION (not a target of the section tuning): the document's first update (sec. 4.3,
    # table 4.8: upper web 2.6, vertical webs 4.0, side flanges 4.0 mm, the mass kept) moves
    # its plate model to 5.55 / 7.28 / 7.31 Hz (table 4.9: bending -0.7 %, torsions +6.3 /
    # +6.5 %).  The tuned section with those thicknesses: 5.50 / 7.13 / 7.44 Hz (-0.9 / -2.1 /
    # +1.8 %; the former 30 x 10 mm estimate moved its torsions +0.8 / +0.9 % only, to 7.25 /
    # 7.59 Hz).  Tolerance 3 %: the calibration's own residual (above), the same torsion split.
    from flutterlab.examples.xdia import builder

    monkeypatch.setattr(builder, "_shell_thicknesses",
                        lambda: {"upper_web": 2.6e-3, "vertical_webs": 4.0e-3,
                                 "side_flanges": 4.0e-3})
    m = solve_modes(build_xdia("backward", SHELL), 8)
    assert [_kind(m, j) for j in range(4, 7)] == ["bending S", "torsion A", "torsion S"]
    np.testing.assert_allclose(m.freq_hz[4:7], [5.55, 7.28, 7.31], rtol=0.03)


def test_solid_clamp_against_rigid(shell_modes):
    # the solid clamp's compliance lowers the first bending (rigid clamp, clamp="rigid": 5.74
    # Hz; solid 5.49 Hz) and barely touches the torsions (6.73 / 7.11 -> 6.70 / 7.01 Hz): the
    # clamp's GJ is ~150x the spar's over 0.3 of its length, its flap EI only ~12x
    fr = solve_modes(build_xdia("backward", SHELL.replace(clamp="rigid")), 8).freq_hz
    fs = shell_modes.freq_hz
    assert fs[4] < 0.98 * fr[4]
    np.testing.assert_allclose(fs[5:7], fr[5:7], rtol=0.02)
    np.testing.assert_allclose(fs[:4], fr[:4], rtol=0.01)     # suspension modes


@pytest.mark.slow       # three SOL 145 runs (two of the shell model): ~17 s
def test_shell_flutter_backward_and_forward():
    # PREDICTION (no parameter tuned to it).  Sec. 4.1.3 / 4.2: the plate model flutters with
    # the mass backward at 32.5 m/s (bending and symmetric torsion), none forward; its stick
    # model at 45.5 m/s (sec. 2.4; reference.yaml ``flutter``).  flutterlab (solid clamp,
    # the surface splines of fig. 4.4): 25.4 m/s at 6.36 Hz (the stick's beam splines: 25.9;
    # rigid clamp: 24.1), the stick 37.2 m/s; forward none below 58.  The shell level's own
    # contribution, the stick-to-plate drop, is the document's: 25.4 / 37.2 = 0.68 against
    # 32.5 / 45.5 = 0.71 (within 10 %).  The absolute speed inherits the
    # stick level's offset (37.2 against 45.5 m/s, -18 %: the common mass, pod and aero model),
    # hence the 25 % band on it.
    from flutterlab.flutter.sol145 import run_sol145

    ref = load_reference()["flutter"]
    onsets = {}
    for name, config, params in (("backward", "backward", SHELL), ("forward", "forward", SHELL),
                                 ("stick", "backward", XdiaParams())):
        r = run_sol145(build_xdia(config, params))
        assert not r.messages
        onsets[name] = [c for c in r.subcases[0].crossings
                        if c.direction == "onset" and c.kind == "flutter"
                        and c.velocity < 60.0]
    assert onsets["backward"], "no flutter below 60 m/s with the mass backward"
    c = min(onsets["backward"], key=lambda c: c.velocity)
    stick = min(onsets["stick"], key=lambda c: c.velocity)
    assert c.reliable and stick.reliable
    assert c.velocity == pytest.approx(ref["plate_backward_mps"], rel=0.25)
    assert c.velocity / stick.velocity == pytest.approx(
        ref["plate_backward_mps"] / ref["stick_backward_mps"], rel=0.10)
    assert not [c for c in onsets["forward"] if c.velocity < 50.0]


def test_shell_deck_round_trip(shell, shell_modes, tmp_path):
    # the shell model as a NASTRAN deck (CQUAD4, PSHELL, RBE3, the clamp's CHEXA, PSOLID,
    # GRID PS 456 and CELAS2 glue cards) reads back to the same
    # modes (1e-6 relative: the 16-character fields round at ~1e-7)
    from flutterlab.io import read_bdf
    from flutterlab.io.write_bdf import write_bdf

    write_bdf(shell, tmp_path / "xdia_shell.bdf")
    f = solve_modes(read_bdf(tmp_path / "xdia_shell.bdf"), 8).freq_hz
    np.testing.assert_allclose(f, shell_modes.freq_hz[:8], rtol=1e-6)
