"""Issue 10 items 3, 4 (output paths) and 12 (permissions): every output is checked before any
work, refusals are one line with exit 2, and result files get the user's umask.

"Before any work" is shown by a deck that does not exist: the output refusal comes first.
"""

from __future__ import annotations

import json
import os
import stat

import pytest

from flutterlab.io.results import atomic_write, check_output_path

from ..update.test_study import write_study
from .conftest import invoke, one_line_error

MISSING = "no_such_deck.bdf"

#: every command with a result file: (arguments before --out, file name)
OUT_COMMANDS = [(["modes", MISSING], "m.h5"), (["flutter", MISSING], "f.json"),
                (["aero", MISSING], "q.h5"), (["rom", MISSING, "--speeds", "40"], "r.h5"),
                (["rom", "xdia", "--speeds", "40"], "r.json")]
#: every command with a plot folder
PLOT_COMMANDS = [["flutter", MISSING], ["aero", MISSING], ["xdia"]]


@pytest.mark.parametrize("args, name", OUT_COMMANDS)
def test_existing_out_is_refused_before_any_work(tmp_path, args, name):
    out = tmp_path / name
    out.write_text("old")
    one_line_error(invoke(*args, "--out", out), "exists; use --force to overwrite it")
    assert out.read_text() == "old"


@pytest.mark.parametrize("args, name", OUT_COMMANDS)
def test_out_in_a_missing_folder_or_under_a_file(tmp_path, args, name):
    one_line_error(invoke(*args, "--out", tmp_path / "nope" / name), "does not exist")
    (tmp_path / "file").write_text("")
    one_line_error(invoke(*args, "--out", tmp_path / "file" / name), "is not a directory")


@pytest.mark.parametrize("args, name", OUT_COMMANDS)
def test_out_that_is_a_folder_even_with_force(tmp_path, args, name):
    one_line_error(invoke(*args, "--out", tmp_path, "--force"), "is a directory")


def test_out_in_a_read_only_folder(tmp_path, monkeypatch):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    if os.geteuid() == 0:  # root writes anywhere: take the answer a non-root user gets
        real = os.access
        monkeypatch.setattr(os, "access", lambda p, mode, **kw: False if mode & os.W_OK
                            and os.path.samefile(p, ro) else real(p, mode, **kw))
    try:
        one_line_error(invoke("modes", MISSING, "--out", ro / "m.h5"), "no write permission")
        one_line_error(invoke("flutter", MISSING, "--plot", ro / "plots"),
                        "no write permission")
    finally:
        ro.chmod(0o755)


def _plot_files(tmp_path):
    """Every command with a plot folder and a file it writes there."""
    ctl = tmp_path / "c.h5"
    ctl.write_text("not read: the plot folder is refused first")
    return [(["flutter", MISSING], "vg_sc1_2modes_loop1.png"),
            (["flutter", MISSING], "kg_sc2_5modes_loop1.png"),
            (["aero", MISSING], "aero_mesh.png"),
            (["xdia"], "xdia_backward_mode5.png"),
            (["xdia", "--config", "forward"], "xdia_forward_automac_sensors.png"),
            (["sim", "run", "xdia", "--speed", "40", "--out", tmp_path / "r.nc"], "psd.png"),
            (["control", "analyze", "xdia", "--controller", ctl, "--speeds", "40,42"],
             "margins.png")]


def test_existing_plot_files_are_refused_before_any_work(tmp_path):
    # nothing the user owns is overwritten without --force: a plot folder holding a file the
    # command writes (for flutter: any V-g / k-g file, their names follow the deck) is refused
    for args, name in _plot_files(tmp_path):
        d = tmp_path / "plots"
        d.mkdir(exist_ok=True)
        (d / name).write_text("old")
        one_line_error(invoke(*args, "--plot", d), "exists; use --force to overwrite it")
        assert (d / name).read_text() == "old"
        (d / name).unlink()


def test_check_plot_files_patterns_and_force(tmp_path):
    from flutterlab.io.results import OutputExistsError, check_plot_files

    assert check_plot_files(tmp_path / "new", ("vg_*.png",)) == tmp_path / "new"
    (tmp_path / "notes.png").write_text("mine")
    (tmp_path / "vg_sub").mkdir()            # a folder is not a plot file
    assert check_plot_files(tmp_path, ("vg_*.png", "aero_mesh.png")) == tmp_path
    (tmp_path / "vg_sc2_loop1.png").write_text("old")
    (tmp_path / "vg_sc1_loop1.png").write_text("old")
    with pytest.raises(OutputExistsError) as info:
        check_plot_files(tmp_path, ("aero_mesh.png", "vg_*.png"))
    assert info.value.path == tmp_path / "vg_sc1_loop1.png"     # the first, sorted
    assert check_plot_files(tmp_path, ("vg_*.png",), force=True) == tmp_path


@pytest.mark.parametrize("args", PLOT_COMMANDS)
def test_plot_at_an_existing_file(tmp_path, args):
    f = tmp_path / "plots"
    f.write_text("")
    one_line_error(invoke(*args, "--plot", f), "is a file, not a directory")
    one_line_error(invoke(*args, "--plot", f / "sub"), "is not a directory")


def test_update_outputs_are_checked_before_the_run(tmp_path):
    study = write_study(tmp_path)
    text = study.read_text().replace("results: chain_update.json",
                                     "results: missing/chain_update.json")
    study.write_text(text)
    one_line_error(invoke("update", study), "does not exist")


def test_check_output_path_kinds(tmp_path):
    assert check_output_path(tmp_path / "new" / "deeper", kind="dir") == tmp_path / "new" / "deeper"
    with pytest.raises(ValueError, match="kind"):
        check_output_path(tmp_path / "x", kind="folder")


@pytest.mark.parametrize("mask", [0o022, 0o027, 0o077])
def test_result_files_follow_the_umask(chain, wing, tmp_path, mask):
    old = os.umask(mask)
    try:
        assert invoke("modes", chain, "--out", tmp_path / "m.h5").exit_code == 0
        assert invoke("flutter", wing, "--out", tmp_path / "f.json").exit_code == 0
    finally:
        os.umask(old)
    for name in ("m.h5", "f.json"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o666 & ~mask, name


def test_overwrite_keeps_the_files_permissions(tmp_path):
    p = tmp_path / "doc.json"
    p.write_text("{}")
    p.chmod(0o640)
    atomic_write(p, lambda tmp: open(tmp, "w").write(json.dumps([1])), force=True)
    assert stat.S_IMODE(p.stat().st_mode) == 0o640 and json.loads(p.read_text()) == [1]
