"""Report section: the optimisers of CSM's parameters, from ``optimizers.json``."""

from __future__ import annotations

import numpy as np
import pandas as pd

from bench_common.results.optimizers import OPTIMIZERS_FILE, read_optimizers

from .. import figures as F
from ..document import Heading, Paragraph, fmt_number
from .context import Context, missing

__all__ = ["FITNESS_DEFINITIONS", "optimizers"]


#: What each fitness of ``csm.optimize`` maximises (the names optimizers.json records).
FITNESS_DEFINITIONS = {
    "paper": "the paper's, 0.7 x cosine(contour map, image) + 0.3 x pixel-exact F1 against "
    "Canny's edges with MATLAB's thresholds",
    "truth": "F1 with 1 px tolerance against the ground-truth contour",
}


def _optimizer_settings_text(settings: dict) -> str:
    """The runs' common settings, from the ``settings`` optimizers.json records."""
    if not settings:
        return "The file does not record the settings of the runs."
    size = "x".join(str(v) for v in settings.get("size", []))
    if "shapes" in settings:
        on = (
            f"the mean fitness over the {size} scenes {', '.join(settings['shapes'])} "
            f"with seeds {settings.get('scene_seeds', '?')}"
        )
    else:
        on = f"the {size} image `{settings.get('image', '?')}`"
    budget = settings.get("population", 0) * settings.get("generations", 0)
    return (
        f"Every optimiser ran with the same seed ({settings.get('seed', '?')}) and budget: "
        f"{settings.get('generations', '?')} generations of {settings.get('population', '?')} "
        f"candidates ({budget} fitness evaluations), CSM configurations optimised together: "
        f"{settings.get('configs', '?')}; on {on}."
    )


def _optimizer_table(final: dict, runs: pd.DataFrame) -> pd.DataFrame:
    """One row per run of ``final[fitness][optimizer]``, in the order of the curves: the
    fitness reached, when it was first reached, the time, and the optimum's scores."""
    rows = []
    for fitness, optimizer in dict.fromkeys(zip(runs["fitness"], runs["optimizer"])):
        r = (final.get(fitness) or {}).get(optimizer)
        if not isinstance(r, dict):
            continue
        curve = runs[(runs["optimizer"] == optimizer) & (runs["fitness"] == fitness)]
        reached = curve.loc[curve["best_fitness"] >= r.get("best", np.inf), "evaluations"]
        row = {
            "fitness": fitness,
            "optimizer": optimizer,
            "best fitness": r.get("best"),
            "evaluations": r.get("evaluations"),
            "best first reached at": int(reached.min()) if len(reached) else None,
            "time (s)": r.get("elapsed_s"),
            "cosine to the image": r.get("cosine"),
        }
        for target, name in (
            ("truth", "vs truth"),
            ("truth_tolerance_1px", "vs truth (1 px)"),
            ("reference", "vs Canny"),
        ):
            scores = (r.get("scores") or {}).get(target)
            if scores:
                row.update({f"{m} {name}": scores[m] for m in ("precision", "recall", "f1")})
        rows.append(row)
    return pd.DataFrame(rows)


def optimizers(ctx: Context) -> list:
    blocks = [Heading("Optimizers of the CSM parameters")]
    path = ctx.results_dir / OPTIMIZERS_FILE
    if not path.is_file():
        return blocks + [
            missing(
                "`optimizers.json` (GA vs random search vs differential evolution: a profile's "
                "`[optimizers]` section, or `csm-bench optimize --compare`)"
            )
        ]
    # Written by benchmarks.studies.optimizer_comparison (the runner and `optimize --compare`).
    data = read_optimizers(path)
    runs = pd.DataFrame(data.get("records", [])).rename(columns={"best": "best_fitness"})
    need = {"optimizer", "fitness", "evaluations", "best_fitness"}
    if not need <= set(runs.columns):
        return blocks + [missing(f"columns {sorted(need - set(runs.columns))} in optimizers.json")]
    final = data.get("final")
    fitnesses = list(dict.fromkeys(runs["fitness"]))
    blocks += [
        Paragraph(
            "Best fitness found so far against the number of fitness evaluations, for each "
            "optimiser of `csm.optimize` (the paper's genetic algorithm, differential "
            "evolution, uniform random search) and each fitness: "
            + "; ".join(f"`{f}`: {FITNESS_DEFINITIONS.get(f, 'as recorded')}" for f in fitnesses)
            + ". "
            + _optimizer_settings_text(data.get("settings", {}))
        ),
        ctx.add_figure(
            "optimizers",
            F.optimizers_figure(runs),
            "Best fitness against evaluations per optimizer, one panel per fitness",
        ),
    ]
    table = _optimizer_table(final, runs) if isinstance(final, dict) else pd.DataFrame()
    if not table.empty:
        defaults = {
            r.get("default_cosine") for by_opt in final.values() for r in (by_opt or {}).values()
        }
        default = (
            f" CSM's default setting has a cosine of {fmt_number(defaults.pop())} on them."
            if len(defaults) == 1 and None not in defaults
            else ""
        )
        blocks += [
            Paragraph(
                "The optimum of each run scored on the same scenes: its cosine with the "
                "image (mean), precision, recall and F1 pixel-exact against the ground truth "
                "and against Canny's edges, and with 1 px tolerance against the ground truth."
                + default
                + " Times are wall times on the machine in the Provenance section."
            ),
            ctx.add_table(
                "optimizers",
                table,
                table.fillna("\u2014"),
                "Each optimiser's best fitness, when it first reached it, and its optimum's scores",
            ),
        ]
    return blocks
