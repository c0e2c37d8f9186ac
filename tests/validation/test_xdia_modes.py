"""The built-in X-DIA model (flutterlab.examples.xdia) against the reference document: mass,
CG and inertia (table 4.4, fig. 4.7, sec. 4.1.2) and the stick model's normal modes (tables
2.2 / 2.3, sec. 4.1.3 mode descriptions).  Figures read from ``shared/xdia/reference.yaml``.

Tolerances (stated per test) are what the nominal model reaches; the stick model's EI and GJ
were tuned to table 2.2's first bending and mean torsion frequency (PARAM_STATUS "tuned"), the
tail stiffnesses to table 2.2 modes 8-10, everything else is a document figure or an estimate.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from flutterlab.examples.xdia import XdiaParams, build_xdia, data_path
from flutterlab.fem import solve_modes


@pytest.fixture(scope="module")
def ref(shared):
    return yaml.safe_load((shared / "xdia" / "reference.yaml").read_text())


@pytest.fixture(scope="module")
def modes():
    return {c: solve_modes(build_xdia(c), 20) for c in ("backward", "forward")}


def _tips(m, j):
    """(bending, twist) at the right and left tip sensors of mode j (z of LE/TE accelerometers
    22/23 and 2901/2902, fig. 3.6)."""
    sb = m.shapes_basic()
    row = {g: i for i, g in enumerate(m.grid_ids)}
    z = {g: sb[row[g], 2, j] for g in (22, 23, 2901, 2902)}
    return (0.5 * (z[22] + z[23]), z[22] - z[23]), (0.5 * (z[2901] + z[2902]), z[2901] - z[2902])


def _kind(m, j):
    (br, tr), (bl, tl) = _tips(m, j)
    if max(abs(br), abs(tr)) < 1e-3 * np.abs(m.phi_g[:, j]).max():
        return "other"
    if abs(br) > abs(tr):
        return "bending " + ("S" if br * bl > 0 else "A")
    return "torsion " + ("S" if tr * tl > 0 else "A")


def test_package_data_are_the_shared_files(shared):
    for name in ("reference.yaml", "geometry_estimates.yaml", "component_frames.csv",
                 "gvt_config1_forward.csv", "gvt_config2_backward.csv", "gvt_rigid_modes.csv"):
        assert data_path(name).read_bytes() == (shared / "xdia" / name).read_bytes(), name


def test_total_mass_and_cg(modes, ref):
    # table 4.4: 59.42 kg; fig. 4.7: CG (-0.779, 0, 0.077) m.  The fuselage balance masses close
    # both exactly: tolerance 1e-6 relative / 1e-6 m (brief: 1-2 %)
    for mm in modes.values():
        mp = mm.mass
        assert mp.total == pytest.approx(ref["model"]["mass_total_kg"], rel=1e-6)
        np.testing.assert_allclose(mp.cg, ref["model"]["cg_m"], atol=1e-6)


def test_pitch_inertia_and_ixz(modes, ref):
    # sec. 4.1.2: Iyy 61.90, Ixz -0.63 kg m^2 (physics convention); closed by the balance
    # CONM2: 1e-6 relative.  Ixx / Izz are not matched by the nominal model (see the next test)
    I = np.asarray(ref["model"]["inertia_kgm2"], float)
    J = modes["backward"].mass.inertia_cg
    assert J[1, 1] == pytest.approx(I[1, 1], rel=1e-6)
    assert J[0, 2] == pytest.approx(I[0, 2], rel=1e-6)
    assert abs(J[0, 1]) < 1e-9 and abs(J[1, 2]) < 1e-9   # symmetric aircraft (sec. 2.3.1)


def test_full_inertia_with_match_inertia(ref):
    # option match_inertia: the whole tensor of sec. 4.1.2 within 1e-6 relative
    I = np.asarray(ref["model"]["inertia_kgm2"], float)
    m = solve_modes(build_xdia("backward", XdiaParams(match_inertia=True)), 1).mass
    np.testing.assert_allclose(m.inertia_cg, I, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("semi_span", [1.10, 1.40])
def test_document_roll_inertia_exceeds_what_its_masses_allow(ref, semi_span):
    # sec. 4.1.2's tensor needs sum m y^2 = (Ixx + Izz - Iyy) / 2 = 12.855 kg m^2 (y_CG = 0).
    # The wings, ailerons, pods (table 4.4: half-wing 1.33 kg; pod 0.5 + 0.2 kg) and the tail
    # give at most their roll inertia, the remaining 53.9 kg at most 53.9 kg x (0.29 m)^2 at the
    # wing root station (table 3.2): 8.1 kg m^2 with the estimated semi-span 1.10 m, 9.9 at
    # the top of its range (1.40 m, geometry_estimates.yaml).  The document's Ixx and Izz are
    # therefore not reachable with its own masses and planform: the 5 % of issue 17 cannot be
    # met by any physical model (match_inertia forces them with a lumped roll inertia).
    from flutterlab.examples.xdia.inertia import document_lateral_moment, lateral_moment_bound

    I = ref["model"]["inertia_kgm2"]
    assert document_lateral_moment(I) == pytest.approx(0.5 * (14.52 + 73.09 - 61.90), abs=1e-12)
    b = lateral_moment_bound(build_xdia("backward", XdiaParams(semi_span=semi_span)), I,
                             ref["model"]["mass_total_kg"], 0.29)
    assert b.components_mass == pytest.approx(2 * (1.33 + 0.7) + 1.44, abs=0.05)
    assert not b.reachable and b.bound < 0.8 * b.document


def test_rigid_suspension_modes(modes, ref):
    # table 2.2 modes 1-4 (0.307, 1.209, 2.497, 3.348 Hz) are the suspension modes: all four in
    # 0.2-4 Hz and within 3 % of the table (lateral, roll, yaw, fore-aft springs)
    for c, mm in modes.items():
        f = mm.freq_hz[:4]
        assert np.all((f > 0.2) & (f < 4.0)), f
        np.testing.assert_allclose(f, ref["numerical_frequencies_hz"][f"stick_{c}"][:4],
                                   rtol=0.03)
        assert mm.freq_hz[4] > 4.0


def test_first_bending_then_two_close_torsions_backward(modes, ref):
    # table 2.2 (backward): mode 5 first wing bending 5.196 Hz; 6, 7 the anti-symmetric and
    # symmetric torsions 7.334 / 7.472 Hz (sec. 2.3.2); all in 5-9 Hz.  Tolerances: bending
    # 0.5 % (tuned), torsions 2 %, the two torsions within 0.5 Hz of each other
    mm = modes["backward"]
    f = mm.freq_hz
    tab = ref["numerical_frequencies_hz"]["stick_backward"]
    assert _kind(mm, 4) == "bending S"
    assert sorted([_kind(mm, 5), _kind(mm, 6)]) == ["torsion A", "torsion S"]
    assert f[4] == pytest.approx(tab[4], rel=5e-3)
    np.testing.assert_allclose(f[5:7], tab[5:7], rtol=0.02)
    assert abs(f[6] - f[5]) < 0.5
    assert 5.0 < f[4] < f[5] < f[6] < 9.0


def test_first_bending_then_two_close_torsions_forward(modes, ref):
    # table 2.3 (forward): 5.225 / 7.107 / 7.136 Hz; tolerance 3 %
    mm = modes["forward"]
    f = mm.freq_hz
    tab = ref["numerical_frequencies_hz"]["stick_forward"]
    assert _kind(mm, 4) == "bending S"
    assert sorted([_kind(mm, 5), _kind(mm, 6)]) == ["torsion A", "torsion S"]
    np.testing.assert_allclose(f[4:7], tab[4:7], rtol=0.03)
    assert abs(f[6] - f[5]) < 0.5 and 5.0 < f[4] < f[5] < f[6] < 9.0


_TAIL = ("tailplane_bending", "fin_bending", "tail_fore_aft")


def _tail_shapes(config="backward"):
    """Kinetic-energy descriptions of modes 8-10 (:func:`describe_modes`)."""
    from flutterlab.examples.xdia.gvt_pairing import describe_modes

    m = build_xdia(config)
    return describe_modes(m, solve_modes(m, 20))[7:10]


def test_tail_modes(modes, ref):
    # CALIBRATED: vt_EI_lateral, vt_GJ and ht_EI_flap are tuned to table 2.2 modes 8-10
    # (8.079 / 8.793 / 8.938 Hz, PARAM_STATUS), held within 2 %.  The three are tail modes: at
    # least half of each one's kinetic energy in the fin and the tailplane
    mm = modes["backward"]
    tab = ref["numerical_frequencies_hz"]["stick_backward"]
    np.testing.assert_allclose(mm.freq_hz[7:10], tab[7:10], rtol=0.02)
    for d in _tail_shapes():
        assert sum(d.shares[k] for k in _TAIL) > 0.5, d.text


@pytest.mark.xfail(strict=True, reason="the model's modes 8-10 are the tailplane's anti-"
                   "symmetric and symmetric bending (87 / 95 % of the kinetic energy) and a fin "
                   "bending (48 %, with the wing's anti-symmetric bending); its fin torsion "
                   "(the tailplane yawing) is shared by mode 10 and mode 12 (14.3 Hz).  The "
                   "tail's sections are estimates: the tuning matched table 2.2's frequencies, "
                   "not these shapes")
def test_tail_modes_have_the_documents_shapes():
    # sec. 4.1.3 describes the plate model's modes 8-10 as fin bending, fin ("tail vertical
    # plane") torsion and tailplane bending; table 4.7 pairs the torsion with GVT 5 (9.11 Hz)
    main = {max(_TAIL, key=lambda k: d.shares[k]) for d in _tail_shapes()}
    assert main == set(_TAIL)
