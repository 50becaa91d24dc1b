"""The checks of the genetic algorithm's claims, over the optimiser comparison
(``optimizers.json``): ``check(optimizers, *, view) -> Check``."""

from __future__ import annotations

from .basis import (
    GA_CONVERGED_WITHIN,
    GA_F1_LOW,
    GA_GENERATIONS,
    GA_PLATEAU,
    GA_RECALL_HIGH,
    GA_TIME_RANGE_S,
    Check,
    no_data,
)

__all__ = [
    "ga_closer_to_image",
    "ga_converges",
    "ga_recall_high_f1_low",
    "ga_takes_minutes",
]


# ------------------------------------------------------------ the genetic algorithm


def _ga(optimizers) -> tuple[list[float], dict]:
    """The paper-fitness GA run: best fitness per generation, and its ``final`` entry.

    The entry's reference scores (``scores["reference"]``: precision, recall and F1
    against the Canny reference) are merged into it. Both are empty when absent.
    """
    if not isinstance(optimizers, dict):
        return [], {}
    best = [
        float(r["best"])
        for r in optimizers.get("records") or []
        if isinstance(r, dict)
        and (r.get("optimizer"), r.get("fitness")) == ("ga", "paper")
        and r.get("best") is not None
    ]
    final = ((optimizers.get("final") or {}).get("paper") or {}).get("ga")
    if not isinstance(final, dict):
        return best, {}
    reference = (final.get("scores") or {}).get("reference") or {}
    return best, {**final, **reference}


def ga_converges(optimizers, *, view: str = "optimizers") -> Check:
    """The GA's best fitness settles between generation 30 and 50."""
    best, _ = _ga(optimizers)
    if not best:
        return no_data("GA records in optimizers.json")
    last = len(best) - 1  # generations after the initial population (generation 0)
    settled = next(g for g, b in enumerate(best) if b >= best[-1] - GA_CONVERGED_WITHIN)
    low, high = GA_GENERATIONS
    gains = [g for g in range(1, len(best)) if best[g] > best[g - 1]]
    numbers = (
        f"best fitness within {GA_CONVERGED_WITHIN:g} of its final {best[-1]:.4f} from "
        f"generation {settled} of {last}; last gain at generation "
        f"{gains[-1] if gains else 0}"
    )
    if last - settled < GA_PLATEAU:  # still improving near the end
        if last < high:
            return no_data(f"the GA still improves at generation {last} ({numbers})")
        return Check(False, numbers + f"; still improving after generation {high}")
    return Check(low <= settled <= high, numbers)


def ga_closer_to_image(optimizers, *, view: str = "optimizers") -> Check:
    """The GA's optimum has a higher cosine to the image than where the search started
    (the best of its initial population); CSM's default setting beside."""
    _, final = _ga(optimizers)
    if final.get("cosine") is None or final.get("initial_cosine") is None:
        return no_data("cosine and initial_cosine of the GA run in optimizers.json")
    cosine, initial = float(final["cosine"]), float(final["initial_cosine"])
    numbers = f"cosine at the optimum {cosine:.4g}, at the start {initial:.4g}"
    if final.get("default_cosine") is not None:
        numbers += f", of CSM's default setting {float(final['default_cosine']):.4g}"
    return Check(cosine > initial, numbers)


def ga_recall_high_f1_low(optimizers, *, view: str = "optimizers") -> Check:
    """At the GA's optimum, recall against the reference is high and F1 low."""
    _, final = _ga(optimizers)
    if "recall" not in final or "f1" not in final:
        return no_data("recall and f1 of the GA optimum in optimizers.json")
    recall, f1 = float(final["recall"]), float(final["f1"])
    ok = recall >= GA_RECALL_HIGH and f1 <= GA_F1_LOW
    return Check(ok, f"recall {recall:.3g}, F1 {f1:.3g} against the reference edges")


def ga_takes_minutes(optimizers, *, view: str = "optimizers") -> Check:
    """Our GA run takes from a minute to 1.5 h, as the paper's does."""
    _, final = _ga(optimizers)
    if "elapsed_s" not in final:
        return no_data("elapsed_s of the GA run in optimizers.json")
    seconds = float(final["elapsed_s"])
    low, high = GA_TIME_RANGE_S
    numbers = f"ours: {seconds:.3g} s"
    if final.get("evaluations"):
        numbers += f" for {int(final['evaluations'])} fitness evaluations"
    return Check(low <= seconds <= high, numbers + "; the paper: several minutes to 1.5 h")
