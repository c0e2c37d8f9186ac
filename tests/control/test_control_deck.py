"""``flutterlab control design|analyze DECK.bdf``: control laws on a NASTRAN deck (issue 12).

No shared deck has AESURF cards, so the test deck is the built-in updated X-DIA written out with
:func:`flutterlab.io.write_bdf.write_bdf` (SOL 145: AESURF AILR/AILL/ELEV/RUDDER, AERO, MKAERO1,
FLUTTER 30, TABDMP1).  Its family (:func:`flutterlab.control.deck.deck_family`) drives the
ailerons through their AESURF columns (ideal servos) where the built-in family drives the hinge
springs (mode coupling); with no command both have the same open-loop roots.  Building a family
takes ~20 s (the DLM on ~50 reduced frequencies): each deck family is built once for the module
(``_CACHE``), bad inputs are refused before any modes are computed.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from flutterlab.cli import app
from flutterlab.control import cli as control_cli

SPEEDS = "40,42,45,47"              # the family speeds of the built-in X-DIA family
_CACHE: dict = {}
_REAL = control_cli._deck_family


def invoke(*args):
    return CliRunner().invoke(app, ["control", *map(str, args)])


def _cached_family(deck, setup):
    key = (str(deck), setup)
    if key not in _CACHE:
        _CACHE[key] = _REAL(deck, setup)
    return _CACHE[key]


def _write(model, path):
    from flutterlab.io.write_bdf import write_bdf

    return write_bdf(model, path, sol=145)


@pytest.fixture(scope="module")
def decks(tmp_path_factory):
    """The updated X-DIA (backward) as a deck, the forward configuration (another deck) and
    the backward one without AESURF cards."""
    from flutterlab.examples.xdia.updated import build_updated

    d = tmp_path_factory.mktemp("decks")
    out = {"backward": _write(build_updated("backward"), d / "xdia.bdf"),
           "forward": _write(build_updated("forward"), d / "xdia_forward.bdf")}
    bare = build_updated("backward")
    bare.aero.aesurf.clear()
    out["no_aesurf"] = _write(bare, d / "xdia_no_aesurf.bdf")
    return out


@pytest.fixture()
def no_work(monkeypatch):
    """Computing modes or aerodynamics fails the test: the inputs were not checked first."""
    import flutterlab.ss.rom

    def refuse(*args, **kwargs):
        raise AssertionError("the modes were computed before the inputs were checked")
    monkeypatch.setattr(flutterlab.ss.rom, "rom_inputs", refuse)
    monkeypatch.setattr(control_cli, "_family", refuse)


@pytest.fixture(scope="module")
def lqg(decks, tmp_path_factory):
    """An LQG designed above the open-loop flutter speed (45 m/s) on the deck, via the CLI."""
    out = tmp_path_factory.mktemp("ctrl") / "lqg.h5"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(control_cli, "_deck_family", _cached_family)
        res = invoke("design", decks["backward"], "--law", "lqg", "--surfaces", "AILL,AILR",
                     "--sensors", "2901,2902,22,23", "--speed", "45", "--family-speeds",
                     SPEEDS, "--out", out, "--json")
    assert res.exit_code == 0, res.output
    return out, json.loads(res.output)


def test_exported_deck_reads_back_with_aesurf(decks):
    from flutterlab.io import read_bdf

    m = read_bdf(decks["backward"])
    am = m.aero
    assert {a.label for a in am.aesurf.values()} == {"AILR", "AILL", "ELEV", "RUDDER"}
    assert am.ref.refc == pytest.approx(0.244) and am.ref.rhoref == pytest.approx(1.225)
    assert am.mkaero and 30 in am.flutter and m.subcases[0].fmethod == 30
    assert {2901, 2902, 22, 23} <= set(m.grids)


@pytest.mark.parametrize("args, text", [
    (["design", "{tmp}/missing.bdf", "--law", "lqg", "--surfaces", "AILL", "--sensors", "22",
      "--speed", "45", "--out", "{tmp}/c.h5"], "deck not found"),
    (["design", "{tmp}", "--law", "lqg", "--surfaces", "AILL", "--sensors", "22",
      "--speed", "45", "--out", "{tmp}/c.h5"], "is a directory"),
    (["design", "{deck}", "--law", "lqg", "--surfaces", "AILL,FLAP9", "--sensors", "22",
      "--speed", "45", "--out", "{tmp}/c.h5"], "unknown AESURF label 'FLAP9'"),
    (["design", "{deck}", "--law", "lqg", "--surfaces", "AILL", "--sensors", "2901,777777",
      "--speed", "45", "--out", "{tmp}/c.h5"], "unknown grid 777777"),
    (["design", "{deck}", "--law", "lqg", "--surfaces", "AILL", "--sensors", "29x1",
      "--speed", "45", "--out", "{tmp}/c.h5"], "'29x1' is not a grid id"),
    (["design", "{bare}", "--law", "lqg", "--surfaces", "AILL", "--sensors", "22",
      "--speed", "45", "--out", "{tmp}/c.h5"], "has no AESURF card"),
    (["design", "{deck}", "--law", "lqg", "--surfaces", "AILL", "--sensors", "22",
      "--out", "{tmp}/c.h5"], "give the design speed"),
    (["design", "{deck}", "--law", "lqg", "--sensors", "22", "--speed", "45",
      "--out", "{tmp}/c.h5"], "--surfaces"),
    (["design", "{deck}", "--law", "soff", "--surfaces", "AILL", "--sensors", "22",
      "--speed", "45", "--out", "{tmp}/c.h5"], "not defined on a deck"),
    (["design", "{deck}", "--law", "ilaf", "--surfaces", "AILL,AILR", "--pair", "AILL:2905",
      "--speed", "45", "--out", "{tmp}/c.h5"], "AILR have no paired sensor"),
    (["design", "{deck}", "--law", "ilaf", "--surfaces", "AILL", "--pair", "AILL-2905",
      "--speed", "45", "--out", "{tmp}/c.h5"], "--pair expects SURFACE:GRID"),
    (["design", "{deck}", "--law", "ilaf", "--surfaces", "AILL", "--pair", "AILL:777777",
      "--speed", "45", "--out", "{tmp}/c.h5"], "unknown grid 777777"),
    (["design", "{deck}", "--law", "lqg", "--surfaces", "AILL", "--sensors", "22",
      "--pair", "AILL:22", "--speed", "45", "--out", "{tmp}/c.h5"], "--pair is for ILAF"),
    (["design", "xdia", "--law", "lqg", "--surfaces", "AILL", "--out", "{tmp}/c.h5"],
     "deck options"),
    (["analyze", "{tmp}/missing.bdf", "--controller", "{tmp}/c.h5", "--speeds", "40:50:1"],
     "deck not found"),
])
def test_bad_deck_inputs_are_refused_before_any_work(no_work, decks, tmp_path, args, text):
    fill = {"tmp": tmp_path, "deck": decks["backward"], "bare": decks["no_aesurf"]}
    res = invoke(*[a.format(**fill) for a in args])
    assert res.exit_code == 2, res.output
    assert text in res.output, res.output
    assert "Traceback" not in res.output and "unexpected" not in res.output, res.output


def test_controller_of_the_built_in_model_is_refused_on_a_deck(no_work, decks, tmp_path):
    import control

    from flutterlab.control.designs import ControllerDesign, save_controller_design
    from flutterlab.examples.xdia.control import xdia_chain

    ch = xdia_chain("lqg")
    K = control.ss([], [], [], np.zeros((2, 4)), inputs=ch.measurements, outputs=ch.controls)
    p = save_controller_design(tmp_path / "xdia.h5", ControllerDesign("lqg", K, ch, (45.0,)),
                               "0" * 64, meta={"model": "xdia"})
    res = invoke("analyze", decks["backward"], "--controller", p, "--speeds", "40,45")
    assert res.exit_code == 2, res.output
    assert "designed for the built-in model 'xdia', not for a deck" in res.output, res.output


@pytest.mark.slow
def test_lqg_on_a_deck_design_and_analyze(decks, lqg, monkeypatch):
    """Design + analyze --json on the deck: the open loop is the built-in model's, the LQG
    designed at 45 m/s (above the open-loop flutter, ~41.7 m/s) is stable at 45 m/s."""
    from flutterlab.examples.xdia.control import xdia_family

    out, d = lqg
    assert d["model"] == "deck" and d["law"] == "lqg" and d["speeds"] == [45.0]
    assert d["surfaces"] == ["AILL", "AILR"] and d["sensors"] == [2901, 2902, 22, 23]
    assert d["inputs"] == ["grid2901_acc", "grid2902_acc", "grid22_acc", "grid23_acc"]
    assert d["outputs"] == ["u_delta_c_AILL", "u_delta_c_AILR"]
    assert d["order"] == 30 and d["weights"]["QN"] == "1000 I (rad^2 s)"     # DECK_LQG_ORDER
    assert [c["velocity"] for c in d["design_speed_stability"]] == [45.0]
    assert d["design_speed_stability"][0]["max_real"] < 0          # closed loop stable at 45
    monkeypatch.setattr(control_cli, "_deck_family", _cached_family)
    res = invoke("analyze", decks["backward"], "--controller", out, "--speeds", "40,44,48",
                 "--search-to", "52", "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    # open loop = the built-in family's: same modes and DLM (the deck keeps ~13 digits, large
    # field), same RFA speeds; the servos differ only in how a command enters.  The flutter
    # searches stop at xtol = 1e-7 (relative): 1e-6 relative covers both.
    ol = xdia_family()[0].flutter(40.0, 52.0).point
    got = doc["open_loop"]["flutter"]
    assert got["velocity"] == pytest.approx(ol.velocity, rel=1e-6)
    assert got["frequency_hz"] == pytest.approx(ol.frequency_hz, rel=1e-6)
    assert 41.0 < got["velocity"] < 42.5
    cl = doc["closed_loop"]["flutter"]
    assert cl is None or cl["velocity"] > 45.0 > got["velocity"]
    full = doc["closed_loop_full_model"]
    assert full is not None and full["converged"]
    assert full["flutter"] is None or full["flutter"]["velocity"] > 45.0
    assert [(m["velocity"], m["loop"]) for m in doc["margins"]] == [
        (v, lp) for v in (40.0, 44.0, 48.0) for lp in ("AILL", "AILR", "all")]
    rob = {r["variant"] for r in doc["robustness"]}
    assert {"gain 100 %", "delay 5 ms", "loss of grid2901", "loss of grid23",
            "sensor noise 0.01 rms"} <= rob
    assert doc["model"] == "deck" and doc["deck"] == str(decks["backward"])


@pytest.mark.slow
def test_controller_of_another_model_is_refused(decks, lqg):
    out, _ = lqg
    res = invoke("analyze", "xdia", "--controller", out, "--speeds", "40,45")
    assert res.exit_code == 2 and "designed for the deck" in res.output, res.output
    # the forward configuration: same cards, names and sizes, other modes
    res = invoke("analyze", decks["forward"], "--controller", out, "--speeds", "40,45")
    assert res.exit_code == 2, res.output
    assert "designed for another deck" in res.output, res.output
