"""Report section: the paper's claims checklist (:mod:`reports.claims`), run on the results
and on the cross-method Jaccard of the saved maps."""

from __future__ import annotations

import numpy as np
import pandas as pd

from bench_common.results.maps import MAPS_DIR, map_folder, read_map
from bench_common.results.optimizers import OPTIMIZERS_FILE, read_optimizers

from ..claims import CROSS_JACCARD, evaluate_claims, tally
from ..claims import VIEWS as CLAIM_VIEWS
from ..document import Heading, Paragraph
from ..paper import paper_as_results
from .context import Context

__all__ = ["claims_checklist"]


def _with_cross_jaccard(ctx: Context) -> pd.DataFrame:
    """The table with ``cross_jaccard_<label>`` columns on the rows whose maps were saved
    (the default protocol's first evaluation seed): each row's Jaccard with that label's
    map of the same case, read back from ``maps/``. Other rows get NaN."""
    table = ctx.table.copy()
    if not (ctx.results_dir / MAPS_DIR).is_dir():
        return table
    keys = ["group", "shape", "sweep", "sweep_value", "degradation", "level"]
    first_seed = table["seed"].min()
    saved = table[(table["protocol"] == "default") & (table["seed"] == first_seed)]
    columns = {f"{CROSS_JACCARD}{label}": np.full(len(table), np.nan) for label in ctx.labels}
    position = {index: i for i, index in enumerate(table.index)}
    for case, rows in saved.groupby(keys, sort=False):
        group, shape, sweep, sweep_value, degradation, level = case
        folder = map_folder(
            ctx.results_dir / MAPS_DIR,
            group=group,
            shape=shape,
            sweep=sweep,
            sweep_value=sweep_value,
            degradation=degradation,
            level=level,
        )
        maps = {}
        for label in ctx.labels:
            image = read_map(folder / f"{label}.png")
            if image is not None:
                maps[label] = image > 127
        for index, label in zip(rows.index, rows["label"], strict=True):
            if label not in maps:
                continue
            for other, other_map in maps.items():
                union = np.count_nonzero(maps[label] | other_map)
                both = np.count_nonzero(maps[label] & other_map)
                # Both empty agree perfectly, as the jaccard metric rules.
                columns[f"{CROSS_JACCARD}{other}"][position[index]] = both / union if union else 1.0
    return table.assign(**columns)


def claims_checklist(ctx: Context) -> list:
    path = ctx.results_dir / OPTIMIZERS_FILE
    optimizers = read_optimizers(path) if path.is_file() else None
    frame = evaluate_claims(
        _with_cross_jaccard(ctx), paper=paper_as_results(ctx.paper), optimizers=optimizers
    )
    columns = ["kind", "claim", "lines", "test", "verdict", "protocols", "numbers", "paper_table"]
    display = frame[columns].rename(
        columns={"lines": "paper line", "paper_table": "paper's Table 1"}
    )
    counts = tally(frame)
    views = "; ".join(f"{name}: {text}" for name, text in CLAIM_VIEWS.items())
    return [
        Heading("Claims checklist"),
        Paragraph(
            "One row per claim the paper makes, in our words, with the lines of the paper's "
            "text where it makes it and the test that decides it. Each test runs under each "
            f"protocol it applies to ({views}). The verdict counts the protocols with data: "
            '"reproduced" under every one, "partly reproduced" under some, "not reproduced" '
            "under none. The last column applies the same test to the paper's own Table 1 "
            '("n/a" where Table 1 lacks the data). Rows of kind "observation" are facts of '
            "Table 1, or our hypotheses about it, that the text does not state; the tally "
            f"leaves them out. Tally of {sum(counts.values())} claims: "
            + ", ".join(f"{n} {verdict}" for verdict, n in counts.items())
            + "."
        ),
        ctx.add_table("claims", frame, display, "The paper's claims as checks"),
    ]
