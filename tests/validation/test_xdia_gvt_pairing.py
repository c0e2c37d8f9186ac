"""Issue 17: the built-in X-DIA model's modes (mass backward) paired with the GVT modes of the
reference document's table 3.4 (``shared/xdia/gvt_config2_backward.csv``) by frequency and by
the document's descriptions (tables 3.6 / 4.7, sec. 2.3.2 / 4.1.3;
:mod:`flutterlab.examples.xdia.gvt_pairing`).

Which GVT numbers were targets of the nominal model (PARAM_STATUS): GVT mode 1 (5.20 Hz) is a
target (EI_flap tuned to it and to table 2.2's 5.196 Hz); GVT modes 2-3 are calibrated
indirectly (GJ tuned to the *stick model's* torsions 7.334 / 7.472 Hz, table 2.2, which lie
1.3 / 5.2 % from them, table 3.6); the tail stiffnesses were tuned to table 2.2 modes 8-10
(8.08-8.94 Hz), not to GVT modes 4-5; nothing was tuned to GVT modes 6-17 (10.38-49.05 Hz):
those pairs are predictions (the fuselage's length, section and mass distribution follow from the
document's CG and pitch inertia and the tube of sec. 2.1.1, not from a GVT frequency).
"""

from __future__ import annotations

import numpy as np
import pytest

from flutterlab.examples.xdia import build_xdia
from flutterlab.examples.xdia.gvt_pairing import GVT_DESCRIPTIONS, pair_gvt
from flutterlab.fem import solve_modes


@pytest.fixture(scope="module")
def gvt(shared):
    rows = [ln.split(",") for ln in (shared / "xdia" / "gvt_config2_backward.csv").read_text()
            .splitlines() if ln.strip() and not ln.startswith("#")][1:]
    return np.array([float(r[2]) for r in rows])            # undamped frequency, Hz


@pytest.fixture(scope="module")
def pairing():
    # the modes `flutterlab xdia` computes: EIGRL ND = 20 (the document's 20 modes, sec. 4.1.3)
    model = build_xdia("backward")
    return pair_gvt(model, solve_modes(model, 20), "backward")


def test_twelve_gvt_modes_between_10_and_50_hz(pairing, gvt):
    # table 3.4: 17 deformable modes, 12 of them (modes 6-17) in 10-50 Hz
    assert gvt.size == 17
    assert pairing.n_band == int(np.sum((gvt >= 10) & (gvt <= 50))) == 12
    for p in pairing.pairs:
        assert p.gvt_freq_hz == pytest.approx(gvt[p.gvt_mode - 1], abs=5e-3)
        assert p.error_pct == pytest.approx(100 * (p.model_freq_hz / p.gvt_freq_hz - 1))


def test_described_gvt_modes_follow_the_correlation_tables(ref_correlation):
    # table 3.6 pairs GVT modes 1-5, 7, 8 with stick modes; table 4.7 adds 6 and 9, table 4.11
    # (the updated plate model) 12: every GVT mode the document pairs carries a description,
    # the others (10, 11, 13-17) none
    assert set(ref_correlation) <= set(GVT_DESCRIPTIONS)
    assert set(GVT_DESCRIPTIONS) == {*range(1, 10), 12}


@pytest.fixture(scope="module")
def ref_correlation(shared):
    import yaml

    ref = yaml.safe_load((shared / "xdia" / "reference.yaml").read_text())
    return [int(r[0]) for r in ref["correlation_stick_vs_gvt"]]


def test_first_bending_and_torsions(pairing):
    # GVT 1 (5.20 Hz, first bending): a TARGET (EI_flap), 0.5 %.  GVT 2 / 3 (7.43 / 7.89 Hz,
    # anti-symmetric / symmetric torsion): calibrated indirectly (GJ tuned to the stick model's
    # table 2.2, not to the GVT), within 5 %, the tolerance
    b, t2, t3 = (pairing.pair_of(k) for k in (1, 2, 3))
    assert b.model_mode == 5 and abs(b.error_pct) < 0.5
    assert (t2.model_mode, t3.model_mode) == (6, 7)
    assert abs(t2.error_pct) < 5 and abs(t3.error_pct) < 5
    assert "wing torsion A" in t2.model_description and "wing torsion S" in t3.model_description


def test_suspension_modes_do_not_pair(pairing):
    # table 3.1 lists the suspension modes apart from the deformable ones of table 3.4: the
    # model's modes 1-4 (springs at the CG, table 2.2 modes 1-4) are excluded
    excluded = dict(pairing.excluded_model)
    assert {1, 2, 3, 4} <= set(excluded)
    assert all("suspension" in excluded[m] for m in (1, 2, 3, 4))
    assert not {p.model_mode for p in pairing.pairs} & {1, 2, 3, 4}


@pytest.mark.xfail(strict=True, reason=(
    "issue 17 done-means not reached: 4 of the 12 GVT modes in 10-50 Hz (table 3.4 modes "
    "6-17) pair within 5 % (GVT 7, 14, 16, 17 with model modes 11, 16, 18, 20: the fuselage "
    "bending at 12.86 Hz since the balance masses carry the pitch inertia, +3.0 %). The model "
    "has no observable mode in 16-30 Hz where the GVT has 4 (the document's models 5 in "
    "18.7-24.1 Hz, tables 2.2 / 4.5), its fin torsion (9.02 Hz) reads as fin bending and its "
    "wing in-plane modes lie at 17.3 Hz: the tail, in-plane wing and pod attachment "
    "stiffnesses are estimates and the document gives neither their sections nor "
    "descriptions of GVT modes 10, 11, 13-17"))
def test_at_least_8_of_12_gvt_modes_within_5_percent(pairing):
    assert pairing.n_band_within >= 8
