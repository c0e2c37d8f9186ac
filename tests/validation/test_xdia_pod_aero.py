"""The X-DIA pods' aerodynamics (issue 16; reference document sec. 2.2.5 and ch. 8): with the
pods' CAERO2 slender bodies the backward-mass flutter onset comes earlier than without them, as
the document reports ("the pod's aerodynamics moves the flutter onset much earlier", the
flutter "is very sensitive to this element"), and the forward configuration stays flutter-free
below 50 m/s (the tunnel flew it to 50 m/s, sec. 7.1).  Only the direction is the document's:
it gives no pod-less number of its own model to compare a size with."""

from __future__ import annotations

import numpy as np
import pytest

from flutterlab.examples.xdia.builder import POD_CAERO2, XdiaParams, build_xdia
from flutterlab.examples.xdia.cli import xdia_report


@pytest.fixture(scope="module")
def backward():
    return xdia_report("backward", pod_aero="on")[0]


def test_pod_bodies_lower_the_backward_flutter_onset(backward):
    pod = backward["pod_aero"]
    assert pod["state"] == "on"
    assert pod["flutter_with_pod_mps"] < pod["flutter_without_pod_mps"]
    # a real effect, not round-off: the nominal model moves 37.2 -> 33.4 m/s with NASTRAN's
    # interference elements (-10 %; before the control surfaces' symmetry fix 36.7 -> 33.1,
    # flutterlab's tube 32.3 m/s, the slender bodies alone 34.9 m/s, -4.8 %)
    assert pod["change_pct"] < -5.0


@pytest.mark.slow  # a second X-DIA PK run (~5 s)
def test_forward_configuration_stays_flutter_free_below_50_mps():
    doc = xdia_report("forward", pod_aero="on")[0]
    onsets = [c["velocity"] for c in doc["crossings"]
              if c["direction"] == "onset" and c["kind"] == "flutter"]
    assert not onsets or min(onsets) > 50.0


def test_pod_bodies_are_caero2_on_the_pod_axis():
    p = XdiaParams(pod_aero="on")
    m = build_xdia("backward", p)
    am = m.aero
    assert sorted(am.caero2) == sorted(POD_CAERO2.values())
    for side, eid in POD_CAERO2.items():
        c, pa = am.caero2[eid], am.paero2[eid]
        centre = m.grid_xyz_basic(500 + (0 if side > 0 else 1000))
        np.testing.assert_allclose(c.p1 + [0.5 * c.x12, 0, 0], centre, atol=1e-12)
        assert c.x12 == p.pod_length and pa.orient == "ZY"
        assert pa.lrsb.max() == pytest.approx(0.5 * p.pod_diameter)
        assert pa.lrsb[0] == 0.0 and pa.lrsb[-1] == 0.0  # closed nose and tail
    assert not build_xdia("backward").aero.caero2  # off by default
    assert pa.lth1.size == 8 and c.lint is not None  # interference elements on the pod
    slender = build_xdia("backward", p.replace(pod_interference_scale=0.0)).aero
    assert slender.caero2[eid].lint is None and slender.paero2[eid].lth1 is None
