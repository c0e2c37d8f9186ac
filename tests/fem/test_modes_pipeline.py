"""The modal pipeline on models built in Python: assembly, constraints, eigen solution, errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from flutterlab.errors import FlutterlabError, ModelError, UnsupportedCardError
from flutterlab.fem import solve_modes
from flutterlab.io import read_bdf
from flutterlab.io.results import load_modes, save_modes
from flutterlab.model import Model
from flutterlab.model.cards import (
    Cbar,
    Celas,
    Cmass,
    Conm2,
    CoordSys,
    Mat1,
    Mpc,
    Pbar,
    Rbar,
    Rbe2,
    Rbe3,
)

E, NU, RHO = 70e9, 0.3, 2700.0
A, I = 1e-4, 1e-9


def beam_model(n=20, L=1.0, cd=0, axis=(1.0, 0.0, 0.0), torsion_inertia=False):
    m = Model()
    m.add_material(Mat1(1, E, None, NU, RHO))
    m.add_property(Pbar(1, 1, A, I, I, 0.0, 2 * I))
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    for i in range(n + 1):
        m.add_grid(i + 1, axis * L * i / n, cd=cd)
    v = np.cross(axis, [0, 0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0, 0])
    for i in range(n):
        m.add_element(Cbar(i + 1, 1, i + 1, i + 2, x=v))
    if torsion_inertia:
        # CBAR lumped mass carries no torsional inertia (as NASTRAN): add it as CONM2s
        Ip = RHO * 2 * I * L / n
        for i in range(n + 1):
            w = 0.5 if i in (0, n) else 1.0
            m.add_mass(Conm2(1000 + i, i + 1, 0, 0.0, I=w * Ip * np.array([1, 0, 1, 0, 0, 1.0])))
    return m


def test_free_free_beam_has_six_rigid_modes():
    m = beam_model(40, torsion_inertia=True)
    m.params["COUPMASS"] = 1
    modes = solve_modes(m, 10)
    assert modes.info.n_rigid == 6
    assert np.all(np.abs(modes.freq_hz[:6]) < 1e-3)
    # first free-free bending: (beta L)^2 = 22.373 (Blevins, Formulas for Natural Frequency, tab 8-1)
    f = 22.3733 / (2 * np.pi) * np.sqrt(E * I / (RHO * A))
    assert modes.freq_hz[6] == pytest.approx(f, rel=2e-3)


def test_cantilever_in_rotated_cd_frame_is_frame_independent():
    base = beam_model(10)
    base.add_spc(1, [1], "123456")
    base.subcases.append(__import__("flutterlab.model.cards", fromlist=["Subcase"]).Subcase(1, spc=1))
    ref = solve_modes(base, 4).freq_hz
    rot = beam_model(10, cd=5, axis=(1.0, 1.0, 0.3))
    c, s = np.cos(0.7), np.sin(0.7)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    rot.add_coord(CoordSys(5, "R", np.zeros(3), R))
    rot.add_spc(1, [1], "123456")
    rot.subcases = list(base.subcases)
    f = solve_modes(rot, 4).freq_hz
    # each solve's round-off: eps (||Kaa|| + lambda ||Maa||) ||phi||^2 / (2 lambda) = 2.2e-9
    # on f1 of this beam (cond(Kaa) 2e7); measured 7e-13
    np.testing.assert_allclose(f, ref, rtol=1e-8)


def test_rbe2_rigid_plate_and_conm2_offset():
    # a CONM2 hung on an RBE2 spider: the rigid body about the independent grid carries the
    # mass at its offset; spring k on plunge and pitch at grid 1 -> omega^2 from a 2x2 problem
    m = Model()
    m.add_grid(1, [0, 0, 0])
    m.add_grid(2, [1.0, 0, 0])
    m.add_rigid(Rbe2(10, 1, "123456", (2,)))
    m.add_mass(Conm2(20, 2, 0, 2.0))
    m.add_element(Celas(30, 100.0, 1, 3))
    m.add_element(Celas(31, 50.0, 1, 5))
    m.add_spc(1, [1], "1246")
    from flutterlab.model.cards import Subcase
    m.subcases.append(Subcase(1, spc=1))
    modes = solve_modes(m)
    # u3(2) = u3(1) - 1.0 * th5(1): M = 2 [[1, -1], [-1, 1]], K = diag(100, 50)
    K = np.diag([100.0, 50.0])
    M = 2.0 * np.array([[1.0, -1.0], [-1.0, 1.0]])
    # M singular (rank 1): one finite root  lambda = 1/(e^T K^-1 e / 2) with e = (1, -1)
    e = np.array([1.0, -1.0])
    lam = 1.0 / (2.0 * e @ np.linalg.solve(K, e))
    assert modes.n == 1
    assert modes.eigenvalues[0] == pytest.approx(lam, rel=1e-10)
    assert np.allclose(M.shape, (2, 2))


def test_rbar_chain_equals_single_rigid_link():
    # bah_plane style chain 1 -> 2 -> 3 of RBARs with a mass at 3; equals an RBE2 1 -> 3
    def build(chain):
        m = Model()
        for i, x in enumerate(([0, 0, 0], [0, 1.0, 0], [0.5, 2.0, -0.3])):
            m.add_grid(i + 1, x)
        if chain:
            m.add_rigid(Rbar(1, 1, 2, "123456", "", "", ""))
            m.add_rigid(Rbar(2, 2, 3, "123456", "", "", ""))
        else:
            m.add_rigid(Rbe2(1, 1, "123456", (2, 3)))
        m.add_mass(Conm2(5, 3, 0, 3.0, I=np.array([1.0, 0, 2.0, 0, 0, 3.0])))
        for c in range(1, 7):
            m.add_element(Celas(10 + c, 10.0 * c, 1, c))
        return solve_modes(m).eigenvalues

    np.testing.assert_allclose(build(True), build(False), rtol=1e-10)


def test_rbe3_reference_follows_weighted_average():
    # RBE3 reference at the centroid of 4 grids with translations only: a mass on the
    # reference point sees the average plunge; springs on the 4 grids in z.
    m = Model()
    pts = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]
    for i, p in enumerate(pts):
        m.add_grid(i + 1, p)
        m.add_element(Celas(10 + i, 25.0, i + 1, 3))
    m.add_grid(9, [0, 0, 0])
    m.add_rigid(Rbe3(50, 9, "3", [(1.0, "123", (1, 2, 3, 4))]))
    m.add_mass(Conm2(60, 9, 0, 4.0))
    modes = solve_modes(m)  # AUTOSPC constrains the grids' unconnected DOFs
    # plunge only: reference w = mean(w_i); the grids are massless: K_eff = 4 * 25 * ... the
    # reference is a weighted average, so stiffness seen at it is sum k_i with w_i = w: 100
    assert modes.n == 1
    assert modes.eigenvalues[0] == pytest.approx(100.0 / 4.0, rel=1e-10)
    assert modes.info.autospc


def test_mpc_and_spoints():
    # MPC: u(2) = 2 u(1) on scalar points; k on 2, m on 1 -> omega^2 = 4k/m
    m = Model()
    m.add_spoint(1)
    m.add_spoint(2)
    m.add_mpc(Mpc(7, [(2, 0, 1.0), (1, 0, -2.0)]))
    m.add_element(Celas(1, 9.0, 2, 0))
    m.add_mass(Cmass(2, 3.0, 1, 0))
    from flutterlab.model.cards import Subcase
    m.subcases.append(Subcase(1, mpc=7))
    modes = solve_modes(m)
    assert modes.eigenvalues[0] == pytest.approx(4 * 9.0 / 3.0, rel=1e-12)


def test_guyan_reduction_of_spring_chain():
    # 3 grids in series on scalar points, mass only on the ends; ASET the ends: the middle
    # spring pair condenses to k/2 exactly (static condensation is exact for a massless o-set)
    m = Model()
    for s in (1, 2, 3):
        m.add_spoint(s)
    m.add_element(Celas(1, 10.0, 1, 0, 2, 0))
    m.add_element(Celas(2, 10.0, 2, 0, 3, 0))
    m.add_element(Celas(3, 1.0, 1, 0))
    m.add_mass(Cmass(4, 1.0, 1, 0))
    m.add_mass(Cmass(5, 1.0, 3, 0))
    m.asets += [(1, "0"), (3, "0")]
    modes = solve_modes(m)
    assert modes.info.guyan
    K = np.array([[1 + 5.0, -5.0], [-5.0, 5.0]])
    np.testing.assert_allclose(modes.eigenvalues, np.linalg.eigvalsh(K), rtol=1e-10)


def solid_bar(n=20, L=1.0, h=0.05, ps=""):
    """Free-free CHEXA bar along x, ``n`` x 1 x 1 elements of an h x h section."""
    from flutterlab.model.cards import Csolid, Psolid

    m = Model()
    m.add_material(Mat1(1, E, None, NU, RHO))
    m.add_property(Psolid(1, 1))
    gid = lambda i, j, k: 1 + i + (n + 1) * (j + 2 * k)  # noqa: E731
    for k in range(2):
        for j in range(2):
            for i in range(n + 1):
                m.add_grid(gid(i, j, k), [L * i / n, h * j, h * k], ps=ps)
    for i in range(n):
        m.add_element(Csolid(i + 1, 1, (gid(i, 0, 0), gid(i + 1, 0, 0), gid(i + 1, 1, 0),
                                        gid(i, 1, 0), gid(i, 0, 1), gid(i + 1, 0, 1),
                                        gid(i + 1, 1, 1), gid(i, 1, 1))))
    return m


@pytest.mark.parametrize("ps", ["456", ""])
def test_free_free_solid_has_six_rigid_modes(ps):
    # A solid's grids have no rotational stiffness: PS 456 (or AUTOSPC) holds the rotations,
    # and a rigid rotation of the solid moves its translations only.  Such zero roots are
    # rigid-body modes (flutterlab refused every free-free solid model as a mechanism before).
    modes = solve_modes(solid_bar(ps=ps), 20)
    assert modes.info.n_rigid == 6
    assert np.all(np.abs(modes.freq_hz[:6]) < 1e-3 * modes.freq_hz[6])
    # first axial mode of a free-free bar: f = sqrt(E / rho) / (2 L) (Blevins, Formulas for
    # Natural Frequency and Mode Shape, tab. 8-16; lateral inertia (Rayleigh-Love) lowers it by
    # (nu pi r_g / L)^2 / 2 ~ 1e-4 here); 20 linear elements: -0.13 % (2542.5 Hz against 2545.9)
    sb = modes.shapes_basic()
    axial = [j for j in range(6, 20)
             if np.linalg.norm(sb[:, 0, j]) > 0.9 * np.linalg.norm(sb[:, :3, j])]
    assert axial, "no axial mode among the first 14 elastic modes"
    f = np.sqrt(E / RHO) / 2.0
    assert modes.freq_hz[axial[0]] == pytest.approx(f, rel=5e-3)


def test_free_free_solid_same_with_ps_or_autospc():
    # the same a-set (the grid rotations out either way), the same Kaa / Maa: the frequencies
    # differ by the eigensolver's round-off only, eps * lambda_max / lambda (lambda_max /
    # lambda_7 ~ (c / h = 50 kHz / 255 Hz)^2 ~ 4e4 on this mesh: ~1e-11 relative); 1e-9 leaves
    # two decades
    a = solve_modes(solid_bar(ps="456"), 12).freq_hz[6:]
    b = solve_modes(solid_bar(), 12).freq_hz[6:]
    np.testing.assert_allclose(a, b, rtol=1e-9)


def test_mechanism_is_an_error():
    # two rigid bodies joined by a pin about z: the relative rotation has zero stiffness -> a
    # zero-frequency mode that is not rigid-body motion
    m = beam_model(4)
    m.elements[2].pb = 6
    with pytest.raises(ModelError, match="mechanism"):
        solve_modes(m, 8)


def test_massless_model_is_an_error():
    m = Model()
    m.add_spoint(1)
    m.add_element(Celas(1, 1.0, 1, 0))
    with pytest.raises(ModelError, match="massless"):
        solve_modes(m)


def test_missing_property_names_card_and_id():
    m = beam_model(2)
    m.elements[2].pid = 99
    with pytest.raises(ModelError, match=r"CBAR 2.*property 99"):
        solve_modes(m)


def test_zero_length_bar_is_an_error():
    m = beam_model(2)
    m.grids[3].xyz = m.grids[2].xyz.copy()
    with pytest.raises(ModelError, match="CBAR 2"):
        solve_modes(m)


DECK = """SOL 103
CEND
METHOD = 1
SPC = 1
BEGIN BULK
EIGRL   1                       3
GRID    1               0.      0.      0.
GRID    2               1.      0.      0.
CBAR    1       1       1       2       0.      1.      0.
PBAR    1       1       1.-4    1.-9    1.-9            2.-9
MAT1    1       7.+10           .3      2700.
SPC1    1       123456  1
CGAP    2       3       1       2       0.      1.      0.
PGAP    3       0.      0.      1.+5
ENDDATA
"""


def test_unsupported_card_names_card_and_line(tmp_path):
    p = tmp_path / "bad.bdf"
    p.write_text(DECK)
    with pytest.raises(UnsupportedCardError) as ei:
        read_bdf(p)
    msg = str(ei.value)
    assert "CGAP" in msg and "bad.bdf:13" in msg
    model = read_bdf(p, ignore_cards="CGAP,PGAP")  # a gap changes stiffness: named to skip
    assert model.ignored_cards == {"CGAP": 1, "PGAP": 1}
    assert solve_modes(model).n == 3  # lumped: translations of grid 2 carry mass


def test_results_roundtrip_and_no_overwrite(tmp_path):
    modes = solve_modes(beam_model(6, torsion_inertia=True), 8)
    out = tmp_path / "m.h5"
    save_modes(out, modes)
    back = load_modes(out)
    np.testing.assert_allclose(back.freq_hz, modes.freq_hz)
    np.testing.assert_allclose(back.shapes_basic(), modes.shapes_basic())
    with pytest.raises(FlutterlabError, match="force"):
        save_modes(out, modes)
    save_modes(out, modes, force=True)
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_cli_modes_json(tmp_path):
    from typer.testing import CliRunner

    from flutterlab.cli import app

    p = tmp_path / "ok.bdf"
    p.write_text(DECK.replace("CGAP    2       3       1       2       0.      1.      0.\n",
                              "").replace("PGAP    3       0.      0.      1.+5\n", ""))
    res = CliRunner().invoke(app, ["modes", str(p), "--json", "--nmodes", "2"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert set(doc) >= {"modes", "mass"}
    assert len(doc["modes"]) == 2
    assert set(doc["modes"][0]) >= {"mode", "eigenvalue", "freq_hz", "generalized_mass",
                                    "generalized_stiffness"}
    assert set(doc["mass"]) >= {"total", "cg", "inertia_cg"}
    bad = CliRunner().invoke(app, ["modes", str(tmp_path / "none.bdf")])
    assert bad.exit_code == 2
