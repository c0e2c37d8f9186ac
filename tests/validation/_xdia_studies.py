"""What the X-DIA's frequency-only update studies (stick and shell) have in common."""

from __future__ import annotations

from flutterlab.examples.xdia import data_path
from flutterlab.update import load_design, load_study


def frequency_only_study(study_file: str, design_file: str):
    """Load ``study_file`` and its shipped ``design_file`` and check what both frequency-only
    studies share: no flutter term, the design converged and saved where the study says, the
    targets on model modes 5-7, every variable within its bounds.  Returns ``(study, values)``
    (the design's variable values by name)."""
    study = load_study(data_path(study_file))
    design = load_design(data_path(design_file))
    assert study.flutter is None and design.converged
    assert study.output.design == data_path(design_file)
    assert [t.mode for t in study.targets] == [5, 6, 7]
    values = dict(design.variables)
    for v in study.variables:
        assert v.lower <= values[v.name] <= v.upper, v.name
    return study, values
