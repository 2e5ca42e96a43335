"""Markdown rendering of the report tables."""

import numpy as np
import pandas as pd

from fracmesh import tables


def test_markdown_cells():
    df = pd.DataFrame({"agent": ["a", "b"], "complete": [True, False], "n_states": [12.0, 7.0],
                       "mfpt": [133.14, np.nan], "flag": [np.bool_(True), None]})
    md = tables._markdown(df, "T", "note")
    lines = md.splitlines()
    assert lines[2] == "| agent | complete | n_states | mfpt | flag |"
    assert lines[4:6] == ["| a | yes | 12 | 133.1 | yes |", "| b | no | 7 | n/a | n/a |"]
    lam = tables._markdown(pd.DataFrame({"lambda2": [0.99961, 0.5]}), "L")
    assert lam.splitlines()[4:6] == ["| 0.9996 |", "| 0.5000 |"]
    assert md.startswith("# T\n") and md.rstrip().endswith("note")
