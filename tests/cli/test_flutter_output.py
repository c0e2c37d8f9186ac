"""Issue 10 items 5, 6 and 10's "print what was written": the text output carries every message
of the JSON, explains its columns, warns about branches unstable from the first velocity; text
and JSON list the same modes; the README's retained-mode example runs."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from flutterlab.flutter.crossings import unstable_at_start
from flutterlab.flutter.results import FlutterResult

from .conftest import invoke


def _flutter(*args):
    text = invoke("flutter", *args)
    doc = invoke("flutter", *args, "--json")
    assert text.exit_code == 0 and doc.exit_code == 0, text.output + doc.output
    return text.stdout, json.loads(doc.stdout)


def test_text_prints_every_message_the_json_carries(wing):
    text, doc = _flutter(wing)
    sub = doc["subcases"][0]
    msgs = doc["messages"] + sub["messages"]
    # the wing's roots: one not converged, Qhh extrapolated, mode tracking ambiguous
    assert any("did not converge" in m for m in msgs)
    assert any("extrapolated above the largest tabulated k" in m for m in msgs)
    for m in msgs:
        assert m in text, m


def test_crossing_table_explains_its_columns(wing):
    text, _ = _flutter(wing)
    head = next(ln for ln in text.splitlines() if ln.startswith("LOOP MODE"))
    assert "DENS. RATIO" in head and "DENSITY" not in head.replace("DENS. RATIO", "")
    assert "(none in the analysed range)" in text     # the wing has no crossing in 5-15
    text, _ = _flutter(wing, "--g-required", "0.02")  # the pitch branch crosses g = 0.02
    assert "OK: yes = both roots bracketing the crossing converged" in text
    assert "DENS. RATIO: density / AERO RHOREF" in text


def test_branch_unstable_from_the_first_velocity_is_reported(wing):
    text, doc = _flutter(wing)
    sub = doc["subcases"][0]
    # the pitch branch (mode 2) has g = +0.025 at the first FLFACT velocity (5)
    g_first = [p["damping"] for p in sub["points"] if p["mode"] == 2 and p["point"] == 1][0]
    assert g_first > 0 and not sub["crossings"]
    (u,) = sub["unstable_at_start"]
    assert (u["mode"], u["loop"], u["point"], u["velocity"]) == (2, 0, 1, 5.0)
    assert u["damping"] == pytest.approx(g_first)
    warning = [m for m in sub["messages"] if m.startswith("WARNING: loop 1 mode 2 is unstable")]
    assert len(warning) == 1 and "at V = 5 " in warning[0] and warning[0] in text


def _result(velocity, damping, loop=None, real=None):
    velocity, damping = np.atleast_2d(velocity).T, np.atleast_2d(damping).T
    n, m = damping.shape
    loop = np.zeros(n, int) if loop is None else np.asarray(loop)
    z = np.zeros((n, m))
    return FlutterResult("PK", 1.0, 1.0, loop, [(1.0, 0.0)] * (loop.max() + 1), np.ones(n),
                         np.zeros(n), velocity * np.ones((1, m)), z, damping, z + 1.0,
                         z.astype(complex), None, np.ones((n, m), bool), np.ones((n, m), int),
                         z, np.zeros((n, m), bool) if real is None else real,
                         np.zeros(n, bool), np.zeros((n, m), bool))


def test_unstable_at_start_takes_each_loops_lowest_velocity():
    # loop 0 runs 30 -> 10 (its lowest velocity is its last point), loop 1 starts stable
    res = _result([30, 20, 10, 10, 20, 30], [[-0.1, 0.0, 0.02, -0.01, 0.01, 0.03]],
                  loop=[0, 0, 0, 1, 1, 1])
    (u,) = unstable_at_start(res)
    assert (u.loop, u.point, u.velocity, u.damping) == (0, 2, 10.0, 0.02)
    assert unstable_at_start(res, g_required=0.05) == []
    # rigid-body round-off (|g| ~ 1e-9) is not an instability; NaN roots are skipped
    assert unstable_at_start(_result([10, 20], [[1e-9, 5e-10]])) == []
    assert unstable_at_start(_result([np.nan, 20], [[0.5, 0.01]]))[0].velocity == 20.0


def test_flutter_and_aero_print_what_they_wrote(wing, tmp_path):
    res = invoke("flutter", wing, "--plot", tmp_path / "p", "--out", tmp_path / "f.json")
    assert res.exit_code == 0, res.output
    plot = tmp_path / "p" / "vg_sc1_2modes_loop1.png"
    assert f"plot written: {plot}" in res.stdout and plot.is_file()
    assert f"results saved to {tmp_path / 'f.json'}" in res.stdout
    assert json.loads((tmp_path / "f.json").read_text())["plots"] == [str(plot)]
    res = invoke("aero", wing, "--plot", tmp_path / "a", "--out", tmp_path / "q.h5")
    assert res.exit_code == 0, res.output
    assert f"plot written: {tmp_path / 'a' / 'aero_mesh.png'}" in res.stdout
    assert f"saved to {tmp_path / 'q.h5'}" in res.stdout
    # a second run into the same folder needs --force, which overwrites the plot (atomically:
    # no temporary file is left) and keeps the user's other files
    (tmp_path / "p" / "mine.txt").write_text("mine")
    again = ("flutter", wing, "--plot", tmp_path / "p")
    assert invoke(*again).exit_code == 2
    old = plot.stat().st_mtime_ns
    res = invoke(*again, "--force")
    assert res.exit_code == 0, res.output
    assert plot.stat().st_mtime_ns >= old and plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in (tmp_path / "p").iterdir()) == ["mine.txt", plot.name]


def _table_rows(text: str) -> list[int]:
    start = text.index("R E A L   E I G E N V A L U E S")
    rows = []
    for ln in text[start:].splitlines()[3:]:
        if not re.match(r"^\s+\d+\s+\d+\s+[-+.\dE]+", ln):
            break
        rows.append(int(ln.split()[0]))
    return rows


def test_modes_text_and_json_list_the_same_modes(chain):
    # EIGRL ND = 1 on a 2-DOF a-set: the dense solve finds both roots and keeps one
    deck = chain.read_text().replace("EIGRL,1,,,2", "EIGRL,1,,,1")
    chain.write_text(deck)
    text = invoke("modes", chain)
    doc = json.loads(invoke("modes", chain, "--json").stdout)
    assert [m["mode"] for m in doc["modes"]] == _table_rows(text.stdout) == [1]
    note = "1 further eigenvalue(s) of the dense solve not kept"
    assert note in text.stdout and any(note in n for n in doc["solver"]["notes"])


def test_modes_of_bah_plane_text_and_json_agree(nastran):
    deck = nastran / "bah_plane" / "bah_plane.bdf"
    doc = json.loads(invoke("modes", deck, "--json").stdout)
    assert len(doc["modes"]) == 8
    assert _table_rows(invoke("modes", deck).stdout) == list(range(1, 9))


def test_readme_retained_mode_example(nastran):
    # README: flutterlab flutter DECK.bdf --g-required 0.03 --modes 5,10,20 --json
    res = invoke("flutter", nastran / "pt145" / "pt145.bdf", "--g-required", "0.03",
                 "--modes", "5,10,20", "--json")
    assert res.exit_code == 0, res.output
    study = json.loads(res.stdout)["study"]
    assert [s["nmodes"] for s in study] == [5, 10, 20]
    assert all("crossings_required" in sc for s in study for sc in s["subcases"])
    # a count above pt145's 30-DOF a-set: refused, naming the a-set size
    res = invoke("flutter", nastran / "pt145" / "pt145.bdf", "--modes", "10,20,40")
    assert res.exit_code == 2 and "a-set" in res.output and "at most 30 modes" in res.output
