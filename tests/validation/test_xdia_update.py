"""The updated X-DIA model shipped with the package (issue 5, "done means") against the
reference document (``shared/spec/000_9bc9668ea5b11ab1.txt``, sec. 4.3; figures read from
``shared/xdia/reference.yaml``).

The shipped design ``flutterlab/examples/xdia/data/xdia_updated_design.yaml`` is the result of the
update study ``xdia_update_study.yaml`` next to it (targets 5.20 / 7.65 / 7.65 Hz, the thesis'
averaged torsions, sec. 4.3.3, plus the wind-tunnel flutter speed 41.5 m/s, sec. 3.1.2).
Tolerances are the issue's: the first bending and both torsions within 2 % of their targets,
the backward flutter speed within 3 % of 41.5 m/s, and no flutter below 50 m/s with the same
structure and the sliding mass forward.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from flutterlab.correlate import mac
from flutterlab.examples.xdia import build_xdia, data_path, model_from_ref
from flutterlab.examples.xdia.updated import UPDATED_DESIGN, build_updated
from flutterlab.fem import solve_modes
from flutterlab.flutter.sol145 import run_sol145
from flutterlab.update import load_design, load_study

TARGETS = ("first_bending", "first_torsion", "second_torsion")
START_MODES = (5, 6, 7)      # DRESP1 FREQ 5 / 6 / 7 of sec. 4.3.2 (1-based, 4 rigid modes first)


@pytest.fixture(scope="module")
def ref(shared):
    return yaml.safe_load((shared / "xdia" / "reference.yaml").read_text())


@pytest.fixture(scope="module")
def updated():
    return {c: build_updated(c) for c in ("backward", "forward")}


def _paired(model, nominal):
    """Frequencies and mass-weighted MACs of the modes of ``model`` that match the nominal
    model's modes 5, 6, 7 (first bending, anti-symmetric and symmetric torsion)."""
    from flutterlab.fem.assembly import assemble

    m0 = solve_modes(nominal, 12)
    m1 = solve_modes(model, 12)
    M = assemble(model).Mgg
    ref = m0.phi_g[:, [k - 1 for k in START_MODES]]
    macs = mac(ref, m1.phi_g, W=M)
    idx = np.argmax(macs, axis=1)
    return m1.freq_hz[idx], macs[np.arange(len(idx)), idx], idx


def _onsets(model, vmax):
    r = run_sol145(model)
    s = r.subcases[0]
    assert not r.messages and np.all(s.result.converged)
    return [c for c in s.crossings
            if c.kind == "flutter" and c.direction == "onset" and c.velocity < vmax]


def test_shipped_design_is_the_converged_study_result():
    design = load_design(data_path(UPDATED_DESIGN))
    study = load_study(data_path("xdia_update_study.yaml"))
    assert design.converged and study.model_ref == "xdia:backward"
    assert "xdia" in design.source_model and "backward" in design.source_model
    assert study.output.design == data_path(UPDATED_DESIGN)
    # every saved value lies inside the study's bounds
    values = dict(design.variables)
    for v in study.variables:
        assert v.lower <= values[v.name] <= v.upper, v.name
    # the pod keeps its mass (0.5 kg housing + 0.2 kg sliding mass, sec. 2.1.2)
    for cfg in ("backward", "forward"):
        nominal, upd = build_xdia(cfg), build_updated(cfg)
        for side in ((20008, 20009, 20010, 20011), (20021, 20022, 20023, 20024)):
            assert sum(upd.masses[k].mass for k in side) == pytest.approx(0.5, rel=1e-12)
        m0, m1 = solve_modes(nominal, 6).mass, solve_modes(upd, 6).mass
        assert m1.total == pytest.approx(m0.total, rel=1e-12)        # table 4.4, 59.42 kg
        np.testing.assert_allclose(m1.cg, m0.cg, atol=1e-3)            # fig. 4.7, within 1 mm


def test_updated_frequencies_within_2_percent(updated, ref):
    # sec. 4.3.3: targets 5.20 / 7.65 / 7.65 Hz (reference.yaml updating.targets_hz)
    target = np.array([ref["updating"]["targets_hz"][t] for t in TARGETS])
    f, mac, idx = _paired(updated["backward"], build_xdia("backward"))
    assert len(set(idx)) == 3 and np.all(mac > 0.9), (idx, mac)
    np.testing.assert_allclose(f, target, rtol=0.02)
    # the nominal model misses the anti-symmetric torsion by more than that (5.5 %)
    f0, _, _ = _paired(build_xdia("backward"), build_xdia("backward"))
    assert abs(f0[1] / target[1] - 1) > 0.02


@pytest.mark.slow
def test_updated_backward_flutter_within_3_percent(updated, ref):
    exp = ref["flutter"]["experimental_backward_mps"]          # 41.5 m/s, wind tunnel
    on = _onsets(updated["backward"], 60.0)
    assert on, "no flutter with the mass backward"
    c = min(on, key=lambda c: c.velocity)
    assert c.reliable
    assert c.velocity == pytest.approx(exp, rel=0.03)
    # bending-torsion coalescence (sec. 2.4): between the first bending and the torsions
    f, _, _ = _paired(updated["backward"], build_xdia("backward"))
    assert f[0] < c.frequency_hz < max(f[1], f[2])


@pytest.mark.slow
def test_updated_forward_no_flutter_below_50(updated):
    on = _onsets(updated["forward"], 50.0)
    assert not on, [(c.mode, c.velocity) for c in on]


@pytest.mark.slow
def test_study_objective_at_the_shipped_design():
    """The study file builds its problem (pairing the targets with the start model's modes 5, 6,
    7) and, evaluated at the shipped design, gives the shipped model's figures and an objective
    38x below the start's (1.400e-2 -> 3.723e-4 when the study was run: 12 SLSQP iterations,
    about 6 minutes, too long for the test suite)."""
    from flutterlab.update.study import build_problem

    study = load_study(data_path("xdia_update_study.yaml"))
    problem = build_problem(study, builtin=model_from_ref)
    start = problem.start()
    assert list(problem.pairing + 1) == list(START_MODES)
    design = dict(load_design(data_path(UPDATED_DESIGN)).variables)
    x = np.array([design[n] for n in problem.space.free])
    ev = problem.evaluate(x)
    assert start.objective == pytest.approx(1.400e-2, rel=1e-3)
    assert ev.objective == pytest.approx(3.723e-4, rel=1e-2)
    assert np.all(ev.tracking_mac > 0.95) and not ev.warnings
    np.testing.assert_allclose(ev.frequencies_hz, [5.20, 7.65, 7.65], rtol=0.02)
    assert ev.flutter_speed == pytest.approx(41.5, rel=0.03)
