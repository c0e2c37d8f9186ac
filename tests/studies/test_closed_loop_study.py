"""Closed-loop studies: the controller's gain, an added delay, a lost sensor (LQG45 on the X-DIA
state-space family, designed here); refusals before any work."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from flutterlab.errors import ModelError
from flutterlab.studies import cli as study_cli
from flutterlab.studies import read_study
from flutterlab.studies.closed_loop import closed_loop_sample, sweep_closed_loop
from flutterlab.studies.params import parse_vary

from ..cli.conftest import invoke, one_line_error


@pytest.fixture(scope="module")
def lqg45(tmp_path_factory):
    """The X-DIA family (built once, ~35 s), LQG45 designed on it and saved, the study base."""
    from flutterlab.control.designs import save_controller_design
    from flutterlab.control.io import model_fingerprint
    from flutterlab.examples.xdia.control import design_xdia, xdia_family

    fam, inp = xdia_family()
    design = design_xdia("lqg", fam, inp, speed=45.0)
    path = tmp_path_factory.mktemp("ctrl") / "lqg45.h5"
    save_controller_design(path, design, model_fingerprint(fam[0].sys))
    base = study_cli.closed_loop_study_base(path, family=(fam, inp))
    return fam, design, path, base


@pytest.mark.slow
def test_gain_one_is_the_nominal_and_gain_zero_the_open_loop(lqg45):
    from flutterlab.control.closed_loop import feedback_law, flutter_onset

    fam, design, _, base = lqg45
    ref = flutter_onset(fam, feedback_law(design.chain, design.sys), base.v_lo, base.v_hi)
    nom = closed_loop_sample(base, gain=1.0, delay=0.0)
    # LQG45 as designed is stable over 30 .. 65 m/s (the RFA's Mach holds to ~67 m/s): the
    # same flutter_onset result, a flag and NaN, not a number
    assert ref.point is None and nom.status == 1 and np.isnan(nom.velocity)
    assert nom.message == ref.message and base.nominal.message == ref.message
    # at 250 % gain it flutters in the range (near 56 m/s, a 25 Hz mode): the same call on the
    # same plants, equal up to rounding (1e-12 relative)
    ch = dataclasses.replace(design.chain, gain_scale=2.5)
    ref = flutter_onset(fam, feedback_law(ch, design.sys), base.v_lo, base.v_hi)
    hi = closed_loop_sample(base, gain=2.5)
    assert ref.point is not None and hi.status == 0
    assert hi.velocity == pytest.approx(ref.point.velocity, rel=1e-12)
    assert hi.frequency_hz == pytest.approx(ref.point.frequency_hz, rel=1e-12)
    # gain 0 opens the loop: the family's own flutter search on another grid; both Brent to
    # 1e-7 relative on the same (F1), so 1e-5 relative
    ol = fam.flutter(base.v_lo, base.v_hi)
    zero = closed_loop_sample(base, gain=0.0)
    assert zero.status == 0
    assert zero.velocity == pytest.approx(ol.point.velocity, rel=1e-5)
    assert zero.frequency_hz == pytest.approx(ol.point.frequency_hz, rel=1e-5)
    assert base.open_loop.velocity == pytest.approx(ol.point.velocity, rel=1e-12)
    assert zero.velocity < hi.velocity


@pytest.mark.slow
def test_delay_sweep_lowers_the_flutter_speed_and_is_written(lqg45, tmp_path):
    fam, _, path, base = lqg45
    res = invoke("study", "sweep", "xdia", "--controller", path, "--param", "delay",
                 "--values", "0,0.005,0.01,0.015", "--out", tmp_path / "delay.nc")
    assert res.exit_code == 0, res.output
    ds = read_study(tmp_path / "delay.nc")
    v = ds["flutter_velocity"].values
    # the maximum stable speed falls with the delay: above 65 m/s (stable over the range,
    # NaN + flag) at 0 and 5 ms, then a flutter speed that falls from 10 to 15 ms
    assert list(ds["status"].values) == [1, 1, 0, 0], list(ds["message"].values)
    assert np.all(np.isnan(v[:2])) and base.v_lo < v[3] < v[2] < base.v_hi, v
    np.testing.assert_array_equal(ds["delay"].values, [0.0, 0.005, 0.01, 0.015])
    assert np.all(ds["gain"].values == 1.0) and np.all(ds["stiffness"].values == 1.0)
    assert ds.attrs["parameter"] == "delay" and ds.attrs["law"] == "lqg"
    # a lost sensor: a flag or a number, never both; its name kept beside the result
    lost = sweep_closed_loop(base, "sensor_loss", "L_LE_tip")
    assert str(lost["sensor_loss"].values[0]) == "L_LE_tip"
    ok = lost["status"].values == 0
    assert np.all(np.isfinite(lost["flutter_velocity"].values) == ok)


@pytest.mark.slow
def test_unknown_sensor_refused(lqg45):
    _, _, path, base = lqg45
    with pytest.raises(ModelError, match="unknown sensor 'L_tip'"):
        sweep_closed_loop(base, "sensor_loss", "L_LE_tip,L_tip")
    with pytest.raises(ModelError, match="unknown sensor"):
        closed_loop_sample(base, sensor_loss="nowhere")
    # on the command line: before the family is built (the design file is read only)
    study_cli._xdia_family.cache_clear()
    one_line_error(invoke("study", "sweep", "xdia", "--controller", path, "--param",
                          "sensor_loss", "--values", "L_LE_tip,R_TE_tipp"),
                   "unknown sensor 'R_TE_tipp'")
    assert study_cli._xdia_family.cache_info().currsize == 0


@pytest.fixture
def no_build(monkeypatch):
    """Fail if the command gets as far as building a model or a family."""
    def boom(*args):
        raise AssertionError("a model was built")

    monkeypatch.setattr(study_cli, "_xdia_base", boom)
    monkeypatch.setattr(study_cli, "_xdia_family", boom)


def test_control_parameter_without_controller_refused(no_build, tmp_path):
    one_line_error(invoke("study", "mc", "xdia", "--n", "10", "--vary", "gain:10%"),
                   "'gain' is a closed-loop parameter: give the controller file")
    one_line_error(invoke("study", "sweep", "xdia", "--param", "delay", "--values", "0,0.01"),
                   "--controller")
    # with a controller: structural parameters are refused (not combined with the loop)
    ctrl = tmp_path / "ctrl.h5"
    ctrl.write_text("x")
    one_line_error(invoke("study", "mc", "xdia", "--n", "10", "--controller", ctrl,
                          "--vary", "gain:10%,stiffness:5%"), "is a structural parameter")


def test_closed_loop_vary_parsing():
    specs = parse_vary("gain:10%,delay:2ms", closed_loop=True)
    assert [(s.name, s.distribution) for s in specs] == [("gain", "lognormal"),
                                                          ("delay", "halfnormal")]
    assert specs[1].size == pytest.approx(0.002, rel=1e-15)
    assert dataclasses.replace(specs[1]).describe().startswith("delay: half-normal")
    for bad, words in (("delay:2ms:normal", "half-normal"), ("sensor_loss:1", "swept"),
                       ("delay:-1ms", "positive")):
        with pytest.raises(ModelError, match=words):
            parse_vary(bad, closed_loop=True)
