"""Each regime's "best" agent, chosen as the paper chose its: the smallest reachable mesh at one box.

``rank(analysis)`` orders mesh analyses (``fracmesh analyse`` JSONs): agents that hop before those that do not,
complete meshes before capped ones, then fewer states. ``best_of`` takes the first agent of the lowest rank, in the
order given (seed order), so that ties go to the first seed. One rule for ``fracmesh select-best`` and for the
tables that say which agent it would pick in another scale.
"""

from __future__ import annotations


def rank(analysis: dict) -> tuple[bool, bool, int]:
    """The sort key of one agent's analysis: (does not hop, mesh incomplete, states)."""
    hops = analysis.get("status") == "ok" and analysis.get("n_states", 0) > 0
    return (not hops, not analysis.get("complete"), analysis.get("n_states", 0))


def best_of(analyses: dict[str, dict]) -> str:
    """The name of the best of ``analyses`` ({name: analysis}, in seed order): the first of the lowest ``rank``."""
    return min(analyses, key=lambda name: rank(analyses[name]))
