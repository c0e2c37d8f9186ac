"""The updated X-DIA models shipped with the package: two update studies, two designs.

``"flutter"`` (issue 5; ``--updated`` alone, :data:`DEFAULT_DESIGN`)
    ``xdia_update_study.yaml`` -> ``xdia_updated_design.yaml``: the first bending, both
    torsions (7.65 Hz, the thesis' average, sec. 4.3.3) *and the wind-tunnel flutter speed
    41.5 m/s* (sec. 3.1.2) in the objective.  Its frequencies and its backward flutter speed
    were targets: they are *calibrated*, not predictions.
``"frequency"`` (issue 17)
    ``xdia_update_frequency.yaml`` -> ``xdia_updated_frequency_design.yaml``: the GVT
    frequencies of table 3.4 (modes 1-3) only, no flutter term, as the document's first
    updating run (sec. 4.3.3).  Its frequencies are calibrated; its flutter speed and frequency
    are *predictions*.

``xdia_updated_params.yaml`` (:class:`~flutterlab.examples.xdia.XdiaParams` values), when
shipped, replaces the flutter-targeted design.  A design is a file saved by ``flutterlab
update``; the element ids are the same in both pod configurations, so one design serves both.
The designs above are of the stick model (``wing_fidelity="stick"``).  The shell level
(``wing_fidelity="shell"``) has one, :data:`SHELL_DESIGNS`:

``"frequency"`` (issue 17; ``--wing shell --updated`` alone)
    ``xdia_shell_update_frequency.yaml`` -> ``xdia_shell_updated_frequency_design.yaml``: the
    document's first updating run as it made it (sec. 4.3.3, table 4.8: the omega spar's three
    wall thicknesses, a mass-preserving density law, the GVT frequencies), the model its
    control design and tunnel simulation used (sec. 4.4).  Frequencies calibrated, flutter
    predicted.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from flutterlab.errors import ModelError
from flutterlab.examples.xdia.builder import XdiaParams, build_xdia
from flutterlab.model import Model

__all__ = ["build_updated", "update_info", "design_name", "UpdateInfo", "DESIGNS", "DEFAULT_DESIGN",
           "SHELL_DESIGNS", "UPDATED_PARAMS", "UPDATED_DESIGN", "FREQUENCY_DESIGN",
           "FREQUENCY_STUDY", "FLUTTER_STUDY", "SHELL_FREQUENCY_STUDY", "SHELL_FREQUENCY_DESIGN"]

UPDATED_PARAMS = "xdia_updated_params.yaml"
UPDATED_DESIGN = "xdia_updated_design.yaml"
FLUTTER_STUDY = "xdia_update_study.yaml"
FREQUENCY_DESIGN = "xdia_updated_frequency_design.yaml"
FREQUENCY_STUDY = "xdia_update_frequency.yaml"
SHELL_FREQUENCY_STUDY = "xdia_shell_update_frequency.yaml"
SHELL_FREQUENCY_DESIGN = "xdia_shell_updated_frequency_design.yaml"

#: design name -> (study file, design file)
DESIGNS = {"flutter": (FLUTTER_STUDY, UPDATED_DESIGN),
           "frequency": (FREQUENCY_STUDY, FREQUENCY_DESIGN)}
#: what ``--updated`` alone (``updated=True``) means
DEFAULT_DESIGN = "flutter"
#: the shell level's designs (``wing_fidelity="shell"``); ``--updated`` alone: its only one
SHELL_DESIGNS = {"frequency": (SHELL_FREQUENCY_STUDY, SHELL_FREQUENCY_DESIGN)}
_BY_WING = {"stick": (DESIGNS, DEFAULT_DESIGN), "shell": (SHELL_DESIGNS, "frequency")}


@dataclass(frozen=True)
class UpdateInfo:
    """What an updated design was fitted to.

    ``objective``: one entry per term of the study's objective, ``{"name", "kind":
    "frequency" | "flutter_speed", "target", "units", "mode"}`` (``mode``: the start model's
    mode paired with a frequency target, 1-based); ``flutter_is_target``: the flutter speed is
    a term of the objective (calibrated) rather than a prediction.
    """

    design: str
    study: str
    design_file: str
    objective: tuple[dict, ...]
    flutter_is_target: bool
    variables: dict

    def to_dict(self) -> dict:
        return {"design": self.design, "study": self.study, "design_file": self.design_file,
                "objective": [dict(t) for t in self.objective],
                "flutter_is_target": self.flutter_is_target, "variables": dict(self.variables)}


def _data_dir() -> Path:
    from importlib import resources
    return Path(str(resources.files("flutterlab.examples.xdia").joinpath("data")))


def _wing_designs(wing: str) -> tuple[dict, str]:
    w = str(wing).strip().lower()
    if w not in _BY_WING:
        raise ModelError(f"the wing fidelity must be one of {', '.join(_BY_WING)}, got "
                         f"{wing!r}", field="--wing")
    return _BY_WING[w]


def design_name(updated: bool | str | None, wing: str = "stick") -> str | None:
    """``None`` / ``False``: the nominal model; ``True``: the default design of the ``wing``
    level (:data:`DEFAULT_DESIGN` for the stick, ``"frequency"`` for the shell); a name of
    :data:`DESIGNS` / :data:`SHELL_DESIGNS` (any letter case).  Raises :class:`ModelError` for
    another value or a design the wing level does not have."""
    designs, default = _wing_designs(wing)
    if updated is None or updated is False:
        return None
    if updated is True:
        return default
    name = str(updated).strip().lower()
    if name not in DESIGNS:
        raise ModelError(f"the updated design must be one of {', '.join(DESIGNS)}, got "
                         f"{updated!r}", field="--updated")
    if name not in designs:
        raise ModelError(f"the {wing} level has no {name!r} design (it has: "
                         f"{', '.join(designs)}); the flutter-targeted update is of the stick "
                         "model", field="--updated")
    return name


def _files(design: str, wing: str = "stick") -> tuple[Path, Path]:
    d = _data_dir()
    study, dfile = _wing_designs(wing)[0][design]
    return d / study, d / dfile


def build_updated(config: str = "backward", design: bool | str = DEFAULT_DESIGN,
                  params: XdiaParams | None = None) -> Model:
    """An updated X-DIA model shipped with the package (see the module docstring).

    Parameters
    ----------
    config : {"backward", "forward"}
        Pod sliding-mass position.
    design : {"flutter", "frequency"}
        Which update study's design (``True``: the wing level's default, :func:`design_name`).
    params : XdiaParams, optional
        The nominal parameters the design is applied to (default: :class:`XdiaParams`); the
        design's variables override theirs.  Their ``wing_fidelity`` picks the stick's designs
        or the shell's; the other switches the update did not touch, e.g. ``pod_aero``, are
        kept.

    Raises
    ------
    ModelError
        An unknown design, no such design shipped (yet), or it does not fit the model.
    """
    base = XdiaParams() if params is None else params
    wing = base.wing_fidelity
    name = design_name(design, wing) or design_name(True, wing)
    d = _data_dir()
    params_file = d / UPDATED_PARAMS
    study, dfile = _files(name, wing)
    if wing == "stick" and name == "flutter" and params_file.is_file():
        return build_xdia(config, XdiaParams.from_yaml(params_file).replace(
            pod_aero=base.pod_aero))
    if dfile.is_file():
        from flutterlab.update.variables import apply_design, load_design

        model = build_xdia(config, base)
        model = apply_design(model, load_design(dfile))
        model.source += f" updated ({name}{', shell' if wing == 'shell' else ''})"
        return model
    raise ModelError(f"no updated X-DIA model ({name}, {wing} level) is shipped in {d} ("
                     + (f"{UPDATED_PARAMS} or " if (wing, name) == ("stick", "flutter") else "")
                     + f"{dfile.name}, produced by the update study {study.name}); run "
                     "without --updated for the nominal model", field="--updated")


def update_info(design: bool | str = DEFAULT_DESIGN, wing: str = "stick") -> UpdateInfo:
    """The objective of a shipped design's update study (:class:`UpdateInfo`): which numbers
    were targets (calibrated) and whether the flutter speed was one of them."""
    from flutterlab.update import load_design, load_study

    name = design_name(design, wing) or design_name(True, wing)
    spath, dpath = _files(name, wing)
    study = load_study(spath)
    terms = [{"name": t.name, "kind": "frequency", "target": float(t.frequency_hz),
              "units": "Hz", "mode": t.mode} for t in study.targets]
    if study.flutter is not None:
        terms.append({"name": "flutter_speed", "kind": "flutter_speed",
                      "target": float(study.flutter.velocity), "units": "m/s", "mode": None})
    values = dict(load_design(dpath).variables) if dpath.is_file() else {}
    return UpdateInfo(name, spath.name, dpath.name, tuple(terms), study.flutter is not None,
                      {k: float(v) for k, v in values.items()})
