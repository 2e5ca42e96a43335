"""The results page (results/RESULTS.md): every table and figure of a run, the paper's values beside ours.

It stitches the Markdown tables the table rule wrote, the figures (linked relative to
the page, so the page reads the same in results/ and in a published copy such as
reference/), the high-resolution mesh's mass and PCA numbers, and hand-written notes
(``report/*.md``: the measured differences from the paper's setting).
"""

from __future__ import annotations

import os

from fracmesh import atomic, findings
from fracmesh.mesh import Mesh

SECTIONS = [  # (table or figure name, heading), in the paper's order, then fracmesh's own
    ("mesh_sizes", "Table I: mesh sizes across seeds and regimes"),
    ("mesh_sizes_pooled", "Table I in one scale: every agent boxed in the pooled statistics"),
    ("mesh_dims", "Table II: mesh dimensions of the best noise agents and of every seed"),
    ("high_res", "The high-resolution mesh: transition matrix, mass concentration, failure states"),
    ("mfpt_validation", "MFPT: mesh estimates, their intervals and verdicts, against Monte Carlo"),
    ("mfpt_decomposition", "MFPT: where the paper estimator's error comes from"),
    ("convergence", "MFPT convergence: estimate ÷ Monte Carlo against box size, push count and estimator"),
    ("robustness", "Robustness: apexes to failure against push strength"),
    ("baselines", "Every agent through the same analysis"),
    ("learning_curves", "Learning curves"),
    ("cost", "Cost"),
]
FIGURES_OF = {"mesh_sizes": ["table_one"], "mesh_sizes_pooled": [], "mesh_dims": ["mesh_sizes"], "high_res": ["transition_matrix", "mass", "pca"],
              "mfpt_validation": ["mfpt"], "mfpt_decomposition": [], "convergence": ["convergence"],
              "robustness": ["robustness"], "baselines": [],
              "learning_curves": ["learning_curves"], "cost": []}


CAPTIONS = {  # what each figure shows, under it on the page
    "table_one": "Table I as points: each seed's mesh size against box size, one panel per regime (log axes); ▲ with "
                 "an arrow: a mesh stopped by the size cap, a lower bound; solid line: our geometric mean over seeds; "
                 "dashed: the paper's mean.",
    "mesh_sizes": "Mesh size against box size for the agents of Table II (log–log); the slope is the reachable "
                  "mesh dimension.",
    "mass": "Mass concentration: the fraction of the transition mass (column sums of the transient block) carried by "
            "the heaviest fraction of the states.",
    "pca": "The states of a mesh that has failures (config `pca`; the high-resolution mesh by default) on their top "
           "three principal components (normalised units, each axis with its share of the variance), coloured by their "
           "share of the failure flux of the chain started at the seeds (log scale; grey: no failing push); ringed in "
           "red: the fewest states that carry 99 % of the failures.",
    "transition_matrix": "The high-resolution mesh's transition matrix: a dot where state i (row) reaches state j "
                         "(column) under some push, states in discovery order; column 0, marked, is the absorbing "
                         "failure state.",
    "mfpt": "Mesh MFPT ÷ Monte Carlo mean against box size, per case and estimator: exact MFPT at the seed boxes "
            "with its 95 % posterior interval (filled), 1/(1 − λ₂) (hollow); ∞ arrows: meshes that never fail; the "
            "band is ±15 %. A case in which nothing falls is named in a sentence, not drawn.",
    "convergence": "The convergence cases: mesh MFPT ÷ Monte Carlo against box size, for the paper's estimator (also "
                   "with 25 pushes at the coarsest box) and the sampled cell map; as in the MFPT figure.",
    "robustness": "Apexes to failure against push strength, one panel per agent: Monte Carlo mean ±2 SE (squares; "
                  "hollow triangles: censored, a lower bound), the mesh's exact MFPT with its 95 % interval (circles), "
                  "∞: the mesh never fails.",
    "learning_curves": "Evaluation return per epoch (thin: each seed; thick: the mean; band: min–max over seeds), and "
                       "D_m of the full-length rollouts of the runs that log it: the fractal runs (their reward divides by it) and the "
                       "equal-training *_long controls (plain reward, D_m only measured).",
}


def _demote(md: str) -> str:
    """A table file under a section of the page: its title dropped, its other headings one level down."""
    lines = md.strip().splitlines()
    if lines and lines[0].startswith("# "):
        lines = lines[1:]
    return "\n".join("#" + line if line.startswith("#") else line for line in lines).strip()


def high_res_numbers(mesh_path: str, analysis_path: str) -> str:
    """The paper's high-resolution figures in numbers: states, % of states with 90% of the mass, PCA variance."""
    from fracmesh.figures import principal_components

    r = atomic.read_json(analysis_path)
    if r.get("status") != "ok" or not r.get("n_states"):
        return "The high-resolution agent does not hop: no mesh."
    lines = [f"- mesh: {r['n_states']} states at box {r['box_size']:g}, {r['n_disturbances']} pushes, "
             + ("complete" if r["complete"] else "**incomplete** (stopped by a limit)")]
    if r.get("states_for_90pct_mass") is not None:
        lines.append(f"- mass concentration: {100 * r['states_for_90pct_mass']:.1f} % of the states carry 90 % of "
                     "the transition mass (the paper's figure: a small fraction of states holds most of it)")
    m = Mesh.load(mesh_path)
    if m.n_states >= 3:
        _, var, _ = principal_components(m)
        lines.append(f"- PCA: the top 3 principal components carry {100 * var:.1f} % of the variance of the "
                     "normalised mesh states")
    if r.get("failure_fraction") is not None:
        lines.append(f"- failing transitions: {100 * r['failure_fraction']:.2f} %")
    return "\n".join(lines)


def summary_of_findings(spec: dict) -> str:
    """Every table's generated findings (``fracmesh.findings``), under its section's name: the page's
    comparative claims, each computed from its table by code."""
    parts = []
    for name, heading in SECTIONS:
        if name in spec["tables"]:
            for text in findings.collect(open(spec["tables"][name]).read()):
                parts.append(f"**{heading}.**\n\n{text}")
    if not parts:
        return ""
    return ("Each paragraph below is generated from the table it names (the sections that follow), not written "
            "by hand.\n\n" + "\n\n".join(parts))


def render(spec: dict, page_dir: str) -> str:
    """The page's Markdown. ``spec``: title, config, agents (text), tables {name: md}, figures {name: png},
    high_res {mesh, analysis}, intro and notes (Markdown files, optional)."""
    out = [f"# {spec.get('title', 'fracmesh results')}", ""]
    if spec.get("intro") and os.path.exists(spec["intro"]):
        out += [open(spec["intro"]).read().strip(), ""]
    out += [f"Config: `{spec['config']}`. Agents: {spec['agents']}.", ""]
    summary = summary_of_findings(spec)
    if summary:
        out += ["## Findings", "", summary, ""]
    for name, heading in SECTIONS:
        body = []
        if name == "high_res" and spec.get("high_res"):
            body.append(high_res_numbers(spec["high_res"]["mesh"], spec["high_res"]["analysis"]))
        elif name in spec["tables"]:
            body.append(_demote(open(spec["tables"][name]).read()))
        elif name == "cost" and spec.get("cost"):
            body.append(_demote(open(spec["cost"]).read()))
        for fig in FIGURES_OF[name]:
            if fig in spec["figures"]:
                body.append(f"![{fig}]({os.path.relpath(spec['figures'][fig], page_dir)})")
                if fig in CAPTIONS:
                    body.append(f"*Figure ({fig}).* {CAPTIONS[fig]}")
        if body:
            out += [f"## {heading}", "", "\n\n".join(body), ""]
    if spec.get("notes") and os.path.exists(spec["notes"]):
        out += [open(spec["notes"]).read().strip(), ""]
    return "\n".join(out)


def main(spec: dict, out: str, front: str | None = None) -> None:
    """Write the page to ``out``; with ``front``, also the HTML report's front page (``front_page.rst``)."""
    page_dir = os.path.dirname(os.path.abspath(out)) or "."
    md = render(spec, page_dir)
    atomic.write_text(out, md)
    if front:
        from fracmesh import front_page

        atomic.write_text(front, front_page.rst(md, page_dir))
