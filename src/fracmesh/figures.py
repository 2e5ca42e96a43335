"""The paper's figures (and the robustness figure), from cached artefacts: PNG + PDF."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

from fracmesh import atomic, markov, mfpt_tables, verdict  # noqa: E402
from fracmesh.experiments import key_points, robot_of  # noqa: E402
from fracmesh.mesh import Mesh  # noqa: E402
from fracmesh.montecarlo import fall_rate, resolution  # noqa: E402


def _sizes(analyses: dict[str, str]) -> tuple[np.ndarray, np.ndarray]:
    pts = [(float(b), atomic.read_json(p)) for b, p in analyses.items()]
    pts = [(b, r["n_states"]) for b, r in pts if r["status"] == "ok" and r["n_states"] > 0]
    pts.sort()
    return np.array([p[0] for p in pts]), np.array([p[1] for p in pts])


def mesh_sizes(spec: dict, ax) -> None:
    """Mesh size against box size for the best agents (the paper's mesh comparison figure), finer boxes to the right
    as in the other figures, each box ticked, and each agent's reachable dimension as the dashed least-squares line
    over the meshes Table II fits (``tables.reachable_fit``)."""
    from fracmesh.tables import reachable_fit

    ticks = set()
    for i, (label, analyses) in enumerate(spec["agents"].items()):
        b, n = _sizes(analyses)
        if not len(b):
            continue
        ticks |= set(b.tolist())
        ax.loglog(b, n, "o", color=f"C{i}", label=label)
        fit, fitted, _ = reachable_fit(analyses)
        if fit:
            ends = np.array([fit.box_sizes.min(), fit.box_sizes.max()])
            ax.loglog(ends, np.exp(fit.intercept + fit.dimension * np.log(1 / ends)), "--", color=f"C{i}",
                      label=f"{label}: slope D = {fit.dimension:.2f}"
                      + (f" ± {fit.stderr:.2f}" if math.isfinite(fit.stderr) else "") + f" ({fitted} meshes)")
    if ticks:
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_xticks(sorted(ticks), [f"{t:g}" for t in sorted(ticks)])
    ax.invert_xaxis()
    ax.set_xlabel("box size $d_{thr}$ (training σ units), finer →")
    ax.set_ylabel("mesh size (states)")
    ax.legend(fontsize=7)
    ax.grid(True, which="major", alpha=0.3)


def _spread(boxes: list, k: int, n: int) -> float:
    """The factor that sets seed ``k`` of ``n`` beside its box on a log axis: the seeds of a box span a third of the
    log gap to the nearest other box, so no two boxes' seeds interleave."""
    logs = np.log(sorted(float(b) for b in boxes))
    span = np.min(np.diff(logs)) / 3 if len(logs) > 1 else 0.1
    return float(np.exp(span * (k / (n - 1) - 0.5))) if n > 1 else 1.0


def table_one(spec: dict, fig) -> None:
    """Table I as points: per regime a panel of each seed's mesh size against box size (log axes; seeds
    spread a little along x so equal sizes stay visible), an incomplete mesh (a lower bound) as an
    up-arrow (one per box at the least of their sizes, with a count where several seeds stop at the cap), our arithmetic mean as a solid
    line against the paper's (Hopper only) dashed, the geometric mean dotted, and either mean that counts capped
    meshes marked with a hollow triangle (a lower bound). ``spec`` is Table I's
    (``tables.mesh_sizes``)."""
    from fracmesh.tables import PAPER_MESH_SIZES, paper_values

    paper = paper_values(spec, PAPER_MESH_SIZES)
    regimes = spec.get("order", list(spec["regimes"]))
    axes = np.atleast_1d(fig.subplots(1, len(regimes), sharey=True, squeeze=False)).ravel()
    top = 1.0
    for i, (ax, regime) in enumerate(zip(axes, regimes)):
        boxes = sorted(spec["boxes"], key=float, reverse=True)
        seeds = list(spec["regimes"][regime].values())
        mean, geo, capped = [], [], []
        for b in boxes:
            box = float(b)
            rs = [atomic.read_json(paths[str(b)]) for paths in seeds]
            bounds: list[tuple[float, int]] = []  # the capped meshes (x, size): one arrow, at the least, with their count
            for k, r in enumerate(rs):
                if r["status"] != "ok" or r["n_states"] <= 0:
                    continue
                x, n = box * _spread(boxes, k, len(rs)), r["n_states"]
                if r["complete"]:
                    ax.plot([x], [n], "o", color=f"C{i}", alpha=0.6, mfc="none")
                else:
                    bounds.append((x, n))
                top = max(top, n)
            if bounds:  # the cap stops each a little past it: one mark, at the least of their sizes
                x, n = float(np.exp(np.mean(np.log([b[0] for b in bounds])))), min(b[1] for b in bounds)
                ax.annotate("", (x, n * 1.8), xytext=(x, n), arrowprops={"arrowstyle": "->", "color": f"C{i}"})
                ax.plot([x], [n], "^", color=f"C{i}")
                if len(bounds) > 1:
                    ax.text(x / 1.03, n * 1.25, f"{len(bounds)}×", color=f"C{i}", fontsize=7, ha="left", va="bottom")
            ok = [r for r in rs if r["status"] == "ok" and r["n_states"] > 0]
            mean.append(float(np.mean([r["n_states"] for r in ok])) if ok else np.nan)
            geo.append(float(np.exp(np.mean(np.log([r["n_states"] for r in ok])))) if ok else np.nan)
            capped.append(any(not r["complete"] for r in ok))
        xs = [float(b) for b in boxes]
        ax.plot(xs, mean, "-", color=f"C{i}", label="mean (ours)")
        ax.plot([x for x, c in zip(xs, capped) if c], [m for m, c in zip(mean, capped) if c], "^", color=f"C{i}",
                ms=9, mfc="white", label="mean over capped meshes: a lower bound" if any(capped) else None)
        ax.plot(xs, geo, ":", color=f"C{i}", lw=1, label="geometric mean (ours)")
        ax.plot([x for x, c in zip(xs, capped) if c], [g for g, c in zip(geo, capped) if c], "^", color=f"C{i}",
                ms=6, mfc="white")  # a lower bound too
        if regime in paper:
            pb = sorted(paper[regime], reverse=True)
            ax.plot(pb, [paper[regime][b] for b in pb], "k--", label="paper's mean")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(xs, [f"{x:g}" for x in xs])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.invert_xaxis()
        ax.set_title(regime.replace("_", " "), fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylim(top=top * 3)  # room for the lower bounds' arrows
    axes[0].set_ylabel("mesh size (states)")
    from matplotlib.lines import Line2D

    key = [Line2D([], [], color="0.3", marker="o", mfc="none", ls="", label="a seed's mesh"),
           Line2D([], [], color="0.3", marker="^", ls="", label="a seed's mesh stopped by the size cap (≥, arrow; k×: k seeds)"),
           Line2D([], [], color="0.3", ls="-", label="mean (ours)"),
           Line2D([], [], color="0.3", marker="^", mfc="white", ms=9, ls="", label="a mean over capped meshes (≥; big: arithmetic, small: geometric)"),
           Line2D([], [], color="0.3", ls=":", label="geometric mean (ours)"),
           Line2D([], [], color="k", ls="--", label="paper's mean")]
    fig.legend(handles=key, loc="lower center", ncol=3, fontsize=7, frameon=False)
    fig.supxlabel("box size (training σ units), finer →", fontsize=9, y=0.13)


# One colour per estimator in every figure: Algorithm 1 blue, the sampled cell map purple; an estimator's further
# labels in one figure (another push set, the estimate over draws) orange, brown, pink, ... in order. Not green
# (Monte Carlo, the ±15 % band) and not red (FALSE-SAFE).
ESTIMATOR_COLOURS = {"paper": "C0", "sampled": "C4"}
VARIANT_COLOURS = ("C1", "C5", "C6", "C8", "C9")


def estimator_colours(labels) -> dict[str, str]:
    """A colour for each estimator label of a figure (``ESTIMATOR_COLOURS``): an estimator's own colour to its bare
    name (``paper``), else to its first label; every other label (``paper random25``, ``paper, 4 draws``) the next
    variant colour, in order."""
    labels = list(labels)
    base = {label: label.split()[0].rstrip(",") for label in labels}
    own = {b: b if b in labels else next(label for label in labels if base[label] == b)
           for b in ESTIMATOR_COLOURS if b in base.values()}
    out, k = {}, 0
    for label in labels:
        if own.get(base[label]) == label:
            out[label] = ESTIMATOR_COLOURS[base[label]]
        else:
            out[label] = VARIANT_COLOURS[k % len(VARIANT_COLOURS)]
            k += 1
    return out


def _entries(axes) -> dict:
    """{label: handle} of every labelled artist of ``axes``, each label once (its first panel's): one legend for all."""
    named = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            named.setdefault(label, handle)
    return named


BOX_STYLES, BOX_STYLE_NAMES = ("-", "--", ":"), ("solid", "dashed", "dotted")  # survival: coarsest box to finest
BOX_MARKERS, BOX_MARKER_NAMES = ("o", "s", "^"), ("dots", "open squares", "open triangles")  # two curves that coincide both show
LABEL_STEP = 1.8  # the MFPT panels: how much lower each next estimator's labels of points above the axis sit


def mfpt(spec: dict, fig) -> None:
    """Mesh MFPT / Monte Carlo mean against box size, one panel per case (agent, push strength), one
    colour per estimator: exact MFPT at the seed boxes with its 95 % interval as an error bar, and
    1/(1 - lambda_2) hollow. A mesh that never fails is an up-arrow at the panel's top, labelled ∞ (red
    FALSE-SAFE where rollouts fall); against a censored Monte Carlo (a lower bound) the ratio is an upper bound, drawn
    as a down-pointing marker, and beyond the axis as an arrow down from its top.
    Cases in which nothing falls (no mesh fails, no rollout falls) are a sentence, not a panel."""
    from fracmesh import mfpt_tables

    rows = mfpt_tables.estimate_rows(mfpt_tables.panel_cases(spec))
    cases = list(dict.fromkeys((r["agent"], r["strength"]) for r in rows))
    quiet = [c for c in cases if all(r["mfpt_exact_seeds"] is None and r["mc_censored"] == r["mc_n"]
                                     for r in rows if (r["agent"], r["strength"]) == c)]
    shown = [c for c in cases if c not in quiet]
    cols = min(4, max(len(shown), 1))
    axes = np.atleast_1d(fig.subplots(-(-max(len(shown), 1) // cols), cols, squeeze=False)).ravel()
    for ax in axes[len(shown):]:
        ax.axis("off")
    estimators = list(dict.fromkeys(r["estimator"] for r in rows))
    colours = estimator_colours(estimators)
    for ax, case in zip(axes, shown):
        sub = [r for r in rows if (r["agent"], r["strength"]) == case]
        mc = sub[0]
        bound = bool(mc["mc_censored"])
        top = 10.0
        unsafe = False
        above = [e for e in estimators if any(r["estimator"] == e and (
            (r["mfpt_exact_seeds"] is None and r["never_fail"]) or (r["mfpt_exact_seeds"] is not None and mc["mc_mean"]
                                                                    and r["mfpt_exact_seeds"] / mc["mc_mean"] > top))
            for r in sub)]  # the estimators with labels above the axis: each at its own height, in this order
        for i, est in enumerate(estimators):
            pts = [r for r in sub if r["estimator"] == est]
            color = colours[est]
            drawn = "draws" in est  # the paper estimate over draws of its push set: its interval is between draws
            dodge = 1.03 ** (i - (len(estimators) - 1) / 2)  # estimators side by side at a shared box
            label_y = top / 3 / LABEL_STEP ** (above.index(est) if est in above else 0)
            fin = [r for r in pts if r["mfpt_exact_seeds"] is not None]
            if fin and mc["mc_mean"]:
                b = np.array([r["box"] for r in fin]) * dodge
                y = np.array([r["mfpt_exact_seeds"] for r in fin]) / mc["mc_mean"]
                lo = np.array([r["exact_lo"] or np.nan for r in fin]) / mc["mc_mean"]
                hi = np.array([r["exact_hi"] or np.nan for r in fin]) / mc["mc_mean"]
                ax.errorbar(b, y, yerr=[np.clip(y - lo, 0, None), np.clip(hi - y, 0, None)], fmt="o-" if not bound else "v-",
                            color=color, capsize=3, label=f"{est}: exact m [95 %{' between draws' if drawn else ''}]"
                            + (" ≤ (MC censored)" if bound else ""))
                for bx, v in zip(b[y > top], y[y > top]):  # above the axis: an arrow with the ratio; up: a value off
                    # the top; down from the top: a bound (against a censored mean), the ratio anywhere below it
                    tip, tail = ((bx, top * 1.4), (bx, label_y)) if not bound else ((bx, label_y), (bx, top * 1.3))
                    ax.annotate(f"{'≤ ' if bound else ''}{v:.3g}x", tip, xytext=tail, ha="center", va="center",
                                color=color, fontsize=7, arrowprops={"arrowstyle": "->", "color": color},
                                bbox={"fc": "white", "ec": "none", "pad": 1.5}, zorder=10)  # on top of its bar, legible
                eig = [r for r in fin if r["mfpt_eigen"] is not None]
                ax.plot([r["box"] * dodge / 1.012 for r in eig], [r["mfpt_eigen"] / mc["mc_mean"] for r in eig], "s:", mfc="none",  # a hair finer: not hidden under the exact point
                        color=color, label=f"{est}: 1/(1-λ₂)")
            for r in pts:
                if not r["complete"]:  # stopped by the size cap: no chain to solve
                    ax.text(r["box"], 0.07, "incomplete\nmesh", ha="center", fontsize=6, color=color)
            inf = [r for r in pts if r["mfpt_exact_seeds"] is None and r["never_fail"]]
            for r in inf:
                ax.annotate("∞", (r["box"] * dodge, top), xytext=(r["box"] * dodge, label_y), ha="center", color=color,
                            arrowprops={"arrowstyle": "->", "color": color},
                            bbox={"fc": "white", "ec": "none", "pad": 1.5}, zorder=10)
            unsafe = unsafe or (bool(inf) and bool(mc["mc_n"]) and (mc["mc_censored"] or 0) < mc["mc_n"])
        if unsafe:  # a mesh never fails while the rollouts fall: said once, in the panel's empty lower part
            ax.text(0.5, 0.04, "FALSE-SAFE: a mesh never fails (∞)\nwhile rollouts fall", transform=ax.transAxes,
                    ha="center", va="bottom", color="red", fontsize=7)
        ax.axhline(1.0, color="k", lw=1)
        if not bound:  # against a censored mean every ratio is an upper bound: no point can be told within 15 %
            ax.axhspan(0.85, 1.15, color="tab:green", alpha=0.15, label="within 15 % of Monte Carlo")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(0.05, top * 1.5)
        boxes = sorted({r["box"] for r in sub}, reverse=True)
        ax.set_xlim(boxes[0] * 1.25, boxes[-1] / 1.25)  # coarse to fine, left to right
        ax.set_xticks(boxes, [f"{b:g}" for b in boxes])
        reach = 1.03 ** ((len(estimators) - 1) / 2) * 1.02  # a box's marks side by side: one grey band per box
        for box in {r["box"] for r in sub}:
            ax.axvspan(box / reach, box * reach, color="0.9", zorder=0, lw=0)
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("box size (training σ units), finer →")
        ax.set_ylabel("mesh MFPT / Monte Carlo mean" + ("\n(≤: Monte Carlo censored)" if bound else ""))
        mc_t = (f"MC ≥ {mc['mc_mean']:.3g} (censored)" if bound else f"MC {mc['mc_mean']:.3g} ± {2 * mc['mc_stderr']:.2g} (2 SE)") \
            if mc["mc_mean"] else "no Monte Carlo"
        ax.set_title(f"{case[0]} x{case[1]:g}: {mc_t}".replace(" (= ", "\n(= "), fontsize=8)  # a twin's name below
        ax.grid(True, which="both", alpha=0.3)
    named = _entries(axes[:len(shown)])  # one legend under the panels: in a panel it covered the points
    if named:
        fig.legend(list(named.values()), list(named), loc="lower center", ncol=4, fontsize=7, frameon=False,
                   bbox_to_anchor=(0.5, 0.04 if quiet else 0.0))
    if quiet:
        fig.text(0.01, 0.01, "Nothing falls (every mesh never fails, every rollout is censored) in: "
                 + "; ".join(f"{a} x{s:g}" for a, s in quiet), fontsize=7)
    if not shown:
        axes[0].axis("off")
        axes[0].text(0.5, 0.5, "no case in which anything falls", ha="center", transform=axes[0].transAxes)


def survival(spec: dict, fig) -> None:
    """The chance of a fall within k apexes against k, one panel per MFPT case (agent, push strength): the
    share of Monte Carlo rollouts fallen within k (``falls_within`` of its summary) with its exact pointwise 95 %
    interval and its simultaneous 95 % band (grey, ``montecarlo.dkw_halfwidth``), each estimator's chain at each box (``fall_within`` of its analysis; one colour per estimator,
    one line style per box of the panel, coarsest solid), and the constant-rate reading of the rollouts' falls,
    1 - exp(-k r). One legend under the panels (in a panel it covered the curves); each panel's numbers (its boxes'
    line styles, band width, rate) in its title. Cases in which no rollout fell, and those whose Monte Carlo holds
    no survival counts (run before it kept them), are named in a sentence."""
    from fracmesh.montecarlo import dkw_halfwidth, share_fallen

    cases = [(c, *mfpt_tables.case_survival(c)) for c in mfpt_tables.panel_cases(spec)]
    shown = [t for t in cases if t[2] and any(t[2]["falls"])]
    name = lambda c: f"{c['agent']} x{float(c['strength']):g}"  # noqa: E731
    quiet = [name(c) for c, _, fw, _ in cases if fw and not any(fw["falls"])]
    missing = [name(c) for c, _, fw, _ in cases if not fw]
    labels = dict.fromkeys(label for _, _, _, chains in shown for label, *_ in chains)  # one colour per estimator, every panel
    colours = estimator_colours(labels)
    cols = min(4, max(len(shown), 1))
    axes = np.atleast_1d(fig.subplots(-(-max(len(shown), 1) // cols), cols, squeeze=False, sharey=True)).ravel()
    for ax in axes[len(shown):]:
        ax.axis("off")
    for ax, (case, mc, fw, chains) in zip(axes, shown):
        ks = np.array(fw["apexes"], dtype=float)
        ci = np.array([share_fallen(mc["n"], mc["n"] - f) for f in fw["falls"]])
        ax.errorbar(ks, ci[:, 0], yerr=[ci[:, 0] - ci[:, 1], ci[:, 2] - ci[:, 0]], fmt="s", color="k", capsize=2,
                    label="Monte Carlo, share fallen [95 %]", zorder=5)
        band = dkw_halfwidth(mc["n"])
        ax.fill_between(ks, np.clip(ci[:, 0] - band, 0, 1), np.clip(ci[:, 0] + band, 0, 1), color="0.85", zorder=0,
                        label="the rollouts' simultaneous 95 % band (± in the title)")
        rate = fall_rate(mc["mean"], mc["n"], mc["censored"])[0]
        if rate:
            k = np.geomspace(ks[0], ks[-1], 50)
            ax.plot(k, 1 - np.exp(-k * rate), ":", color="0.5", label="constant rate of the rollouts' falls (in the title)")
        boxes = sorted({box for _, _, box, _ in chains}, reverse=True)  # a line style per box of the panel
        for label, _, box, chain in chains:
            pts = [(k, p) for k, p in chain.items() if k <= ks[-1]]
            if pts:
                rank = min(boxes.index(box), 2)
                ax.plot(*zip(*pts), BOX_MARKERS[rank], ls=BOX_STYLES[rank], color=colours[label], ms=3 + 1.5 * rank,
                        mfc=colours[label] if rank == 0 else "none")
                ax.plot([], [], "o-", color=colours[label], ms=3, label=f"{label}'s chain")  # its colour, in the legend
        ax.set_xscale("log")
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel("apexes k")
        styles = ", ".join(f"{b:g} {BOX_STYLE_NAMES[min(i, 2)]} {BOX_MARKER_NAMES[min(i, 2)]}" for i, b in enumerate(boxes))
        ax.set_title(f"{case['agent']} x{float(case['strength']):g} (MC: {mc['n']}, cap {mc['cap']})".replace(
            " (= ", "\n(= ") + f"\nbox {styles}; band ±{band:.2g}" + (f"; rate {rate:.2g}/apex" if rate else ""),
            fontsize=7)
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes[::cols]:
        ax.set_ylabel("P(fall within k apexes)")
    named = _entries(axes[:len(shown)])
    if named:
        fig.legend(list(named.values()), list(named), loc="lower center", ncol=3, fontsize=7, frameon=False,
                   bbox_to_anchor=(0.5, 0.04 if quiet or missing else 0.0))
    notes = ([f"No rollout fell within its cap in: {'; '.join(quiet)}"] if quiet else []) + (
        [f"No survival counts in the Monte Carlo of: {'; '.join(missing)}"] if missing else [])
    if notes:
        fig.text(0.01, 0.005, ". ".join(notes) + ".", fontsize=7)
    if not shown:
        axes[0].text(0.5, 0.5, "no case in which a rollout fell (named below)" if cases else "no MFPT case",
                     ha="center", transform=axes[0].transAxes)


def transition_matrix(spec: dict, fig) -> None:
    """Sparsity pattern of T (all non-zeros alike), one panel per mesh of ``spec["panels"]`` ([{"mesh": path,
    "label": words}]: the high-resolution mesh, and the PCA's, which has failures); column 0, the absorbing
    failure state, shaded red (that one column) with its non-zeros as larger red dots."""
    panels = spec["panels"]
    for ax, p in zip(np.atleast_1d(fig.subplots(1, len(panels), squeeze=False)).ravel(), panels):
        m = Mesh.load(p["mesh"])
        if m.n_states == 0:
            ax.text(0.5, 0.5, "agent does not hop: no mesh", ha="center")
            continue
        T = markov.transition_matrix(m)
        size = max(0.05, 200 / max(T.shape[0], 1))
        ax.spy(T, markersize=size, color="k")
        fails = T[:, 0].nonzero()[0]
        ax.axvspan(-0.5, 0.5, color="red", alpha=0.3, lw=0)  # column 0 alone: no other state's column shaded
        ax.plot(np.zeros(len(fails)), fails, "o", color="red", ms=max(3 * size, 3.0), mew=0)  # larger than T's dots
        ax.xaxis.set_label_position("top")
        ax.set_xlabel("to state j (discovery order); j = 0: failure", fontsize=8)
        ax.set_ylabel("from state i (discovery order)", fontsize=8)
        ax.set_title(f"{p['label']}\nT: {m.n_states} states; {len(fails) - (0 in fails)} of them fail with some push "
                     "(red dots, column 0)", fontsize=8, y=-0.16)


def mass(spec: dict, ax) -> None:
    """Cumulative column mass of T, failure excluded."""
    m = Mesh.load(spec["mesh"])
    if m.n_states == 0:
        ax.text(0.5, 0.5, "agent does not hop: no mesh", ha="center")
        return
    frac, cum = markov.mass_concentration(markov.transition_matrix(m))
    ax.plot(100 * frac, 100 * cum)
    if len(cum):
        k = np.searchsorted(cum, 0.9)
        ax.axhline(90, color="grey", ls=":")
        ax.plot([20], [90], "kx", label="the paper: 20 % of states carry ~90 %")
        ax.legend(fontsize=7, loc="lower right")
        ax.set_title(f"{m.n_states} states at box {m.box_size:g}: {100 * frac[k]:.1f}% of them carry 90% of the mass",
                     fontsize=9)
    ax.set_xlabel("% of states")
    ax.set_ylabel("% of transitions (probability mass)")


def failure_flux_of(m: Mesh, start: str) -> np.ndarray | None:
    """(S,) each state's share of the failures of the chain started at ``experiments.chain_starts(m, start)``
    (None when some states never fail)."""
    from fracmesh.experiments import chain_starts

    return markov.failure_flux(markov.transition_matrix(m), chain_starts(m, start))


def failure_states(m: Mesh, start: str, share: float = 0.99) -> np.ndarray:
    """(S,) bool: the fewest states that carry ``share`` of the failures of the chain started as
    ``failure_flux_of`` (expected visits x failure probability); by failing-transition counts when some
    states never fail."""
    flux = failure_flux_of(m, start)
    if flux is None:
        flux = (m.transitions == 0).sum(axis=1).astype(float)
    mask = np.zeros(m.n_states, dtype=bool)
    if flux.sum() <= 0:
        return mask
    order = np.argsort(-flux, kind="stable")
    cum = np.cumsum(flux[order]) / flux.sum()
    mask[order[: np.searchsorted(cum, share) + 1]] = True
    return mask


def principal_components(m: Mesh, k: int = 3) -> tuple[np.ndarray, float, np.ndarray]:
    """The mesh states' normalised key points on their top ``k`` principal components (S, k), the
    fraction of the variance those components carry, and each one's share (k,)."""
    z = (key_points(m.representatives, robot_of(m)) - m.center) / m.scale
    z = z - z.mean(axis=0)
    _, s, vt = np.linalg.svd(z, full_matrices=False)
    share = s[:k] ** 2 / (s**2).sum()
    return z @ vt[:k].T, float(share.sum()), share


def pca(spec: dict, fig) -> None:
    """Mesh states on their top 3 principal components, coloured by their share of the failure flux
    (log scale; grey: no failing push); ringed: the fewest states carrying 99 % of the failures. Each
    axis names its share of the variance."""
    import matplotlib.colors as mcolors

    m = Mesh.load(spec["mesh"])
    ax = fig.add_subplot(projection="3d")
    if m.n_states < 3:
        ax.set_title("too few states for PCA")
        return
    pc, var, share = principal_components(m)
    flux = failure_flux_of(m, spec["start"])
    if flux is None:  # some states never fail: failing-push counts stand in for the flux
        flux = (m.transitions == 0).sum(axis=1).astype(float)
    red = failure_states(m, spec["start"])
    fails = flux > 0
    ax.scatter(*pc[~fails].T, s=7, c="0.45", alpha=0.7, label="no failing push")
    if fails.any():
        c = flux[fails] / flux.sum()
        pts = ax.scatter(*pc[fails].T, s=8, c=c, cmap="inferno_r", norm=mcolors.LogNorm(c.max() * 1e-6, c.max(), clip=True),
                         label="fails: share of the failure flux")
        fig.colorbar(pts, ax=ax, shrink=0.6, pad=0.1, label="share of failures (log)")
        ax.scatter(*pc[red].T, s=40, facecolors="none", edgecolors="red", lw=0.6, label="99 % of failures")
    for set_label, i in ((ax.set_xlabel, 0), (ax.set_ylabel, 1), (ax.set_zlabel, 2)):
        set_label(f"PC{i + 1} ({100 * share[i]:.0f} % of variance)", fontsize=7)
    ax.legend(fontsize=6, loc="upper left")
    ax.set_title(f"{m.n_states} states at box {m.box_size:g}: the top 3 PCs carry {100 * var:.1f} % of the variance;\n"
                 + (f"{red.sum()} states carry 99 % of the failures" if red.any() else "no failures"), fontsize=8)


def robustness(spec: dict, fig) -> None:
    """Apexes to failure against push strength, one panel per agent: Monte Carlo mean with ±2 SE bars
    (a censored mean is a lower bound: an up-arrow from it), the mesh's exact MFPT with its 95 %
    interval, the estimate over draws of the push set with its interval between draws (where the mesh
    was built on other draws), each other draw as a cross, and in a grey strip above the axis: a draw
    beyond it (labelled with its value) and ∞ where some draw's mesh never fails, with how many of the
    draws (red where the rollouts fall: FALSE-SAFE); each other estimator's mesh at the same box (robustness.estimators)
    as hexagons right of the draws, its ∞ in the strip; dashed, where some strength saw no fall in n x cap apexes,
    the Monte Carlo's resolution (``montecarlo.resolution``). Agents without a gait are named in a sentence below."""
    data, axes = _sweep_panels(spec, fig)
    top = 1e4
    for ax, (agent, x, an, mc, drawn, est) in zip(axes, data):
        ok = [i for i, r in enumerate(mc) if r.get("status") == "ok"]
        exact_mc = [i for i in ok if not mc[i].get("censored")]
        cens = [i for i in ok if mc[i].get("censored")]
        ax.errorbar([x[i] for i in exact_mc], [mc[i]["mean"] for i in exact_mc],
                    yerr=[2 * mc[i]["stderr"] for i in exact_mc], fmt="s", color="tab:green", capsize=2,
                    label="Monte Carlo ±2 SE")
        for k, i in enumerate(cens):  # a lower bound: the rollouts' mean, and an arrow up from it
            ax.annotate("", (x[i], mc[i]["mean"] * 4), xytext=(x[i], mc[i]["mean"]),
                        arrowprops={"arrowstyle": "->", "color": "tab:green"})
            ax.plot(x[i], mc[i]["mean"], "_", color="tab:green", ms=8, mew=2,
                    label="Monte Carlo, censored: ≥ (arrow)" if k == 0 else None)
            if verdict.mc_falls(mc[i]):  # some fell before the cap: how many, beside the bound
                ax.text(x[i] / 1.04, mc[i]["mean"], f"{mc[i]['n'] - mc[i]['censored']}/{mc[i]['n']}\nfell", ha="right",
                        va="center", fontsize=5, color="tab:green")
        quiet = [i for i in ok if mc[i].get("censored") == mc[i].get("n") and mc[i].get("cap")]
        for k, i in enumerate(quiet):  # no fall in n x cap apexes at this strength: the rate's exact 95 % bound's
            # inverse, a dash over this strength's marks (strengths differ in rollouts); above it looks like never
            ax.plot([x[i] / 1.12, x[i] * 1.3], [resolution(mc[i]["n"], mc[i]["cap"])] * 2, color="0.4", ls="--", lw=0.8,
                    label="Monte Carlo's resolution: above it, not told from never" if k == 0 else None)
        own = mfpt_tables.draw_mfpts(an)
        _exact_bars(ax, x, an, DODGE["own"], "o", ESTIMATOR_COLOURS["paper"], "mesh exact MFPT [95 %], own push set")
        colours = estimator_colours(["paper", *est])
        for j, (name, rs) in enumerate(est.items()):  # other estimators at the same box, right of the draws
            _exact_bars(ax, x, rs, DODGE["other"] * OTHER_STEP ** j, "h", colours[name], f"{name} mesh exact MFPT [95 %]")
            for i, m in enumerate(mfpt_tables.draw_mfpts(rs)):  # never fails: ∞ low in the strip; red: FALSE-SAFE
                if m is not None and math.isinf(m):
                    ax.text(x[i] * DODGE["other"] * OTHER_STEP ** j, top * 1.4, "∞", ha="center", va="center", fontsize=7,
                            color="red" if verdict.mc_falls(mc[i]) else colours[name], fontweight="bold")
        over = [(i, mfpt_tables.over_draws_of([an[i], *drawn[i]])) for i in range(len(x)) if drawn[i]]
        over = [(i, o) for i, o in over if o and math.isfinite(o[0]) and o[1] is not None]
        if over:
            y = np.array([o[0] for _, o in over])
            ax.errorbar([x[i] * DODGE["over"] for i, _ in over], y, yerr=[y - [o[1] for _, o in over], [o[2] for _, o in over] - y],
                        fmt="D", color="tab:orange", ms=4, capsize=2, label="mesh over the push-set draws [95 %]")
        other = [(x[i] * DODGE["draws"], m) for i, ds in enumerate(drawn) for m in mfpt_tables.draw_mfpts(ds)
                 if m is not None and math.isfinite(m)]
        if other:  # the same mesh on other draws of its push set; one above the axis sits in the strip, labelled
            ax.plot(*zip(*[(b, min(m, top * 1.5)) for b, m in other]), "x", color="tab:orange", ms=4, alpha=0.8,
                    label="mesh on another push-set draw")
            for b, m in other:
                if m > top:
                    ax.text(b * 1.1, top * 1.5, f"{m:.2g}", va="center", fontsize=5, color="tab:orange")
        ax.axhspan(top, top * 12, color="0.93", zorder=0)  # the strip above the axis: never fails, or beyond it
        for i in range(len(an)):
            ms = [own[i], *mfpt_tables.draw_mfpts(drawn[i])]
            n_inf = sum(m is not None and math.isinf(m) for m in ms)
            if not n_inf:
                continue
            unsafe = verdict.mc_falls(mc[i])  # rollouts fall where some draw's mesh says never: false-safe
            mine = math.isinf(own[i] or 0)  # the own mesh never fails (blue), or only other draws (orange)
            color = "red" if unsafe else "tab:blue" if mine else "tab:orange"
            label = "∞" + (f" {n_inf}/{len(ms)}" if drawn[i] else "") + ("\nFALSE-\nSAFE" if unsafe else "")
            ax.text(x[i] * DODGE["own" if mine else "draws"], top * 3.5, label, ha="center", va="center", color=color, fontsize=6)
        ax.set_yscale("log")
        ax.set_ylim(0.8, top * 12)
    _finish_panels(spec, fig, data, axes, "apexes to failure", "lower left")


# Where a sweep figure's marks stand, times their strength on the log axis: the paper mesh on its own push set, its
# estimate over the push-set draws, each other draw, then each other estimator's mesh (hexagons, times OTHER_STEP per
# further estimator); all within x1.25, nearer their own strength than the next (the sweep's strengths are >= 1.5x apart)
DODGE = {"own": 1.05, "over": 1.10, "draws": 1.15, "other": 1.21}
OTHER_STEP = 1.03


def _exact_bars(ax, x: list[float], an: list[dict], dodge: float, marker: str, colour: str, label: str) -> None:
    """The finite exact MFPTs of one estimator's analyses (one per strength ``x``) with their 95 % intervals,
    ``dodge`` times right of their strength."""
    fin = [i for i, r in enumerate(an) if r.get("mfpt_exact_seeds") is not None and r.get("mfpt_exact_ci")]
    if not fin:
        return
    y = np.array([an[i]["mfpt_exact_seeds"] for i in fin])
    lo = np.array([an[i]["mfpt_exact_ci"][0] for i in fin])
    hi = np.array([an[i]["mfpt_exact_ci"][1] for i in fin])
    ax.errorbar([x[i] * dodge for i in fin], y, yerr=[np.clip(y - lo, 0, None), np.clip(hi - y, 0, None)],
                fmt=marker, color=colour, ms=4 if marker != "o" else None, capsize=2, label=label)


def _sweep_panels(spec: dict, fig, sharex: bool = True) -> tuple[list[tuple], np.ndarray]:
    """The robustness sweep's agents with a Monte Carlo, each as (agent, strengths, analyses, Monte Carlos, other
    draws' analyses per strength, {other estimator: its analysis per strength}), and one panel each (4 columns,
    shared axes; ``sharex`` False: each panel its own tick labels)."""
    data = []
    for agent, per in spec["agents"].items():
        s_vals = sorted(per, key=float)
        an = [atomic.read_json(per[s]["analysis"]) for s in s_vals]
        mc = [atomic.read_json(per[s]["montecarlo"]) for s in s_vals]
        drawn = [[atomic.read_json(p) for p in per[s].get("draws", [])] for s in s_vals]  # other draws' analyses
        names = dict.fromkeys(e for s in s_vals for e in per[s].get("estimates", {}))
        est = {e: [atomic.read_json(per[s]["estimates"][e]) if e in per[s].get("estimates", {}) else {} for s in s_vals]
               for e in names}
        if any(r.get("status") == "ok" for r in mc):
            data.append((agent, [float(s) for s in s_vals], an, mc, drawn, est))
    cols = min(4, max(len(data), 1))
    rows = max(1, -(-len(data) // cols))
    return data, np.atleast_1d(fig.subplots(rows, cols, squeeze=False, sharex=sharex, sharey=True)).ravel()


def _finish_panels(spec: dict, fig, data: list[tuple], axes: np.ndarray, ylabel: str, legend_at: str) -> None:
    """Titles, log strength axes, labels on the outer panels, the legend (in the first free panel, else the first
    panel's ``legend_at``), and a sentence naming the agents without a gait (no Monte Carlo, no panel)."""
    cols = min(4, max(len(data), 1))
    for ax, (agent, x, *_) in zip(axes, data):
        ax.set_title(agent, fontsize=8)
        ax.set_xscale("log")
        ax.set_xlim(min(x) / 1.25, max(x) * 1.6)  # room for the offset markers and labels right of the strongest
        ax.set_xticks(x, [f"{v:g}" for v in x])  # the strengths swept, not decades
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes[len(data):]:
        ax.axis("off")
    for k, ax in enumerate(axes[:len(data)]):
        ax.xaxis.set_tick_params(labelbottom=True)  # every panel reads on its own (sharex hides inner ticks)
        ax.set_xlabel("push strength (x the paper's N)", fontsize=8)
    for ax in axes[::cols]:
        ax.set_ylabel(ylabel, fontsize=8)
    if data and len(axes) > len(data):  # a free panel: the legend there, off the data, of every panel's marks
        marks = _entries(axes[:len(data)])
        axes[len(data)].legend(list(marks.values()), list(marks), fontsize=7, loc="center")
    elif data:
        axes[0].legend(fontsize=6, loc=legend_at)
    missing = [a for a in spec["agents"] if a not in {d[0] for d in data}]
    if missing:
        fig.text(0.01, 0.005, "No gait, so no Monte Carlo: " + ", ".join(missing), fontsize=7)
    if not data:
        axes[0].text(0.5, 0.5, "no agent has a gait", ha="center", transform=axes[0].transAxes)


# Heights (axes fraction of P) of the FALSE-SAFE labels of one strength, own mesh, another estimator's, the other
# draws': apart by more than a label's height, since the three stand a few % apart in x
FALSE_SAFE_AT = {"own": 0.1, "other": 0.32, "draws": 0.56}
LABEL_BOX = {"fc": "white", "ec": "none", "alpha": 0.8, "pad": 0.5}  # legible over a point behind it


def fall_within(spec: dict, fig) -> None:
    """The chance of a fall within k apexes (``mfpt_tables.fall_horizon``) against push strength, one panel per agent
    (the robustness sweep's): the share of rollouts that fell with its exact 95 % interval, the mesh chain's own (its
    own push set; 0 where it never fails, FALSE-SAFE where rollouts fall), each other draw's (FALSE-SAFE the same way,
    as the table's "FALSE-SAFE on k of n draws"), and each other
    estimator's at the same box (hexagons; FALSE-SAFE wherever it never fails and rollouts fall, within k or later). A probability, so
    censored rollouts and never-failing meshes are points like the others."""
    data, axes = _sweep_panels(spec, fig, sharex=False)  # each panel's ticks name its own k
    horizons = {}  # agent -> {strength: the k its chance is compared at}
    for ax, (agent, x, an, mc, drawn, est) in zip(axes, data):
        cells = [mfpt_tables.fall_within_cells(r if r.get("complete") else {}, m) for r, m in zip(an, mc)]
        ok = [i for i, c in enumerate(cells) if c]
        p = np.array([cells[i]["p_fall_mc"] for i in ok])
        ax.errorbar([x[i] for i in ok], p, yerr=[p - [cells[i]["p_fall_mc_lo"] for i in ok],
                                                 [cells[i]["p_fall_mc_hi"] for i in ok] - p],
                    fmt="s", color="tab:green", capsize=2, label="Monte Carlo, share fallen [95 %]")
        own = [(x[i] * DODGE["own"], cells[i]["p_fall_mesh"]) for i in ok if cells[i]["p_fall_mesh"] is not None]
        if own:
            ax.plot(*zip(*own), "o", color=ESTIMATOR_COLOURS["paper"], label="mesh, own push set")
        other = [(x[i] * DODGE["draws"], c["p_fall_mesh"]) for i in ok for d in drawn[i]
                 for c in [mfpt_tables.fall_within_cells(d if d.get("complete") else {}, mc[i])]
                 if c.get("p_fall_mesh") is not None]
        if other:
            ax.plot(*zip(*other), "x", color="tab:orange", ms=4, label="mesh on another push-set draw")
        for i in ok:  # one mark per strength for its other draws, with how many never fail: the table's "on k of n"
            k = sum(bool(verdict.false_safe(d, mc[i])) for d in drawn[i])
            if k:
                ax.annotate(f"FALSE-\nSAFE\n{k}/{len(drawn[i])} draws", (x[i] * DODGE["draws"], 0.0),
                            xytext=(x[i] * DODGE["draws"], FALSE_SAFE_AT["draws"]), ha="center", va="bottom",
                            fontsize=6, color="red", arrowprops={"arrowstyle": "->", "color": "red"}, bbox=LABEL_BOX)
        colours = estimator_colours(["paper", *est])
        for j, (name, rs) in enumerate(est.items()):  # other estimators at the same box, right of the draws
            pts = {i: c["p_fall_mesh"] for i in ok
                   for c in [mfpt_tables.fall_within_cells(rs[i] if rs[i].get("complete") else {}, mc[i])]
                   if c.get("p_fall_mesh") is not None}
            dodge = DODGE["other"] * OTHER_STEP ** j
            if pts:
                ax.plot([x[i] * dodge for i in pts], list(pts.values()), "h", ms=5, color=colours[name], label=f"{name} mesh")
            _false_safe_marks(ax, [(x[i] * dodge, rs[i], mc[i]) for i in pts], FALSE_SAFE_AT["other"])
        horizons[agent] = {x[i]: cells[i]["p_fall_k"] for i in ok if cells[i].get("p_fall_k")}
        _false_safe_marks(ax, [(x[i] * DODGE["own"], an[i], mc[i]) for i in ok], FALSE_SAFE_AT["own"])
        ax.set_ylim(-0.03, 1.03)
    _finish_panels(spec, fig, data, axes, "P(fall within k apexes)", "upper left")
    for ax, (agent, x, *_) in zip(axes, data):  # each strength's k under its tick (a number alone: "k 500" and
        # "k 50" under x20 and x30 ran into each other), said in the axis label
        ax.set_xticks(x, [f"{v:g}" + (f"\n{horizons[agent][v]:g}" if v in horizons[agent] else "") for v in x])
        ax.tick_params(axis="x", labelsize=7)
        if horizons[agent]:
            ax.set_xlabel("push strength (x the paper's N)\nunder it: k (apexes)", fontsize=8)


def _false_safe_marks(ax, marks: list[tuple[float, dict, dict]], height: float) -> None:
    """A red FALSE-SAFE arrow down to 0 at each (x, analysis, Monte Carlo) whose chain never fails while rollouts
    fall, at any apex, not only within k (``verdict.false_safe``, the table's verdict); its text at ``height``."""
    for xi, r, m in marks:
        if verdict.false_safe(r, m):
            ax.annotate("FALSE-\nSAFE", (xi, 0.0), xytext=(xi, height), ha="center", va="bottom", fontsize=6,
                        color="red", arrowprops={"arrowstyle": "->", "color": "red"}, bbox=LABEL_BOX)


def _curves(paths: dict[str, str], column: str) -> tuple[np.ndarray, np.ndarray]:
    """Epochs (E,) and values (runs, E) of ``column`` over the runs' common epochs (NaN where a run lacks one)."""
    import pandas as pd

    frames = [pd.read_csv(p).set_index("epoch")[column] for p in paths.values()]
    table = pd.concat(frames, axis=1)
    return table.index.to_numpy(), table.to_numpy().T


def _runs_label(regime: str, runs: dict[str, str]) -> str:
    """A legend entry: the regime and what its line is (one seed's run, or the mean of n)."""
    return f"{regime}: seed {next(iter(runs))}" if len(runs) == 1 else f"{regime}: mean of {len(runs)} seeds"


def learning_curves(spec: dict, fig) -> None:
    """Evaluation return against epoch per regime (each run thin, the mean thick; with five seeds a band over them
    would only hide the runs), and D_m of the
    full-length rollouts against epoch for the runs that logged it (fractal, and the *_long controls)."""
    ax_r, ax_d = fig.subplots(1, 2)
    for i, regime in enumerate(spec.get("order", spec["regimes"])):
        runs = spec["regimes"][regime]
        epochs, v = _curves(runs, "eval_return")
        color = f"C{i}"
        ax_r.plot(epochs, v.T, color=color, lw=0.5, alpha=0.35)
        ax_r.plot(epochs, np.nanmean(v, axis=0), color=color, lw=1.5, label=_runs_label(regime, runs))
        epochs, d = _curves(runs, "full_dim")
        if np.isfinite(d).any():
            ax_d.plot(epochs, d.T, color=color, lw=0.5, alpha=0.35)
            ax_d.plot(epochs, np.nanmean(d, axis=0), color=color, lw=1.5, label=_runs_label(regime, runs))
    ax_r.plot([], [], color="0.5", lw=0.5, label="thin, in its regime's colour: each seed")
    ax_r.set_xlabel("epoch")
    ax_r.set_ylabel("evaluation return (noiseless)")
    ax_r.legend(fontsize=7)
    ax_r.grid(True, alpha=0.3)
    ax_d.set_xlabel("epoch")
    ax_d.set_ylabel("$D_m$ of full-length rollouts")
    ax_d.grid(True, alpha=0.3)
    if ax_d.lines:
        ax_d.plot([], [], color="0.5", lw=0.5, label="thin, in its regime's colour: each seed")
        ax_d.legend(fontsize=7)


AXES = {"mesh_sizes": mesh_sizes, "mass": mass}
FIGS = {"transition_matrix": transition_matrix, "table_one": table_one, "mfpt": mfpt, "convergence": mfpt, "pca": pca, "learning_curves": learning_curves, "robustness": robustness,
        "fall_within": fall_within, "survival": survival, "convergence_survival": survival}


CASE_FIGURES = ("mfpt", "convergence", "survival", "convergence_survival")  # a panel per MFPT case
SWEEP_FIGURES = ("robustness", "fall_within")  # a panel per robustness agent


def main(which: str, spec: dict, out_png: str, out_pdf: str) -> None:
    if which not in AXES and which not in FIGS:
        raise ValueError(f"unknown figure {which!r}; one of {sorted({**AXES, **FIGS})}")
    panels = len({(c["agent"], c["strength"]) for c in mfpt_tables.panel_cases(spec)}) if which in CASE_FIGURES \
        else len(spec.get("agents", {})) if which in SWEEP_FIGURES else 1
    wide = which in ("learning_curves", "table_one", *SWEEP_FIGURES) or (
        which in CASE_FIGURES and panels > 1) or len(spec.get("panels", [])) > 1
    height = 3.2 * -(-panels // 4) + 0.6 if which in (*SWEEP_FIGURES, *CASE_FIGURES) else 4.5
    fig = plt.figure(figsize=(max(10, 3.6 * min(panels, 4)) if wide else 6, max(height, 3.2)))
    if which in AXES:
        AXES[which](spec, fig.add_subplot())
    else:
        FIGS[which](spec, fig)
    notes = [t for t in fig.texts if t is not getattr(fig, "_supxlabel", None)]  # footnotes at the bottom edge
    bottom = 0.35 / fig.get_figheight() if notes else 0
    if fig.legends:  # a figure-wide legend under the panels (Table I's, the MFPT figures'), above any footnote
        bottom = max(0.16, (0.55 + (0.2 if notes else 0)) / fig.get_figheight())
    fig.tight_layout(rect=(0, bottom, 1, 1))
    for out in (out_png, out_pdf):
        with atomic.atomic_path(out) as tmp:
            fmt = out.rsplit(".", 1)[1]  # no creation date in a PDF: the same figure gives the same bytes
            fig.savefig(tmp, dpi=130, format=fmt, metadata={"CreationDate": None} if fmt == "pdf" else None)
    plt.close(fig)
