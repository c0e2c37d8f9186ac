"""Design variables, relations, links, the density law (thesis eq. 4.5) and saved designs."""

from __future__ import annotations

import numpy as np
import pytest

from flutterlab.errors import ModelError
from flutterlab.fem import solve_modes
from flutterlab.io import read_bdf
from flutterlab.update import (
    DensityLaw,
    DesignSpace,
    DesignVariable,
    Link,
    Relation,
    SavedDesign,
    Target,
    apply_design,
    load_design,
    save_design,
    write_updated_deck,
)
from tests.update._models import spring_chain, three_group_plate, two_group_cantilever


def T(card, id_, field):
    return (Target(card, id_, field),)


def total_mass(model) -> float:
    return solve_modes(model, 1).mass.total


def test_target_names_are_normalized():
    t = Target("celas", 3, "k")
    assert (t.card, t.id, t.field) == ("CELAS2", 3, "K")
    assert Target("CONM2", 1, "mass").field == "M"
    assert Target("PSHELL", 1, "tst").field == "TS/T"


def test_apply_sets_fields_and_leaves_the_base_alone():
    md = two_group_cantilever()
    sp = DesignSpace(md, [DesignVariable("E1", 50e9, 90e9, targets=T("MAT1", 1, "E")),
                          DesignVariable("I2", 1e-10, 1e-8, targets=T("PBAR", 2, "I2")),
                          DesignVariable("tip", 0.0, 1.0, targets=T("CONM2", 500, "M"))])
    assert np.allclose(sp.x0, [70e9, 2e-9, 0.02])
    new = sp.apply(np.array([63e9, 3e-9, 0.5]))
    m1 = new.materials[1]
    assert m1.E == 63e9
    assert m1.G == pytest.approx(63e9 / (2 * 1.3), rel=1e-14)     # nu held -> G follows E
    assert m1.nu == pytest.approx(0.3)
    assert new.properties[2].I2 == 3e-9 and new.properties[1].I2 == 2e-9
    assert new.masses[500].mass == 0.5
    # the base model is untouched
    assert md.materials[1].E == 70e9 and md.properties[2].I2 == 2e-9
    assert md.masses[500].mass == 0.02


def test_relations_and_links_follow_dvprel1_and_dlink():
    md = spring_chain((1000.0, 2000.0, 3000.0), (1.0, 1.0, 1.0))
    sp = DesignSpace(
        md,
        [DesignVariable("a", 100.0, 5000.0, targets=T("PELAS", 1, "K")),
         DesignVariable("b", 100.0, 5000.0, init=2000.0),
         DesignVariable("c", 100.0, 1e4, init=10.0 + 2.0 * (1000.0 + 2000.0))],
        relations=[Relation(Target("CELAS2", 2, "K"), (("b", 1.0),)),
                   Relation(Target("CELAS2", 3, "K"), (("a", 1.0), ("c", 0.5)), c0=-5.0)],
        links=[Link("c", (("a", 1.0), ("b", 1.0)), c0=10.0, cmult=2.0)])
    assert sp.free == ("a", "b") and sp.dependent == ("c",)
    x = np.array([1200.0, 1800.0])
    v = sp.all_values(x)
    assert v[2] == pytest.approx(10.0 + 2.0 * (1200.0 + 1800.0))           # DLINK
    new = sp.apply(x)
    assert new.elements[3].k == pytest.approx(-5.0 + 1200.0 + 0.5 * v[2])   # DVPREL1
    assert new.elements[2].k == 1800.0 and new.properties[1].k == 1200.0
    A, lb, ub = sp.dependent_constraints()
    assert np.allclose(A, [[2.0, 2.0]]) and lb[0] == 100.0 - 10.0 and ub[0] == 1e4 - 10.0


@pytest.mark.parametrize("x", [[1.5e-3, 4.0e-3], [3.1e-3, 1.2e-3], [2.0e-3, 3.0e-3]])
def test_density_law_keeps_the_material_mass_exactly(x):
    md = three_group_plate(4, 2)
    sp = DesignSpace(md, [DesignVariable("t1", 1e-3, 5e-3, targets=T("PSHELL", 1, "T")),
                          DesignVariable("t3", 1e-3, 5e-3, targets=T("PSHELL", 3, "T"))],
                     laws=[DensityLaw(1)])
    m0 = total_mass(md)
    new = sp.apply(np.array(x))
    assert new.properties[1].t == x[0] and new.properties[3].t == x[1]
    assert total_mass(new) == pytest.approx(m0, rel=1e-13)
    # the density is the nominal mass over the new volume (plate strips: 2, 1, 1 columns of 4)
    a = 0.6 * 0.4 / 4
    vol0 = a * (2 * 2e-3 + 2.5e-3 + 3e-3)
    vol = a * (2 * x[0] + 2.5e-3 + x[1])
    assert new.materials[1].rho == pytest.approx(2700.0 * vol0 / vol, rel=1e-12)


def test_density_law_counts_other_elements_of_the_material():
    """A bar of the same material is part of the mass that the law holds."""
    from flutterlab.model.cards import Cbar, Pbar

    md = three_group_plate(4, 2)
    md.add_property(Pbar(9, 1, 1e-4, 1e-9, 1e-9, 0.0, 2e-9))
    md.add_element(Cbar(900, 9, 5, 10, x=np.array([0.0, 0.0, 1.0])))
    sp = DesignSpace(md, [DesignVariable("t2", 1e-3, 5e-3, targets=T("PSHELL", 2, "T"))],
                     laws=[DensityLaw(1)])
    m0 = total_mass(md)
    assert total_mass(sp.apply(np.array([4.5e-3]))) == pytest.approx(m0, rel=1e-13)


def test_density_law_holds_the_material_mass_not_the_nsm():
    """The law keeps rho V of the material: non-structural mass (a CROD's element NSM, a
    PCOMP's and a PSHEAR's NSM) is not material volume and stays as it is.  It was counted as
    volume for PCOMP, PSHEAR and CROD, so the density came out wrong and the mass drifted."""
    from flutterlab.model.cards import Crod, Cshear, Cshell, Pcomp, Pshear

    md = three_group_plate(4, 2)
    md.add_element(Crod(900, None, 5, 10, mid=1, A=1e-5, nsm=0.4))
    md.add_property(Pcomp(8, (1, 1), (1e-3, 1e-3), (0.0, 90.0), nsm=2.0))
    md.add_element(Cshell(901, 8, (1, 2, 7, 6)))
    md.add_property(Pshear(9, 1, 1e-3, nsm=1.5))
    md.add_element(Cshear(902, 9, (2, 3, 8, 7)))
    sp = DesignSpace(md, [DesignVariable("t2", 1e-3, 5e-3, targets=T("PSHELL", 2, "T"))],
                     laws=[DensityLaw(1)])
    m0 = total_mass(md)
    new = sp.apply(np.array([4.5e-3]))
    assert total_mass(new) == pytest.approx(m0, rel=1e-13)
    # the material volume the law holds: plate strips (2, 1, 1 columns of 4 quads), the
    # rod, the laminate's 2 mm and the shear panel (elements of the 0.6 x 0.4 plate's 4 x 2 mesh)
    a = 0.6 * 0.4 / 8
    fixed = 1e-5 * np.linalg.norm(md.grid_xyz_basic(10) - md.grid_xyz_basic(5)) \
        + a * 2e-3 + a * 1e-3
    vol0 = 2 * a * (2 * 2e-3 + 2.5e-3 + 3e-3) + fixed
    vol = 2 * a * (2 * 2e-3 + 4.5e-3 + 3e-3) + fixed
    assert new.materials[1].rho == pytest.approx(2700.0 * vol0 / vol, rel=1e-12)


def test_thesis_eq_4_5_is_the_exact_law_to_first_order():
    """Eq. 4.5 (rho = sum c_i / t_i, c_i = V_i/V_tot t_nom,i rho_nom) gives rho_nom at the
    nominal design, agrees with the exact law to first order, and its mass drift is second
    order and never negative (Cauchy-Schwarz)."""
    md = three_group_plate(4, 2)
    vs = [DesignVariable("t1", 1e-3, 5e-3, targets=T("PSHELL", 1, "T")),
          DesignVariable("t3", 1e-3, 5e-3, targets=T("PSHELL", 3, "T"))]
    exact = DesignSpace(md, vs, laws=[DensityLaw(1, "exact")])
    thesis = DesignSpace(md, vs, laws=[DensityLaw(1, "eq4.5")])
    x0 = exact.x0
    assert thesis.apply(x0).materials[1].rho == pytest.approx(2700.0, rel=1e-15)
    m0 = total_mass(md)
    drifts = []
    for eps in (1e-2, 5e-3):
        x = x0 * np.array([1 - eps, 1 + 2 * eps])
        r_e = exact.apply(x).materials[1].rho
        r_t = thesis.apply(x).materials[1].rho
        assert abs(r_t - r_e) / 2700.0 < 10 * eps**2
        drifts.append(total_mass(thesis.apply(x)) / m0 - 1)
    assert drifts[0] > 0 and drifts[1] > 0
    assert drifts[0] / drifts[1] == pytest.approx(4.0, rel=0.05)      # O(eps^2)


@pytest.mark.parametrize("var, match", [
    (DesignVariable("tw", 1e-3, 4e-3, targets=T("PSHELL", 99, "T")), r"'tw'.*PSHELL 99"),
    (DesignVariable("tw", 1e-3, 4e-3, targets=T("PBAR", 1, "A")), r"PBAR 1.*PSHELL"),
    (DesignVariable("ew", 1e9, 1e12, targets=T("MAT1", 7, "E")), r"MAT1 7.*no material 7"),
    (DesignVariable("tw", 1e-3, 4e-3, targets=T("PSHELL", 1, "MID1")), r"field MID1"),
    (DesignVariable("tw", 1e-3, 4e-3, targets=T("PCOMP", 1, "T")), r"PCOMP cannot"),
    (DesignVariable("tw", 3e-3, 4e-3, targets=T("PSHELL", 1, "T")), r"start point 0.002.*outside"),
    (DesignVariable("tw", 1e-3, 4e-3, init=5e-3, targets=T("PSHELL", 1, "T")), r"outside"),
    (DesignVariable("tw", 4e-3, 1e-3, targets=T("PSHELL", 1, "T")), r"bounds .* empty"),
    (DesignVariable("tw", -1e-3, 4e-3, targets=T("PSHELL", 1, "T")), r"must stay positive"),
    (DesignVariable("tw", 1e-3, 4e-3), r"XINIT"),
])
def test_bad_design_variables_raise_model_error_naming_them(var, match):
    md = three_group_plate(4, 2)
    with pytest.raises(ModelError, match=match) as exc:
        DesignSpace(md, [var])
    assert exc.value.card in ("PSHELL", "PBAR", "MAT1", "PCOMP", "DESVAR")


def test_bad_spaces_raise_model_error():
    md = spring_chain((1000.0, 2000.0))
    a = DesignVariable("a", 10.0, 1e4, targets=T("PELAS", 1, "K"))
    b = DesignVariable("b", 10.0, 1e4, targets=T("CELAS2", 2, "K"))
    with pytest.raises(ModelError, match="defined twice"):
        DesignSpace(md, [a, a])
    with pytest.raises(ModelError, match="driven by design variables 'a' and 'b'"):
        DesignSpace(md, [a, DesignVariable("b", 10.0, 1e4, targets=T("PELAS", 1, "K"))])
    with pytest.raises(ModelError, match="'zz'.*not defined"):
        DesignSpace(md, [a, b], links=[Link("b", (("zz", 1.0),))])
    c = DesignVariable("c", 10.0, 1e4, init=2000.0)
    with pytest.raises(ModelError, match="itself a dependent"):
        DesignSpace(md, [a, b, c], links=[Link("b", (("c", 1.0),)), Link("c", (("a", 1.0),))])
    b_init = DesignVariable("b", 10.0, 1e4, init=2000.0, targets=T("CELAS2", 2, "K"))
    with pytest.raises(ModelError, match="XINIT 2000 disagrees with its DLINK value 3000"):
        DesignSpace(md, [a, b_init], links=[Link("b", (("a", 3.0),))])
    with pytest.raises(ModelError, match="CELAS1 1 takes its value from PELAS 1"):
        DesignSpace(md, [DesignVariable("k", 1.0, 1e4, init=5.0, targets=T("CELAS2", 1, "K"))])
    with pytest.raises(ModelError, match="outside its bounds"):   # a dependent out of bounds
        DesignSpace(md, [a, DesignVariable("b", 10.0, 1500.0, init=2000.0,
                                           targets=T("CELAS2", 2, "K"))],
                    links=[Link("b", (("a", 2.0),))])


def test_bad_density_laws_raise_model_error():
    md = three_group_plate(4, 2)
    t1 = DesignVariable("t1", 1e-3, 5e-3, targets=T("PSHELL", 1, "T"))
    with pytest.raises(ModelError, match="MAT1 5, which is not in the model"):
        DesignSpace(md, [t1], laws=[DensityLaw(5)])
    nsm = DesignVariable("n", 0.0, 1.0, init=0.0, targets=T("PSHELL", 1, "NSM"))
    with pytest.raises(ModelError, match="no designed PSHELL thickness"):
        DesignSpace(md, [nsm], laws=[DensityLaw(1)])
    rho = DesignVariable("r", 1e3, 5e3, targets=T("MAT1", 1, "RHO"))
    with pytest.raises(ModelError, match="both a design field and set by a density law"):
        DesignSpace(md, [t1, rho], laws=[DensityLaw(1)])
    with pytest.raises(ModelError, match="form"):
        DesignSpace(md, [t1], laws=[DensityLaw(1, "magic")])


def test_saved_design_round_trip_and_reapply(tmp_path):
    md = three_group_plate(4, 2)
    sp = DesignSpace(md, [DesignVariable("t1", 1e-3, 5e-3, targets=T("PSHELL", 1, "T"))],
                     laws=[DensityLaw(1)])
    x = np.array([2.7e-3])
    dv0, dv = sp.values(sp.x0), sp.values(x)
    design = SavedDesign((("t1", 2.7e-3),), tuple(zip(dv.targets, dv0.target_values,
                                                      dv.target_values, strict=True)))
    p = save_design(tmp_path / "d.yaml", design)
    with pytest.raises(Exception, match="exists"):
        save_design(p, design)
    back = load_design(p)
    assert back.variables == design.variables
    assert [f[0] for f in back.fields] == [Target("PSHELL", 1, "T"), Target("MAT1", 1, "RHO")]
    again = apply_design(md, back)
    ref = sp.apply(x)
    assert again.properties[1].t == ref.properties[1].t
    assert again.materials[1].rho == pytest.approx(ref.materials[1].rho, rel=1e-15)
    other = spring_chain()
    with pytest.raises(ModelError, match="PSHELL 1"):
        apply_design(other, back)


DECK = """SOL 103
CEND
SUBCASE 1
  METHOD = 1
BEGIN BULK
EIGRL,1,,,4
GRID,1,,0.,0.,0.,,23456
GRID,2,,1.,0.,0.,,23456
MAT1,1,7.0e10,,0.3,2700.
PELAS,1,1000.
CELAS1,1,1,1,1
CELAS2,2,2000.,1,1,2,1
CONM2,101,1,,1.0
CONM2,102,2,,2.0
ENDDATA
"""


def test_updated_deck_is_written_atomically_and_reads_back(tmp_path):
    deck = tmp_path / "chain.bdf"
    deck.write_text(DECK)
    md = read_bdf(deck)
    sp = DesignSpace(md, [DesignVariable("k1", 10.0, 1e4, targets=T("PELAS", 1, "K")),
                          DesignVariable("k2", 10.0, 1e4, targets=T("CELAS2", 2, "K")),
                          DesignVariable("m2", 0.1, 10.0, targets=T("CONM2", 102, "M")),
                          DesignVariable("E", 1e10, 1e11, targets=T("MAT1", 1, "E"))])
    x = np.array([1234.5, 2345.6, 3.25, 6.5e10])
    dv0, dv = sp.values(sp.x0), sp.values(x)
    design = SavedDesign(tuple(zip(sp.names, x, strict=True)),
                         tuple(zip(dv.targets, dv0.target_values, dv.target_values, strict=True)))
    out = write_updated_deck(md, design, tmp_path / "chain_updated.bdf")
    back = read_bdf(out)
    assert back.properties[1].k == pytest.approx(1234.5)
    assert back.elements[2].k == pytest.approx(2345.6)
    assert back.masses[102].mass == pytest.approx(3.25)
    assert back.materials[1].E == pytest.approx(6.5e10)
    assert back.materials[1].nu == pytest.approx(0.3)
    f_new = solve_modes(back).freq_hz
    f_ref = solve_modes(sp.apply(x)).freq_hz
    assert np.allclose(f_new, f_ref, rtol=1e-6)
    assert md.bdf.properties[1].k == 1000.0          # the model read is not modified
    with pytest.raises(Exception, match="exists"):
        write_updated_deck(md, design, out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chain.bdf", "chain_updated.bdf"]


PLATE_DECK = """SOL 103
CEND
SUBCASE 1
  METHOD = 1
  SPC = 1
BEGIN BULK
EIGRL,1,,,3
GRID,1,,0.,0.,0.
GRID,2,,1.,0.,0.
GRID,3,,1.,1.,0.
GRID,4,,0.,1.,0.
CQUAD4,1,7,1,2,3,4
PSHELL,7,1,0.003,1,,1
MAT1,1,7.0e10,,0.3,2700.
SPC1,1,123456,1,4
ENDDATA
"""


def test_updated_deck_with_a_thickness_and_the_density_law(tmp_path):
    deck = tmp_path / "plate.bdf"
    deck.write_text(PLATE_DECK)
    md = read_bdf(deck)
    sp = DesignSpace(md, [DesignVariable("t", 1e-3, 5e-3, targets=T("PSHELL", 7, "T"))],
                     laws=[DensityLaw(1)])
    dv0, dv = sp.values(sp.x0), sp.values(np.array([3.3e-3]))
    design = SavedDesign((("t", 3.3e-3),), tuple(zip(dv.targets, dv0.target_values,
                                                     dv.target_values, strict=True)))
    back = read_bdf(write_updated_deck(md, design, tmp_path / "plate_updated.bdf"))
    assert back.properties[7].t == pytest.approx(3.3e-3, rel=1e-12)
    assert back.materials[1].rho == pytest.approx(2700.0 * 3.0 / 3.3, rel=1e-10)
    assert total_mass(back) == pytest.approx(total_mass(md), rel=1e-10)
    card = back.bdf.properties[7]
    assert card.z1 == pytest.approx(-3.3e-3 / 2) and card.z2 == pytest.approx(3.3e-3 / 2)
