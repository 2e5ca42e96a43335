"""The results page (results/RESULTS.md): every table and figure of a run, the paper's values beside ours.

It stitches the Markdown tables the table rule wrote, the figures (linked relative to
the page, so the page reads the same in results/ and in a published copy such as
reference/), the high-resolution mesh's mass and PCA numbers, and hand-written notes
(``report/*.md``: the measured differences from the paper's setting).
"""

from __future__ import annotations

import os

from fracmesh import atomic, findings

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
              "mfpt_validation": ["mfpt", "survival"], "mfpt_decomposition": [], "convergence": ["convergence", "convergence_survival"],
              "robustness": ["robustness", "fall_within"], "baselines": [],
              "learning_curves": ["learning_curves"], "cost": []}


CAPTIONS = {  # what each figure shows, under it on the page
    "table_one": "Table I as points: each seed's mesh size against box size, one panel per regime (log axes; seeds "
                 "spread slightly along x so equal sizes stay apart); ▲ with an arrow: a mesh stopped by the size cap, a "
                 "lower bound; solid line: our mean over seeds (large ▲: a mean that counts capped meshes, a lower "
                 "bound); dashed: the paper's mean (the same statistic); dotted: our geometric mean.",
    "mesh_sizes": "Mesh size against box size for the best agents of Table II (log–log, box in each agent's training σ "
                  "units, finer to the right, each box ticked); dashed: the least-squares line through an agent's "
                  "complete meshes of more than one state, whose slope is its reachable mesh dimension (Table II; ± its "
                  "least-squares standard error, which understates, as Table II's note says). Over a box range this "
                  "narrow a size can even fall as the box shrinks: the dimension is a slope through a few points, not a "
                  "limit.",
    "mass": "Mass concentration of the high-resolution mesh (named above): the fraction of the transition mass "
            "(column sums of the transient block) carried by the heaviest fraction of the states; ×: the paper's point.",
    "pca": "The states of the mesh named above (config `pca`: one that has failures) on their top "
           "three principal components (normalised units, each axis with its share of the variance), coloured by their "
           "share of the failure flux of the chain started at the seeds (log scale; grey: no failing push); ringed in "
           "red: the fewest states that carry 99 % of the failures. The flux is the mesh chain's: where that chain's "
           "MFPT is far from the rollouts' (the MFPT tables give this mesh's), it ranks where the mesh fails, not "
           "surely where the robot does. Not the paper's experiment: its PCA is of a fine mesh at its own pushes, where "
           "ours has no failing state; this one is a coarse mesh at ×30, so a likeness of the two pictures is not a "
           "test of the paper's claim.",
    "transition_matrix": "Transition matrices: a dot where state i (row) reaches state j (column) under some push, "
                         "states in discovery order; column 0 (shaded red, its non-zeros as larger red dots) is the absorbing failure "
                         "state. Left the high-resolution mesh's (empty column 0 where none of its states fails, as "
                         "the panel's footer then says), right the failure PCA's mesh, which has failures.",
    "mfpt": "Mesh MFPT ÷ Monte Carlo mean against box size, per case and estimator: exact MFPT at the seed boxes "
            "with its 95 % posterior interval (filled), 1/(1 − λ₂) (hollow); *paper, n draws* (where the run built "
            "mfpt.mesh_draws): the paper estimate over n draws of its push set, with the interval between draws; "
            "estimators side by side at a shared box, within its grey band; ∞ arrows: meshes that never fail (FALSE-SAFE in red in a panel whose rollouts fall); a ratio beyond the axis is an arrow up with its value; the band is ±15 % (none in a panel whose Monte Carlo is censored: there every ratio is an upper bound, down-pointing markers, and one beyond the axis an arrow down from the top with its ≤ value). A case in which nothing falls is named in a sentence, not drawn.",
    "survival": "The chance of a fall within k apexes against k (log), one panel per MFPT case: the share of Monte "
                "Carlo rollouts that fell within k with its exact 95 % interval (black squares, up to the rollouts' "
                "cap) and their simultaneous 95 % band (grey, ± the DKW half-width: the whole curve at once), each estimator's chain from the seed boxes at each box (one colour per estimator; the panel's coarsest box "
                "solid with dots, finer dashed with open squares, then dotted with open triangles (so chains that coincide both show), as its title says with the band's half-width and the rollouts' fall rate; one legend under the panels; Algorithm 1 blue, the sampled cell map purple, in every figure, but a case meshed on several push sets gives each set its own colour, as its legend says), and the constant-rate reading of the rollouts' falls, "
                "1 − exp(−k r) (grey dotted line); a case in which no rollout fell within its cap is a sentence, not a panel. On the log-k axis a chain whose only error is its fall rate is the "
                "rollouts' curve shifted sideways; the counts in the table's findings are pointwise at nested horizons.",
    "convergence_survival": "The convergence cases' chance of a fall within k apexes against k, as in the survival "
                            "figure above: the rollouts' share with its exact 95 % interval, each estimator's chain at "
                            "each box and push set (the paper estimator also with 25 pushes where the case has them).",
    "convergence": "The convergence cases: mesh MFPT ÷ Monte Carlo against box size, for the paper's estimator (blue "
                   "where a case has one push set; orange and brown for the 100 and 25 pushes where it has both) and the "
                   "sampled cell map (purple); as in the MFPT figure. Each case's push set is the table's pushes column; "
                   "a case's further push sets (config convergence.cases) are meshed at its coarsest box only. Where the "
                   "Monte Carlo is censored (≥ in the panel's title) every ratio is an upper bound (down-pointing "
                   "markers) and the panel has no 15 % band: no point there can be told within it. A panel per agent "
                   "and push strength: where the config names one agent twice (a best agent and its seed, '(= ...)' in "
                   "the title) at one strength with the same rollouts, its estimators share one panel "
                   "(mfpt_tables.panel_cases): the best fractal noise agent at ×30, by the paper's estimator and the "
                   "sampled map.",
    "robustness": "Apexes to failure against push strength, one panel per agent: Monte Carlo mean ±2 SE (green "
                  "squares; a bar with an up-arrow: censored, a lower bound, with how many of the rollouts fell before the cap where some did), the mesh's exact MFPT on its own push "
                  "set with its 95 % posterior interval (blue circles); where the run built them (robustness.mesh_draws), "
                  "the estimate over the draws of the push set with its interval between draws (orange diamonds) and "
                  "each other draw (orange crosses); the markers stand right of their strength, side by side. Grey strip "
                  "above the axis: a draw beyond it (with its value) and ∞ where some draw's mesh never fails, with how "
                  "many of the draws (k/n; over the circles and blue: the own mesh among them, over the crosses and orange: "
                  "other draws only); red and FALSE-SAFE where the rollouts fall there. Purple hexagons, rightmost (robustness.estimators): the sampled cell "
                  "map's exact MFPT at the same box with its 95 % interval, its ∞ in the strip where it never fails. Dashed "
                  "grey, over each strength that saw no fall: the Monte Carlo's resolution there (the inverse of the fall rate's exact "
                  "95 % bound, rollouts × cap / 3.69 apexes): an estimate above it cannot be told from never by these "
                  "rollouts.",
    "fall_within": "The chance of a fall within k apexes (k under each strength's tick: the table's) against push strength, "
                   "one panel per agent: the share of rollouts that fell with its exact 95 % interval (green squares), "
                   "the mesh's chain from the seed boxes on its own push set (blue circles; 0: it never fails; red "
                   "FALSE-SAFE where rollouts fall), on each other draw of the push set (orange crosses; one red mark 'FALSE-SAFE k/n draws' where k of "
                   "the n other draws never fail while rollouts fall, the robustness table's 'FALSE-SAFE on') and by the "
                   "sampled cell map at the same box (purple hexagons, where the run built it; FALSE-SAFE marks a never-failing chain whose rollouts fall, within k or after it); the marks "
                   "stand right of their strength, side by side. A probability needs no censoring: every row of the "
                   "robustness table is a point here. Chain points, not posterior intervals. k shrinks as the push "
                   "strengthens (the largest horizon not above the rollouts' mean, 10 at least), so read each strength against its own "
                   "Monte Carlo square, not the rise along a panel.",
    "learning_curves": "Evaluation return per epoch (thin: each seed; thick: the mean of the seeds), and "
                       "D_m of the full-length rollouts of the runs that log it: the fractal runs (their reward divides by it) and, "
                       "where the page's agents include them, the equal-training *_long controls (plain reward, D_m only "
                       "measured).",
}


def _demote(md: str) -> str:
    """A table file under a section of the page: its title dropped, its other headings one level down."""
    lines = md.strip().splitlines()
    if lines and lines[0].startswith("# "):
        lines = lines[1:]
    return "\n".join("#" + line if line.startswith("#") else line for line in lines).strip()


def summary_of_findings(spec: dict) -> str:
    """Every table's generated findings (``fracmesh.findings``), under its section's name: the page's
    comparative claims, each computed from its table by code."""
    parts = []
    for name, heading in SECTIONS:
        if name in spec["tables"]:
            for i, text in enumerate(findings.collect(open(spec["tables"][name]).read())):
                parts.append(f"**{heading}{' (continued)' if i else ''}.**\n\n{text}")
    if not parts:
        return ""
    return ("Each paragraph below is generated from the table it names (the sections that follow), not written "
            "by hand.\n\n" + "\n\n".join(parts))


def render(spec: dict, page_dir: str) -> str:
    """The page's Markdown. ``spec``: title, config, agents (text), tables {name: md}, figures {name: png},
    intro and notes (Markdown files, optional)."""
    out = [f"# {spec.get('title', 'fracmesh results')}", ""]
    if spec.get("intro") and os.path.exists(spec["intro"]):
        out += [open(spec["intro"]).read().strip(), ""]
    out += [f"Config: `{spec['config']}`. Agents: {spec['agents']}.", ""]
    summary = summary_of_findings(spec)
    if summary:
        out += ["## Findings", "", summary, ""]
    for name, heading in SECTIONS:
        body = []
        if name in spec["tables"]:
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
