"""The paper's high-resolution figures in numbers: a table of its own (``fracmesh table --which high_res``).

Spec: the transition-matrix and mass figures' mesh, ``{mesh, analysis, label}``, and the failure-state PCA's,
``pca: {mesh, label}`` (optional: the same mesh). One row: each mesh's size, box and pushes, its share of failing
transitions, the states carrying 90 % of the transition mass, the variance on the top 3 principal components,
and the states carrying 99 % of the failures with their spread; the paper's values beside ours. Computed from
the meshes, which are never published: a redraw of a published run keeps its published table.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from fracmesh import atomic
from fracmesh.mesh import Mesh

PAPER_MASS = 20.0  # % of the states that carry ~90 % of the transitions (the paper's mass figure)
PAPER_PCA = 97.0   # % of the variance on the top 3 principal components (the paper: "more than 97 %")
TITLE = "# The high-resolution mesh in numbers"


def numbers(spec: dict) -> dict:
    """The row: ``n_states``, ``box``, ``pushes``, ``complete``, ``failure_pct``, ``mass90_pct`` of the
    high-resolution mesh; ``pca_states``, ``pca_box``, ``pca_var_pct``, ``failure_states``, ``failure_states_pct``
    and ``failure_spread_pct`` (their RMS radius on the top 3 components over the whole mesh's) of the PCA's.
    Empty where the agent does not hop."""
    from fracmesh.figures import failure_states, principal_components

    r = atomic.read_json(spec["analysis"])
    if r.get("status") != "ok" or not r.get("n_states"):
        return {}
    row = {"n_states": r["n_states"], "box": r["box_size"], "pushes": r["n_disturbances"], "complete": r["complete"],
           "failure_pct": 100 * r["failure_fraction"] if r.get("failure_fraction") is not None else None,
           "mass90_pct": 100 * r["states_for_90pct_mass"] if r.get("states_for_90pct_mass") is not None else None}
    pca = spec.get("pca") or spec
    m = Mesh.load(pca["mesh"])
    row.update(pca_states=m.n_states, pca_box=m.box_size)
    if m.n_states >= 3:
        pc, var, _ = principal_components(m)
        red = failure_states(m, pca["start"])
        row.update(pca_var_pct=100 * var, failure_states=int(red.sum()), failure_states_pct=100 * red.mean())
        if red.any():
            row["failure_spread_pct"] = 100 * float(np.sqrt(((pc[red] - pc[red].mean(axis=0)) ** 2).sum(axis=1).mean())
                                                    / np.sqrt(((pc - pc.mean(axis=0)) ** 2).sum(axis=1).mean()))
    return row


def text(spec: dict, row: dict) -> str:
    """The row in sentences, each naming the mesh it is of."""
    if not row:
        return "The high-resolution agent does not hop: no mesh."
    label = spec.get("label", "the high-resolution mesh")
    lines = [f"- transition matrix and mass figures: {label}, {row['n_states']} states at box {row['box']:g}, "
             f"{row['pushes']} pushes, " + ("complete" if row["complete"] else "**incomplete** (stopped by a limit)")
             + (f", failing transitions {row['failure_pct']:.2f} %" if row["failure_pct"] is not None else "")]
    if row["mass90_pct"] is not None:
        lines.append(f"- mass concentration: {row['mass90_pct']:.1f} % of the states carry 90 % of "
                     f"the transition mass (the paper: {PAPER_MASS:g} %)")
    if "pca_var_pct" in row:
        out = (f"- PCA figure: {(spec.get('pca') or {}).get('label', label)}, {row['pca_states']} states at box "
               f"{row['pca_box']:g}; the top 3 principal components carry {row['pca_var_pct']:.1f} % of the variance "
               f"(the paper: more than {PAPER_PCA:g} %)")
        if row["failure_states"]:
            out += (f"; {row['failure_states']} states ({row['failure_states_pct']:.0f} %) carry 99 % of the failures, "
                    f"spread over {row['failure_spread_pct']:.0f} % of the whole mesh's RMS radius on those components "
                    "(the paper: \"all the trouble states are clustered in one spot\")")
        else:
            out += "; it has no failing transition"
        lines.append(out)
    return "\n".join(lines)


def table(spec: dict) -> tuple[pd.DataFrame, str]:
    row = numbers(spec)
    return pd.DataFrame([row]), f"{TITLE}\n\n{text(spec, row)}\n"
