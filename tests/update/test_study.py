"""``flutterlab update STUDY.yaml`` through :func:`flutterlab.update.cli.update_command`."""

from __future__ import annotations

import json

import numpy as np
import pytest

from flutterlab.errors import ModelError
from flutterlab.io import read_bdf
from flutterlab.update import apply_design, load_design, load_study
from flutterlab.update.cli import update_command
from tests.update._models import two_dof_eigenvalues

DECK = """SOL 103
CEND
SUBCASE 1
  METHOD = 1
BEGIN BULK
EIGRL,1,,,2
GRID,1,,0.,0.,0.,,23456
GRID,2,,1.,0.,0.,,23456
PELAS,1,1000.
CELAS1,1,1,1,1
CELAS2,2,2000.,1,1,2,1
CONM2,101,1,,1.0
CONM2,102,2,,2.0
ENDDATA
"""


def write_study(tmp_path, extra="", maxiter=100, variables=None):
    (tmp_path / "chain.bdf").write_text(DECK)
    f = np.sqrt(two_dof_eigenvalues(1500.0, 2500.0, 1.0, 2.0)) / (2 * np.pi)
    (tmp_path / "gvt.csv").write_text("# measured\nmode,damped_freq_hz,undamped_freq_hz\n"
                                      f"1,{f[0]:.12f},{f[0]:.12f}\n")
    variables = variables or """
  - {name: k1, lower: 500, upper: 3000, targets: [{card: PELAS, id: 1, field: K}]}
  - {name: k2, lower: 500, upper: 4000, targets: [{card: CELAS2, id: 2, field: K}]}"""
    text = f"""model: chain.bdf
gvt: gvt.csv
targets:
  - {{name: first, gvt_mode: 1, mode: 1}}
  - {{name: second, frequency_hz: {f[1]:.12f}, mode: 2, weight: 1.0}}
variables:{variables}
optimizer: {{method: slsqp, maxiter: {maxiter}, ftol: 1.0e-16}}
output: {{results: chain_update.json}}
{extra}"""
    p = tmp_path / "study.yaml"
    p.write_text(text)
    return p


def test_update_command_prints_iterations_tables_and_saves(tmp_path, capsys):
    study = write_study(tmp_path)
    assert update_command(study) == 0
    out = capsys.readouterr().out
    assert "objective" in out.splitlines()[0]                       # iteration header
    assert "SENSITIVITY" in out and "MODEL UPDATE" in out and "CONVERGED" in out
    assert "saved" in out
    deck = tmp_path / "study_updated.bdf"
    design = tmp_path / "study_design.yaml"
    assert deck.is_file() and design.is_file() and (tmp_path / "chain_update.json").is_file()
    back = read_bdf(deck)
    assert back.properties[1].k == pytest.approx(1500.0, rel=1e-6)
    assert back.elements[2].k == pytest.approx(2500.0, rel=1e-6)
    again = apply_design(read_bdf(tmp_path / "chain.bdf"), load_design(design))
    assert again.elements[2].k == pytest.approx(back.elements[2].k, rel=1e-12)
    doc = json.loads((tmp_path / "chain_update.json").read_text())
    assert doc["converged"] and doc["sensitivity"]["variables"] == ["k1", "k2"]
    # a second run refuses to overwrite, before computing anything
    assert update_command(study) == 2
    assert "exists" in capsys.readouterr().err
    assert update_command(study, as_json=True, force=True) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["after"]["targets"][0]["error"] == pytest.approx(0.0, abs=1e-8)
    assert len(doc["saved"]) == 3


def test_failed_update_saves_nothing(tmp_path, capsys):
    study = write_study(tmp_path, maxiter=1)
    assert update_command(study) == 1
    err = capsys.readouterr().err
    assert "did not converge" in err and "nothing was saved" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chain.bdf", "gvt.csv", "study.yaml"]


@pytest.mark.parametrize("variables, extra, match", [
    ("\n  - {name: t, lower: 1, upper: 2, targets: [{card: PSHELL, id: 99, field: T}]}", "",
     "PSHELL 99"),
    ("\n  - {name: k1, lower: 1500, upper: 3000, targets: [{card: PELAS, id: 1, field: K}]}",
     "", "'k1'.*outside its bounds"),
    ("\n  - {name: k1, upper: 3000, targets: [{card: PELAS, id: 1, field: K}]}", "",
     r"variables\[0\].lower.*required"),
    (None, "colour: blue", "colour"),
    (None, "laws: [{volume: 1}]", "density law"),
])
def test_bad_studies_exit_2_naming_the_field(tmp_path, capsys, variables, extra, match):
    study = write_study(tmp_path, extra=extra, variables=variables)
    assert update_command(study) == 2
    import re
    assert re.search(match, capsys.readouterr().err)


def test_gvt_file_errors(tmp_path):
    study = write_study(tmp_path)
    text = study.read_text().replace("gvt_mode: 1", "gvt_mode: 4")
    study.write_text(text)
    with pytest.raises(ModelError, match="no mode 4"):
        load_study(study)
    (tmp_path / "gvt.csv").write_text("mode,undamped_freq_hz\n4,nan\n")
    with pytest.raises(ModelError, match="NaN"):
        load_study(study)
    with pytest.raises(ModelError, match="not found"):
        load_study(tmp_path / "missing.yaml")


def test_builtin_model_reference_needs_the_callers_builder():
    from flutterlab.examples.xdia import model_from_ref
    from flutterlab.update.study import is_builtin_ref, load_model

    assert is_builtin_ref("xdia:backward") and not is_builtin_ref("C:/decks/wing.bdf")
    with pytest.raises(ModelError, match="built-in model.*builtin="):
        load_model("xdia:backward")
    assert load_model("XDIA:Backward", builtin=model_from_ref).grids
    with pytest.raises(ModelError, match="unknown built-in model 'goland:wing'"):
        load_model("goland:wing", builtin=model_from_ref)
    with pytest.raises(ModelError, match="config must be one of"):
        load_model("xdia:sideways", builtin=model_from_ref)
    # the shell level (omega spar in CQUAD4): "xdia:<config>:shell"
    shell = load_model("xdia:forward:Shell", builtin=model_from_ref)
    assert any(type(e).__name__ == "Cshell" for e in shell.elements.values())
    with pytest.raises(ModelError, match="unknown built-in model 'xdia:backward:plate'"):
        load_model("xdia:backward:plate", builtin=model_from_ref)
