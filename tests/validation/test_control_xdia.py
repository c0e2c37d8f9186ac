"""X-DIA flutter suppression, mass backward, against the reference document (shared/xdia/
reference.yaml): the closed loop of its control laws on the state-space family of the design
speeds 40, 42, 45, 47 m/s (sec. 5.1).

* SOF (acc/vel/disp of 2901 and 22, acc of 2902 and 23; 8 gains) designed at 45 m/s keeps the
  loop stable at least 10 % above the open-loop flutter speed, and at least to the 45.5 m/s the
  tunnel reached (ch. 8; ``closed_loop_results.sof_max_stable_speed_mps``);
* LQG45 (accelerations of 2901, 2902, 22, 23) keeps it stable at least 12 % above, and at least
  to the tunnel's 46.5 m/s (``lqg45_max_stable_speed_mps``); its minimum margins from 40 to
  47 m/s are at least GM 1.6 and PM 40 deg (table 7.2: 1.64-1.96 and 40-64 deg);
* a multi-speed SOF keeps GM >= 1.9 and PM >= 25 deg over 40-47 m/s, where the document's SOF
  fell to GM 0.996 and PM -0.2 deg at 45 m/s (table 7.2).  (flutterlab's own design goal, not a
  document figure: PM 30 deg held until issue 17 made the fuselage flexible with its pitch
  inertia in its masses, the worst crossing now 27.5 deg at 14.1 Hz, 47 m/s, the antisymmetric
  wing bending with the fuselage's roll; GM 2 (6 dB) held until the left control surfaces were
  driven at their inboard end as the right ones (a mirror-symmetric model), the worst now
  1.947, the symmetric command's lower gain margin at 47 m/s, 13 % beyond the open loop's
  flutter.)

GM is read as a factor in both directions: a loop with a lower gain margin ``g < 1`` (an
open-loop unstable loop loses stability when its gain falls) has margin ``1/g``; the margin of
a loop is ``min(gm_upper, 1/gm_lower)``, its phase margin the smallest ``|PM|`` of its gain
crossings (0-50 Hz, sec. 7.3.1), over the three loops (each aileron broken with the other
closed, and the symmetric command).
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from flutterlab.control.closed_loop import feedback_law, flutter_onset, speed_margins


@pytest.fixture(scope="module")
def ref(shared):
    return yaml.safe_load((shared / "xdia" / "reference.yaml").read_text())


@pytest.fixture(scope="module")
def xdia(ref):
    from flutterlab.examples.xdia.control import DESIGN_SPEEDS, xdia_family

    assert list(DESIGN_SPEEDS) == ref["state_space_rom"]["design_speeds_mps"]
    fam, inp = xdia_family(DESIGN_SPEEDS)
    v_ol = fam.flutter(35.0, 50.0).point.velocity
    return fam, inp, v_ol


def worst_margins(fam, design, speeds):
    from flutterlab.examples.xdia.control import LOOPS

    rows = speed_margins(fam, feedback_law(design.chain, design.sys), speeds, loops=LOOPS)
    gm, pm = np.inf, np.inf
    for r in rows:
        m = r.margins
        assert m.stable, (r.velocity, r.loop)
        up = np.inf if m.gm_upper is None else m.gm_upper
        lo = np.inf if m.gm_lower is None else 1.0 / m.gm_lower
        gm = min(gm, up, lo)
        pm = min(pm, min((abs(c.phase_margin_deg) for c in m.gain_crossings), default=180.0))
    return gm, pm


def max_stable(fam, design, v_lo=38.0, v_hi=60.0):
    s = flutter_onset(fam, feedback_law(design.chain, design.sys), v_lo, v_hi)
    assert s.point is not None or "stable over" in s.message, s.message
    return v_hi if s.point is None else s.point.velocity


def test_sof_keeps_the_loop_stable_ten_percent_beyond_flutter(ref, xdia):
    from flutterlab.examples.xdia.control import design_xdia

    fam, inp, v_ol = xdia
    assert v_ol == pytest.approx(ref["flutter"]["experimental_backward_mps"], rel=0.03)
    v = max_stable(fam, design_xdia("sof", fam, inp, speed=45.0))
    assert v >= 1.10 * v_ol
    assert v >= ref["closed_loop_results"]["sof_max_stable_speed_mps"]


def test_lqg45_stability_and_margins(ref, xdia):
    from flutterlab.examples.xdia.control import design_xdia

    fam, inp, v_ol = xdia
    d = design_xdia("lqg", fam, inp, speed=45.0)
    v = max_stable(fam, d)
    assert v >= 1.12 * v_ol
    assert v >= ref["closed_loop_results"]["lqg45_max_stable_speed_mps"]
    # table 7.2 (margins_numerical.lqg) gives 1.64-1.96 and 40-64 deg at 40, 42, 45, 47 m/s
    gm, pm = worst_margins(fam, d, np.arange(40.0, 47.5, 1.0))
    assert gm >= 1.6 and pm >= 40.0


@pytest.mark.slow
def test_multi_speed_sof_margins_over_40_to_47(ref, xdia):
    from flutterlab.examples.xdia.control import MULTI_SPEEDS, design_xdia

    fam, inp, v_ol = xdia
    d = design_xdia("soff", fam, inp, speeds=MULTI_SPEEDS)
    assert d.details.converged
    gm, pm = worst_margins(fam, d, np.arange(40.0, 47.5, 1.0))
    assert gm >= 1.9 and pm >= 25.0
    assert max_stable(fam, d) >= 1.10 * v_ol
