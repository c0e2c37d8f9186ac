"""The GVT pairing of the X-DIA model (flutterlab.examples.xdia.gvt_pairing) and its place in
``flutterlab xdia``: the COMPARISON text and the ``gvt_pairing`` JSON key."""

from __future__ import annotations

import json

import pytest

from flutterlab.errors import ModelError
from flutterlab.examples.xdia import build_xdia
from flutterlab.examples.xdia.gvt_pairing import (
    GvtPairing,
    component_of_point,
    describe_modes,
    format_gvt_pairing,
    pair_gvt,
)
from flutterlab.fem import solve_modes


@pytest.fixture(scope="module")
def built():
    model = build_xdia("backward")
    return model, solve_modes(model, 20)


def test_component_of_point_follows_the_id_scheme():
    expect = {99: "fuselage", 150: "fuselage", 305: "wing", 1305: "wing", 345: "wing",
              22: "wing", 2902: "wing", 3010: "wing", 505: "pod", 1509: "pod", 610: "aileron",
              710: "fin", 785: "rudder", 800: "tailplane", 1805: "tailplane", 885: "elevator",
              1890: "elevator", 9001: "hinge", 12345: "other"}
    assert {p: component_of_point(p) for p in expect} == expect


def test_descriptions_of_the_first_modes(built):
    model, modes = built
    d = describe_modes(model, modes)
    assert len(d) == 20 and [m.mode for m in d] == list(range(1, 21))
    # modes 1-4: the suspension springs hold (nearly) all of the strain energy
    assert all(m.suspension_energy > 0.9 and not m.pairable for m in d[:4])
    # mode 5: symmetric wing bending, all its kinetic energy in the wing's out-of-plane DOFs
    assert "wing_bending:S" in d[4].tags and d[4].shares["wing_bending"] > 0.95
    assert d[4].pairable and d[4].observability > 0.95
    for m in d:     # shares are fractions of one kinetic energy
        assert 0.0 <= sum(m.shares.values()) <= 1.0 + 1e-9


def test_pairs_are_one_to_one_within_the_window(built):
    model, modes = built
    p = pair_gvt(model, modes, "backward", window=0.1)
    assert isinstance(p, GvtPairing)
    used = [q.model_mode for q in p.pairs]
    assert len(used) == len(set(used))
    assert all(abs(q.error_pct) <= 10.0 + 1e-9 for q in p.pairs)
    assert set(p.unmatched_gvt).isdisjoint(q.gvt_mode for q in p.pairs)
    assert len(p.pairs) + len(p.unmatched_gvt) == 17
    d = p.to_dict()
    json.dumps(d)
    assert d["n_band"] == 12 and d["mac"].startswith("none")


def test_a_description_restricts_the_pair(built):
    # GVT 1 described as a fuselage mode: the wing bending (model mode 5) may not take it
    model, modes = built
    p = pair_gvt(model, modes, "backward", descriptions={1: ("fuselage", ("fuselage",), "")})
    assert p.pair_of(1) is None and 1 in p.unmatched_gvt
    free = pair_gvt(model, modes, "backward", descriptions={})
    assert free.pair_of(1).model_mode == 5 and free.pair_of(1).basis == "frequency only"


def test_forward_configuration_is_paired_by_frequency_only(built):
    model = build_xdia("forward")
    p = pair_gvt(model, solve_modes(model, 20), "forward")
    assert p.table == "table 3.3"
    assert {q.basis for q in p.pairs} == {"frequency only"}


@pytest.mark.parametrize("kw, field", [({"config": "sideways"}, "config"),
                                       ({"window": 0.0}, "window"),
                                       ({"window": 1.5}, "window")])
def test_bad_arguments(built, kw, field):
    model, modes = built
    with pytest.raises(ModelError) as e:
        pair_gvt(model, modes, **kw)
    assert e.value.field == field


def test_modes_of_another_model_are_refused(built):
    _, modes = built
    other = build_xdia("backward")
    del other.grids[22]                       # a sensor grid fewer: another g-set
    with pytest.raises(ModelError, match="not the model's modes"):
        describe_modes(other, modes)


def test_text_table(built):
    model, modes = built
    text = format_gvt_pairing(pair_gvt(model, modes, "backward"))
    assert text.startswith("GVT PAIRING (table 3.4")
    assert "of the 12 GVT modes in 10-50 Hz paired within 5 %" in text
    assert "suspension mode" in text
    # with the caller's statuses: a column, every pair not named a prediction
    text = format_gvt_pairing(pair_gvt(model, modes, "backward"), {1: "calibrated"})
    rows = {int(ln.split()[0]): ln.split() for ln in text.splitlines()[2:19]}
    assert rows[1][5] == "calibrated" and rows[7][5] == "prediction"
    assert "status" in text.splitlines()[1]


@pytest.mark.slow       # the whole X-DIA pipeline (modes, DLM, PK): ~5 s, run once
def test_flutterlab_xdia_shows_the_pairing(capsys, monkeypatch):
    import flutterlab.examples.xdia.cli as xcli

    report = xcli.xdia_report("backward", False)
    monkeypatch.setattr(xcli, "xdia_report", lambda *a, **k: report)
    xcli.xdia_command("backward", False, False)                 # text
    out = capsys.readouterr().out
    head = out.index("COMPARISON WITH THE REFERENCE DOCUMENT")
    assert out.index("GVT PAIRING (table 3.4") > head
    assert "of the 12 GVT modes in 10-50 Hz paired within 5 %" in out
    xcli.xdia_command("backward", False, True)                  # --json
    g = json.loads(capsys.readouterr().out)["gvt_pairing"]
    assert g["config"] == "backward" and g["n_band"] == 12
    assert {"gvt_mode", "model_mode", "error_pct", "basis"} <= set(g["pairs"][0])
    assert g["pairs"][0]["gvt_mode"] == 1 and g["pairs"][0]["model_mode"] == 5
    # the nominal stick's bending and torsions were tuned (EI_flap, GJ: PARAM_STATUS), the
    # higher GVT modes fitted by nothing
    status = {q["gvt_mode"]: q["status"] for q in g["pairs"]}
    assert status[1] == status[2] == status[3] == "calibrated"
    assert status[7] == "prediction"
    assert "calibrated" in out.split("GVT PAIRING")[1]
    assert len(g["modes"]) == 20
