"""Report section: where CSM should shine, the orientation sweep and the staircase and door
scenes."""

from __future__ import annotations

from .. import figures as F
from .. import tables as T
from ..document import Heading, Paragraph
from .context import Context, ci, label_of, methods_wide, missing, named

__all__ = ["shine"]


def shine(ctx: Context) -> list:
    blocks = [Heading("Where CSM should shine: horizontal and vertical structures")]
    blocks.append(
        Paragraph(
            "The paper recommends CSM when objects consist mainly of horizontal and vertical "
            "elements (stairs, doors, pillars). A rectangle rotated away from the axes should "
            "hurt CSM more than the gradient methods; staircases and doors should favour it."
        )
    )
    rot = T.rotation_summary(ctx.table, bounds=ctx.bounds)
    if rot.empty:
        blocks.append(missing("an orientation sweep (group `orientation`)"))
    else:
        blocks += [
            ctx.add_figure(
                "rotation",
                F.rotation_figure(named(ctx, rot), colors=ctx.colors),
                "F1 against rotation angle per method (default parameters)",
            ),
            ctx.add_table(
                "rotation",
                rot,
                methods_wide(rot[rot["degradation"] == "none"], "sweep_value", ctx),
                "F1 against rotation (clean); columns are metric and angle",
            ),
        ]
    nav = T.navigation_summary(ctx.table, bounds=ctx.bounds)
    if nav.empty:
        blocks.append(missing("staircase/door scenes (group `navigation`)"))
    else:
        wide = nav.assign(
            cell=[ci(m, lo, hi) for m, lo, hi in zip(nav["mean"], nav["lo"], nav["hi"])]
        )
        wide = wide.pivot_table(
            index=["shape", "degradation", "level", "label"],
            columns="metric",
            values="cell",
            aggfunc="first",
            sort=False,
        ).reset_index()
        wide["label"] = [label_of(ctx, lab) for lab in wide["label"]]
        wide["condition"] = [
            "clean" if lv == 0 else f"{d} {lv:g}"
            for d, lv in zip(wide["degradation"], wide["level"])
        ]
        metrics = [
            m for m in ("f1", "tol_precision", "tol_recall", "tol_f1", "iou") if m in wide.columns
        ]
        display = (
            wide[["shape", "condition", "label", *metrics]]
            .rename(
                columns={
                    "label": "method",
                    "f1": "F1 (pixel)",
                    "tol_precision": "precision (1 px)",
                    "tol_recall": "recall (1 px)",
                    "tol_f1": "F1 (1 px)",
                    "iou": "IoU",
                }
            )
            .fillna("\u2014")
        )
        blocks.append(
            ctx.add_table(
                "navigation", nav, display, "Staircase and door: mean [95% interval] over seeds"
            )
        )
    return blocks
