"""The shell level's solid wing-fuselage clamp (``XdiaParams(wing_fidelity="shell")``, default
``clamp="solid"``; reference document sec. 4.1.1 "Clamp", table 4.1): CHEXA semi-clamps around
the omega spar's end (dimensions: data/clamp_estimates.yaml, estimates), the document's
GLUE as coincident-grid CELAS2 springs, the end section an RBE2 on the fuselage beam grid.

Checked here: cards and ids, element quality (positive Jacobians, aspect ratio), the mass
properties (the clamp is massless: the model's mass, CG and inertia stay the stick's), the
clamp alone (table 4.1's modal test), the rigid-clamp option, and that the stick level
ignores the clamp.  The shell model's modes with the solid clamp against the rigid one:
test_xdia_shell.py.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from flutterlab.errors import ModelError
from flutterlab.examples.xdia import XdiaParams, build_xdia, data_path
from flutterlab.examples.xdia.builder import (
    CLAMP_IDS,
    SHELL_PIDS,
    _clamp_estimates,
    build_xdia_clamp,
)
from flutterlab.fem import assemble, reduce
from flutterlab.fem.elements.solid import HEXA8_NATURAL_COORDS, hexa8_matrices, isotropic_C
from flutterlab.fem.mass_properties import mass_properties
from flutterlab.fem.modes import eigensolve
from flutterlab.model.cards import Celas, Cshell, Csolid, Mat1, Psolid, Rbe2

SOLID = XdiaParams(wing_fidelity="shell")
RIGID = XdiaParams(wing_fidelity="shell", clamp="rigid")
# the semi-clamp's mesh (body_element_length 0.035 m): 6 x 4 CHEXA per layer, 6 body layers
# (0.208 m) and 2 insert layers (45 mm at about the spar's 23.7 mm ring pitch); 7 x 5 grids per
# plane, 9 planes
N_HEXA, N_GRID, N_END, N_GLUE_PLANES = 192, 315, 35, 3


@pytest.fixture(scope="module")
def solid():
    return build_xdia("backward", SOLID)


@pytest.fixture(scope="module")
def rigid():
    return build_xdia("backward", RIGID)


def _clamp_parts(model, side):
    g0 = CLAMP_IDS["grid"] + (0 if side > 0 else 1000)
    e0 = CLAMP_IDS["chexa"] + (0 if side > 0 else 5000)
    grids = [g for g in model.grids if g0 <= g < g0 + 1000]
    hexa = [e for e in model.elements.values() if isinstance(e, Csolid)
            and e0 <= e.eid < e0 + 5000]
    return grids, hexa


def _gpwg(model):
    gm = assemble(model)
    return mass_properties(gm.Mgg, gm.dofmap, gm.geom, grdpnt=model.param("GRDPNT"),
                           wtmass=gm.wtmass)


def test_clamp_estimates_recorded():
    # every clamp dimension and constant is an `estimate` of clamp_estimates.yaml
    c = yaml.safe_load(data_path("clamp_estimates.yaml").read_text())["clamp"]
    keys = ("wall_thickness", "insert_length", "inner_end_y", "body_element_length", "density",
            "glue_stiffness")
    assert all(c[k]["status"] == "estimate" for k in keys)
    assert _clamp_estimates() == {k: float(c[k]["value"]) for k in keys}


@pytest.mark.parametrize("side", [+1, -1])
def test_clamp_cards(solid, side):
    grids, hexa = _clamp_parts(solid, side)
    assert len(hexa) == N_HEXA and len(grids) == N_GRID
    assert all(e.card == "CHEXA" and len(e.nodes) == 8 and e.pid == CLAMP_IDS["pid"]
               for e in hexa)
    # solid grids carry no rotational stiffness: PS 456 (the model runs without AUTOSPC)
    assert all(solid.grids[g].ps == "456" for g in grids)
    ps = solid.properties[CLAMP_IDS["pid"]]
    mat = solid.materials[ps.mid]
    assert isinstance(ps, Psolid) and isinstance(mat, Mat1)
    # sec. 4.2: 72 GPa, "the default value associated with aluminum"; massless in the model
    assert mat.E == pytest.approx(72.0e9) and mat.rho == 0.0
    # the fuselage link: one RBE2 (123) from the wing-root fuselage grid onto the clamp's end
    # section (a 7 x 5 plane), the same independent grid as the rigid clamp's
    ends = [r for r in solid.rigid.values() if isinstance(r, Rbe2) and set(r.gm) <= set(grids)]
    assert len(ends) == 1 and ends[0].cm == "123" and len(ends[0].gm) == N_END
    assert 100 <= ends[0].gn < 200                     # a fuselage beam grid
    # GLUE: 3 translations x 9 ring points x 3 insert planes, coincident grid pairs
    g0 = CLAMP_IDS["glue"] + (0 if side > 0 else 5000)
    glue = [e for e in solid.elements.values() if isinstance(e, Celas)
            and g0 <= e.eid < g0 + 5000]
    assert len(glue) == 3 * 9 * N_GLUE_PLANES
    k = _clamp_estimates()["glue_stiffness"]
    for e in glue:
        assert e.k == k and e.c1 == e.c2 and e.g2 in grids and e.g1 not in grids
        np.testing.assert_allclose(solid.grid_xyz_basic(e.g1), solid.grid_xyz_basic(e.g2),
                                   atol=1e-12)
    # the spar's end in the insert: 2 rings of 8 CQUAD4 on the massless PSHELL copies
    off = CLAMP_IDS["insert_pid_offset"]
    spar_g0 = 3000 if side > 0 else 4000
    ins = [e for e in solid.elements.values() if isinstance(e, Cshell)
           and e.pid - off in SHELL_PIDS.values() and spar_g0 <= e.nodes[0] < spar_g0 + 1000]
    assert len(ins) == 2 * 8
    for e in ins:
        ps = solid.properties[e.pid]
        assert ps.nsm == 0.0 and solid.materials[ps.mid1].rho == 0.0
        assert ps.t == solid.properties[e.pid - off].t


def test_clamp_geometry(solid):
    # right semi-clamp: on the swept spar axis from |y| = inner_end_y (its end section)
    # to the root station (grid 300), a 35.5 x 25.4 mm section (the spar's 25.5 x 12 mm
    # mid-surface section + the flange / upper-web skins + 5 mm walls)
    d = _clamp_estimates()
    grids, _ = _clamp_parts(solid, +1)
    xyz = np.array([solid.grid_xyz_basic(g) for g in grids])
    root = solid.grid_xyz_basic(300)
    tip = solid.grid_xyz_basic(max(g for g in solid.grids if 300 <= g < 330))
    es = (tip - root) / np.linalg.norm(tip - root)
    s = (xyz - root) @ es
    assert s.max() == pytest.approx(0.0, abs=1e-12)
    # the spar axis meets the end section at |y| = inner_end_y (0.253 m along the axis)
    assert (root + s.min() * es)[1] == pytest.approx(d["inner_end_y"], abs=1e-12)
    assert -s.min() == pytest.approx(0.2527, abs=1e-4)
    sec = xyz[np.isclose(s, 0.0, atol=1e-12)] - root
    ec = np.array([1.0, 0.0, 0.0]) - es[0] * es
    ec /= np.linalg.norm(ec)
    en = np.cross(ec, es)
    width, height = np.ptp(sec @ ec), np.ptp(sec @ en)
    p = XdiaParams()
    assert width == pytest.approx(p.spar_web_width + 2 * p.spar_flange_width
                                  + 2 * d["wall_thickness"], rel=1e-12)
    assert height == pytest.approx(p.spar_web_height + 0.5 * (3.2e-3 + 3.6e-3)
                                   + 2 * d["wall_thickness"], rel=1e-12)


@pytest.mark.parametrize("side", [+1, -1])
def test_clamp_element_quality(solid, side):
    # table 4.2's HEX checks: det J > 0 at every corner (NASTRAN order, not mirrored), aspect
    # ratio < 100; the element routine accepts the mesh with strict orientation
    _grids, hexa = _clamp_parts(solid, side)
    X = np.array([[solid.grid_xyz_basic(g) for g in e.nodes] for e in hexa])   # (e, 8, 3)
    # det J of the trilinear map at the 8 corners: dN_a/dxi_i = xi_ai / 8 prod_(j != i)
    # (1 + xi_aj xi_j)
    nat = HEXA8_NATURAL_COORDS
    for xi in nat:
        f = 1.0 + nat * xi                                 # (8, 3)
        dN = np.stack([nat[:, i] * np.prod(np.delete(f, i, axis=1), axis=1) / 8.0
                       for i in range(3)], axis=1)         # (8 nodes, 3)
        det = np.linalg.det(np.einsum("eaj,ai->eij", X, dN))
        assert np.all(det > 0.0), xi
    edges = np.linalg.norm(X[:, [1, 2, 3, 0, 5, 6, 7, 4, 4, 5, 6, 7]]
                           - X[:, [0, 1, 2, 3, 4, 5, 6, 7, 0, 1, 2, 3]], axis=2)
    assert np.all(edges.max(axis=1) / edges.min(axis=1) < 100.0)
    K, _M = hexa8_matrices(X, isotropic_C(72.0e9, 0.33), 0.0, lumped=True,
                           strict_orientation=True)
    assert np.all(np.isfinite(K))


def test_mass_cg_inertia_unchanged(solid, rigid):
    # the clamp and the spar's end in its insert are massless: total mass (table 4.4, 59.42
    # kg), CG (fig. 4.7) and the inertia tensor exactly as the rigid clamp's (round-off)
    a, b = _gpwg(solid), _gpwg(rigid)
    assert a.total == pytest.approx(b.total, rel=1e-12)
    assert a.total == pytest.approx(59.42, rel=1e-9)
    np.testing.assert_allclose(a.cg, b.cg, atol=1e-12)
    np.testing.assert_allclose(a.inertia_cg, b.inertia_cg, rtol=0, atol=1e-10)


def _clamp_alone_hz(support):
    # free-free: solve_modes refuses rigid modes of grids with SPC'd rotations (its rigid-body
    # check fits all six components of every grid), so the eigensolution is called directly
    model = build_xdia_clamp(support=support)
    gm = assemble(model)
    T = reduce(model, gm).T
    lam, *_ = eigensolve((T.T @ gm.Kgg @ T).tocsr(), (T.T @ gm.Mgg @ T).tocsr(), 8)
    return np.sqrt(np.abs(lam)) / (2 * np.pi), model


def test_clamp_alone_frequency():
    # table 4.1's modal test of the semi-clamp alone (mesh 1: 1431 Hz, mesh 4: 1119 Hz; the
    # document names no boundary condition: read as free-free, the clamp "extracted from the
    # CAD model").  This estimate (a 50 x 23.4 x 253 mm aluminium block, 2717 kg/m^3): the
    # Euler-Bernoulli free-free bending of the block is 1.94 kHz, a few % less with shear and
    # rotary inertia (h/L = 0.09) and this coarse lumped-mass mesh: flutterlab 1.82 kHz (1.86
    # kHz with the body layers halved).  Band of the estimate: 1.6-2.1 kHz (not the table's).
    f, model = _clamp_alone_hz("free")
    assert len(model.grids) == N_GRID and len(model.elements) == N_HEXA
    assert model.materials[CLAMP_IDS["mat"]].rho == _clamp_estimates()["density"]
    assert np.all(f[:6] < 1e-3 * f[6])                  # six rigid-body modes
    assert 1600.0 < f[6] < 2100.0
    # the document's criterion (sec. 4.1.1): the clamp's dynamics more than one order of
    # magnitude above the aircraft's (GVT modes up to 49 Hz, table 3.4)
    assert f[6] > 10 * 49.0
    # mounted (end section fixed): the first bending of the 0.25 m cantilever, 310 Hz
    fc, _ = _clamp_alone_hz("fuselage")
    assert 250.0 < fc[0] < 400.0


def test_rigid_clamp_cards(rigid):
    # clamp="rigid": no solid, the root ring RBE2 on the root station grid, that grid RBE2 on
    # the fuselage beam (123456)
    assert not [e for e in rigid.elements.values() if isinstance(e, Csolid)]
    assert not [g for g in rigid.grids if 5000 <= g < 7000]
    for root in (300, 1300):
        dep = [r for r in rigid.rigid.values() if isinstance(r, Rbe2) and root in r.gm]
        assert len(dep) == 1 and dep[0].cm == "123456" and 100 <= dep[0].gn < 200


def test_stick_ignores_the_clamp(tmp_path):
    # the stick level's junction is the RBE2 of sec. 2.2.2 whatever ``clamp`` / ``clamp_E``
    from flutterlab.io.write_bdf import write_bdf

    a = build_xdia("backward")
    b = build_xdia("backward", XdiaParams(clamp="rigid", clamp_E=45.0e9))
    write_bdf(a, tmp_path / "a.bdf")
    write_bdf(b, tmp_path / "b.bdf")
    assert (tmp_path / "a.bdf").read_text() == (tmp_path / "b.bdf").read_text()
    assert not [e for e in a.elements.values() if isinstance(e, Csolid)]
    assert XdiaParams().clamp == "solid"


def test_bad_clamp_values():
    with pytest.raises(ModelError, match="clamp must be 'solid' or 'rigid'") as exc:
        build_xdia("backward", XdiaParams(wing_fidelity="shell", clamp="glued"))
    assert exc.value.field == "clamp"
    with pytest.raises(ModelError) as exc:
        build_xdia("backward", XdiaParams(wing_fidelity="shell", clamp_E=0.0))
    assert exc.value.field == "clamp_E"
    with pytest.raises(ModelError) as exc:
        build_xdia_clamp(support="pinned")
    assert exc.value.field == "support"
