"""``flutterlab xdia`` (flutterlab.examples.xdia.cli.xdia_command): the JSON keys of the
``modes`` / ``flutter`` commands and the text tables; figures from data/reference.yaml."""

from __future__ import annotations

import json

import pytest
import typer

from flutterlab.examples.xdia import load_reference
from flutterlab.examples.xdia.cli import xdia_command


@pytest.mark.slow       # the whole X-DIA pipeline (modes, DLM, PK): ~5 s each
def test_json_has_the_modes_and_flutter_keys(capsys):
    xdia_command("backward", False, True)
    doc = json.loads(capsys.readouterr().out)
    for key in ("modes", "mass", "solver", "nmodes", "freq_hz", "subcases", "crossings",
                "messages", "parameters", "reference"):
        assert key in doc, key
    assert doc["config"] == "backward" and doc["updated"] is False
    assert len(doc["modes"]) == 20 and {"mode", "freq_hz", "eigenvalue"} <= set(doc["modes"][0])
    assert {"total", "cg", "inertia_cg"} <= set(doc["mass"])
    ref = load_reference()["model"]
    assert doc["mass"]["total"] == pytest.approx(ref["mass_total_kg"], rel=1e-6)   # table 4.4
    sub = doc["subcases"][0]
    assert sub["method"] == "PK" and sub["crossings"] == doc["crossings"]
    vel = {p["velocity"] for p in sub["points"]}
    assert min(vel) == 10.0 and max(vel) == 60.0
    assert any(c["direction"] == "onset" and c["velocity"] < 60.0 for c in doc["crossings"])
    # issue 17: the nominal model has no update; every compared number carries its status
    assert doc["update"] is None and doc["wing"] == "stick"
    rows = {r["quantity"]: r for r in doc["comparison"]}
    assert {r["status"] for r in rows.values()} <= {"prediction", "calibrated"}
    assert rows["flutter speed, mass backward"]["status"] == "prediction"
    assert rows["flutter speed, mass backward"]["document"] == 41.5      # sec. 3.1.2
    assert rows["flutter frequency, mass backward"]["document"] == 6.0   # sec. 7.2.1
    assert rows["total mass"]["status"] == "calibrated"
    assert rows["Ixx about the CG"]["status"] == "prediction"


@pytest.mark.slow
def test_text_output_and_errors(capsys):
    xdia_command("forward", False, False)
    out = capsys.readouterr().out
    assert "R E A L   E I G E N V A L U E S" in out
    assert "G R I D   P O I N T   W E I G H T" in out
    assert "FLUTTER / DIVERGENCE POINTS" in out and "no flutter onset" in out
    with pytest.raises(typer.Exit) as e:
        xdia_command("sideways", False, False)
    assert e.value.exit_code == 2
    assert "configuration must be one of backward, forward" in capsys.readouterr().err


def test_updated_without_a_shipped_design_is_a_clear_error(capsys, monkeypatch, tmp_path):
    import flutterlab.examples.xdia.updated as upd

    monkeypatch.setattr(upd, "_data_dir", lambda: tmp_path)    # a package without the design
    with pytest.raises(typer.Exit) as e:
        xdia_command("backward", True, False)
    assert e.value.exit_code == 2
    err = capsys.readouterr().err
    assert "no updated X-DIA model" in err and upd.UPDATED_DESIGN in err


@pytest.mark.slow
def test_plots(tmp_path):
    # V-g with the wind-tunnel speed, the three flutter-relevant modes on the mesh, sensor MAC
    from flutterlab.examples.xdia.cli import xdia_report

    doc, _ = xdia_report("backward", False, tmp_path)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["xdia_backward_automac_sensors.png", "xdia_backward_mode5.png",
                     "xdia_backward_mode6.png", "xdia_backward_mode7.png",
                     "xdia_backward_vg_sc1.png"]
    assert all((tmp_path / n).stat().st_size > 5000 for n in names)
    assert len(doc["plots"]) == 5


# --------------------------------------------------------------------- issue 17: the designs


@pytest.fixture(scope="module")
def flutter_design():
    # `--updated` alone: the whole pipeline on the flutter-targeted design, ~5 s (shared)
    from flutterlab.examples.xdia.cli import xdia_report

    return xdia_report("backward", True)


@pytest.mark.slow       # the fixture: the X-DIA pipeline, ~5 s
def test_updated_alone_is_the_flutter_targeted_design(flutter_design):
    doc, _ = flutter_design
    assert doc["updated"] is True and doc["update"]["design"] == "flutter"
    assert doc["update"]["flutter_is_target"] is True
    obj = {t["name"]: t for t in doc["update"]["objective"]}
    assert obj["flutter_speed"]["target"] == 41.5 and obj["flutter_speed"]["units"] == "m/s"
    assert [obj[n]["target"] for n in ("first_bending", "first_torsion", "second_torsion")] \
        == [pytest.approx(5.20), 7.65, 7.65]
    rows = {r["quantity"]: r for r in doc["comparison"]}
    assert rows["flutter speed, mass backward"]["status"] == "calibrated"
    assert rows["flutter frequency, mass backward"]["status"] == "prediction"
    assert "parameters" not in doc
    for key in ("modes", "mass", "solver", "crossings", "subcases", "reference"):
        assert key in doc


@pytest.mark.slow       # shares the fixture (no second run)
def test_updated_text_says_which_design_and_what_was_a_target(flutter_design, capsys,
                                                              monkeypatch):
    import flutterlab.examples.xdia.cli as xcli

    monkeypatch.setattr(xcli, "xdia_report", lambda *a, **k: flutter_design)
    xdia_command("backward", True, False)
    out = capsys.readouterr().out
    assert "design 'flutter': --updated alone means this one" in out
    assert "the flutter speed is a TARGET (calibrated)" in out
    assert "COMPARISON WITH THE REFERENCE DOCUMENT" in out
    line = next(ln for ln in out.splitlines() if ln.startswith("flutter speed, mass backward"))
    assert "calibrated" in line
    assert "the document does not state it" in out       # the air density's label


def test_update_info_of_both_designs():
    from flutterlab.examples.xdia.updated import DEFAULT_DESIGN, design_name, update_info

    assert DEFAULT_DESIGN == "flutter" and design_name(True) == "flutter"
    assert design_name(False) is None and design_name("Frequency") == "frequency"
    assert update_info("flutter").flutter_is_target is True
    f = update_info("frequency")
    assert f.flutter_is_target is False and len(f.objective) == 3
    assert f.to_dict()["design"] == "frequency"
    # the shell level: one design, frequency-only (the document's first updating run)
    assert design_name(True, "shell") == "frequency"
    s = update_info(True, "shell")
    assert s.study == "xdia_shell_update_frequency.yaml" and s.flutter_is_target is False
    assert [t["kind"] for t in s.objective] == ["frequency"] * 3
    assert set(s.variables) == {"t_upper_web", "t_vertical_webs", "t_side_flanges"}


@pytest.mark.parametrize("args, msg", [
    (("backward", "sideways", False), "updated design must be one of flutter, frequency"),
    (("backward", "flutter", False, None, "shell"), "the shell level has no 'flutter' design"),
    (("backward", False, False, None, "plate"), "wing fidelity must be one of stick, shell"),
])
def test_bad_design_or_wing_is_a_clear_error(args, msg, capsys):
    with pytest.raises(typer.Exit) as e:
        xdia_command(*args)
    assert e.value.exit_code == 2
    assert msg in capsys.readouterr().err


def test_cli_design_word_needs_updated_and_wing_choice():
    from typer.testing import CliRunner

    from flutterlab.cli import app

    r = CliRunner().invoke(app, ["xdia", "frequency"])
    assert r.exit_code == 2 and "--updated frequency" in r.output
    r = CliRunner().invoke(app, ["xdia", "--wing", "plate"])
    assert r.exit_code == 2 and "stick, shell" in r.output


def test_comparison_rows_of_the_shell_level():
    # the shell's modes 5-7 against the GVT (table 3.4) and the document's plate model (table
    # 4.5), without running the pipeline: a document with the report's keys
    from flutterlab.examples.xdia.cli import comparison_rows

    ref = load_reference()
    doc = {"reference": {"mass_total_kg": ref["model"]["mass_total_kg"],
                         "cg_m": ref["model"]["cg_m"], "inertia_kgm2": ref["model"]["inertia_kgm2"],
                         "frequencies_hz": ref["numerical_frequencies_hz"]["plate_backward"],
                         "flutter_experimental_backward_mps": 41.5,
                         "tunnel_peaks_hz": {k: ref["open_loop_peak_frequencies_hz"][k] for k
                                             in ("speeds_mps", "bending_tunnel",
                                                 "torsion_tunnel")}},
           # PK points of the bending (mode 5) and symmetric torsion (mode 7); none at 40 m/s
           "subcases": [{"points": [{"mode": m, "velocity": v, "frequency_hz": fr}
                                    for m, v, fr in ((5, 20.0, 5.3), (5, 30.0, 5.5),
                                                     (7, 20.0, 7.6), (7, 30.0, 7.3),
                                                     (6, 40.0, 7.0))]}],
           "mass": {"total": 59.42, "cg": [-0.779, 0.0, 0.077],
                    "inertia_cg": ref["model"]["inertia_kgm2"]},
           "crossings": [{"direction": "onset", "kind": "flutter", "velocity": 33.7,
                          "frequency_hz": 6.72}],
           "inertia_bound": {"document_sum_m_y2": 12.855, "fuselage_mass": 53.9,
                             "fuselage_half_width": 0.29, "bound": 8.12}}
    f = [0.3, 1.2, 2.5, 3.3, 5.589, 6.851, 6.867]
    rows = {r["quantity"]: r for r in comparison_rows(doc, f, "backward", "shell", None)}
    plate = rows["mode 6 torsion, anti-symmetric / plate model"]
    assert plate["document"] == 6.851 and plate["error_pct"] == pytest.approx(0.0)
    assert plate["source"] == "table 4.5"
    assert rows["mode 5 first bending / GVT 1"]["document"] == 5.20
    assert rows["flutter speed, mass backward"]["error_pct"] == pytest.approx(
        100 * (33.7 / 41.5 - 1))
    assert {r["status"] for r in rows.values()} <= {"prediction", "calibrated"}
    # the nominal shell's plate-model rows are calibrated (the section is tuned to table 4.5),
    # its GVT rows predictions
    assert plate["status"] == "calibrated"
    assert rows["mode 6 torsion, anti-symmetric / GVT 2"]["status"] == "prediction"
    # the in-wind frequencies against the tunnel's chirp peaks (fig. 7.8): predictions; a
    # speed the sweep does not hold has no model value and says so
    wind = rows["mode 7 symmetric torsion at 30 m/s (PK)"]
    assert (wind["model"], wind["document"], wind["status"]) == (7.3, 7.053, "prediction")
    assert wind["source"].endswith("fig. 7.8")
    assert rows["mode 5 first bending at 20 m/s (PK)"]["error_pct"] == pytest.approx(
        100 * (5.3 / 5.253 - 1))
    gap = rows["mode 5 first bending at 40 m/s (PK)"]
    assert gap["model"] is None and "not a velocity of the sweep" in gap["basis"]
    # the updated shell: its GVT rows are targets, the document's run 1 (table 4.9) a prediction
    from flutterlab.examples.xdia.updated import update_info

    doc["reference"]["run1_frequencies_hz"] = [5.55, 7.28, 7.31]
    rows = {r["quantity"]: r for r in comparison_rows(doc, f, "backward", "shell",
                                                      update_info(True, "shell"))}
    run1 = rows["mode 7 torsion, symmetric / plate model, run 1"]
    assert run1["document"] == 7.31 and run1["source"] == "table 4.9"
    assert run1["status"] == "prediction"
    assert rows["mode 7 torsion, symmetric / GVT 3"]["status"] == "calibrated"
    assert rows["flutter speed, mass backward"]["status"] == "prediction"
    assert "mode 7 torsion, symmetric / plate model" not in rows
