"""The shell level's frequency-only updated X-DIA model (issue 17) against the reference document
(``shared/spec/000_9bc9668ea5b11ab1.txt``; figures from ``shared/xdia/reference.yaml`` and the GVT
tables ``shared/xdia/gvt_config*_*.csv``).

The design ``flutterlab/examples/xdia/data/xdia_shell_updated_frequency_design.yaml`` is the result
of ``xdia_shell_update_frequency.yaml`` on ``XdiaParams(wing_fidelity="shell")``: the document's
first updating run as it made it (sec. 4.3.3, table 4.8: the omega spar's upper-web, vertical-web
and side-flange thicknesses, with a mass-preserving density law), with the GVT frequencies of
table 3.4 (modes 1-3: 5.20 / 7.43 / 7.89 Hz) and nothing else in the objective.  The document
took the model of its run 1 for its control design and its tunnel simulation (sec. 4.4).

Which reference numbers are targets here:

* CALIBRATED: GVT table 3.4 modes 1-3 (targets of the update); the nominal shell model's modes
  5-7 against table 4.5 (the spar section's web width and height are tuned to them,
  ``tests/examples/test_xdia_shell.py``).
* PREDICTIONS: the backward flutter speed against the tunnel's 41.5 m/s (sec. 3.1.2) and its
  frequency against the merged peak near 6 Hz (sec. 7.2.1); the forward configuration's
  absence of flutter below 50 m/s (tested to 40 m/s, table 3.5).  Neither the issue's 5 % on the
  speed nor its 8 % on the frequency is reached (strict xfails with the measured numbers).
"""

from __future__ import annotations

import numpy as np
import pytest

from flutterlab.examples.xdia import XdiaParams, build_xdia
from flutterlab.examples.xdia.updated import (
    SHELL_FREQUENCY_DESIGN,
    SHELL_FREQUENCY_STUDY,
    build_updated,
)
from flutterlab.fem import assemble, mass_properties, solve_modes

from ._xdia_studies import frequency_only_study

SHELL = XdiaParams(wing_fidelity="shell")


@pytest.fixture(scope="module")
def gvt(shared):
    from flutterlab.correlate.gvt import read_gvt_csv

    return read_gvt_csv(shared / "xdia" / "gvt_config2_backward.csv").freq_hz


@pytest.fixture(scope="module")
def updated():
    return build_updated("backward", "frequency", SHELL)


def test_study_is_the_documents_first_run():
    # table 4.8: the three wall thicknesses of the omega spar, each on the spar's PSHELL and on
    # its part inside the clamp's insert; sec. 4.3.3: a density law keeping the spar's mass; the
    # GVT frequencies only
    study, _ = frequency_only_study(SHELL_FREQUENCY_STUDY, SHELL_FREQUENCY_DESIGN)
    assert [t.frequency_hz for t in study.targets] == pytest.approx([5.20, 7.43, 7.89])
    assert {v.name: sorted(t.id for t in v.targets) for v in study.variables} == {
        "t_upper_web": [5, 15], "t_vertical_webs": [6, 16], "t_side_flanges": [7, 17]}
    assert [(law.material, law.form) for law in study.laws] == [(1, "exact")]


def test_mass_kept_by_the_density_law(updated):
    # the aircraft's mass (table 4.4: 59.42 kg) is the nominal model's: exact law (rho V
    # constant), round-off of a few hundred element volumes, 1e-9.  The walls exchange mass
    # across the spar's 12 mm height: the CG may move by at most m_spar h / M ~ 1e-4 m
    nominal = build_xdia("backward", SHELL)
    m0, m1 = (mass_properties(g.Mgg, g.dofmap, g.geom, wtmass=g.wtmass)
              for g in (assemble(nominal), assemble(updated)))
    assert m1.total == pytest.approx(59.42, rel=1e-9)
    np.testing.assert_allclose(m1.cg, m0.cg, atol=1e-4)
    rho0, rho1 = nominal.materials[1].rho, updated.materials[1].rho
    assert rho1 != rho0       # the law moved the density, as the document's 2717 -> 2697


def test_frequencies_near_the_gvt(updated, gvt):
    # calibrated (targets).  Tolerance 3 %: the least-squares optimum of three thicknesses
    # within +/-25 % of fig. 4.2 (two at their bounds) is +2.6 / -0.8 / -2.2 %; the document's
    # run 1 reached 6.7 / 2.0 / 7.2 % (table 4.10)
    f = solve_modes(updated, 12).freq_hz
    np.testing.assert_allclose(f[4:7], gvt[:3], rtol=0.03)


@pytest.fixture(scope="module")
def onsets():
    from flutterlab.examples.xdia.cli import first_onset
    from flutterlab.flutter.sol145 import run_sol145
    from flutterlab.flutter.summary import result_to_dict

    out = {}
    for config in ("backward", "forward"):
        sol = run_sol145(build_updated(config, "frequency", SHELL))
        s = sol.subcases[0]
        out[config] = first_onset(result_to_dict(s.result, s.crossings, s.id,
                                                 sol.vref)["crossings"])
    return out


@pytest.mark.slow       # two SOL 145 of the shell model: ~12 s
def test_flutter_backward_only(onsets):
    # sec. 3.1.2 / table 3.5: flutter with the mass backward below 60 m/s, none forward up to
    # 50 m/s (the tunnel tested to 40)
    assert onsets["backward"] is not None and onsets["backward"]["velocity"] < 60.0
    assert onsets["forward"] is None or onsets["forward"]["velocity"] > 50.0


@pytest.mark.slow       # shares the onsets fixture
@pytest.mark.xfail(strict=True, reason="issue 17 target not reached on the shell level: the "
                   "predicted onset is 36.8 m/s at 6.77 Hz (-11.3 % / +12.8 %), 33.4 m/s with "
                   "the pods' aerodynamics; the document's run 1 predicted 42 m/s")
def test_predicted_flutter_within_5_percent_and_8_percent(onsets):
    c = onsets["backward"]
    assert abs(c["velocity"] / 41.5 - 1) < 0.05
    assert abs(c["frequency_hz"] / 6.0 - 1) < 0.08
