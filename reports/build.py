"""Build the report of a results directory: Markdown, self-contained HTML, CSV tables.

:func:`build_report` reads what :func:`benchmarks.runner.run_profile` wrote (and the
optional ``timing.json`` and ``optimizers.json``) and runs no detector. Each section
is a function of the loaded results returning report blocks; a section whose data the
profile did not produce says so instead of failing.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from bench_common.atomic import atomic_write_bytes, atomic_write_csv, atomic_write_text
from benchmarks import timing
from benchmarks.runner import CASE_COLUMNS, read_results

from . import figures as F
from . import tables as T
from .claims import CROSS_JACCARD, ONE_SIDED_F1, ONE_SIDED_RECALL, evaluate_claims, tally
from .claims import VIEWS as CLAIM_VIEWS
from .common import display_name as _display_name
from .common import read_map as _read_map
from .document import Bullets, Figure, Heading, Paragraph, Table, fmt_number, render_markdown
from .html import render_html
from .navigation import navigation_tuned
from .paper import CITATION, PAPER_SHAPES, load_paper_table1, paper_as_results
from .table1c import table1c
from .wearable import wearable

__all__ = ["REQUIRED_COLUMNS", "SECTIONS", "build_report", "load_results"]

#: Columns without which no report can be built; other metric columns are optional
#: (the sections needing them say they are missing).
REQUIRED_COLUMNS = [*CASE_COLUMNS, "precision", "recall", "f1", "iou", "time_s"]

INTERVAL_NOTE = (
    "Intervals are two-sided 95% Student-t intervals over the evaluation seeds "
    "(mean +- t(0.975, n-1) sd / sqrt(n)), clipped to the metric's range; none with a "
    "single seed. With few seeds they are wide: that is the honest uncertainty."
)


def load_results(results_dir) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """The results of ``results_dir``, checked: ``(table, tuning, metadata)``.

    Raises
    ------
    ValueError
        Not a results directory, an empty ``results.csv``, or required columns missing;
        a ``results.csv`` that is not the table ``metadata.json`` records, or a
        ``metadata.json`` a report cannot read (see :func:`benchmarks.runner.read_results`).
    """
    path = Path(results_dir)
    if not path.is_dir():
        raise ValueError(f"Not a results directory (no such directory): {str(path)!r}")
    try:
        table, tuning, metadata = read_results(path)
    except pd.errors.EmptyDataError:
        raise ValueError(f"Empty results table: {str(path / 'results.csv')!r}") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in table.columns]
    if missing:
        raise ValueError(f"results.csv in {str(path)!r} lacks columns: {', '.join(missing)}")
    if table.empty:
        raise ValueError(f"Empty results table: {str(path / 'results.csv')!r}")
    return table, tuning, metadata


@dataclass
class _Context:
    """The loaded results and the files written so far."""

    table: pd.DataFrame
    tuning: pd.DataFrame
    metadata: dict
    results_dir: Path
    out: Path
    paper: pd.DataFrame
    labels: list[str]
    colors: dict  # display name -> colour
    figures: list[Path] = field(default_factory=list)
    tables: list[Path] = field(default_factory=list)

    @property
    def profile(self) -> dict:
        return self.metadata.get("profile", {})

    @property
    def provenance(self) -> dict:
        return self.metadata.get("provenance", {})

    def write_csv(self, name: str, numbers: pd.DataFrame) -> str:
        """Write ``tables/<name>.csv``; return its path relative to the report."""
        path = self.out / "tables" / f"{name}.csv"
        atomic_write_csv(path, numbers)
        self.tables.append(path)
        return f"tables/{name}.csv"

    def add_table(
        self, name: str, numbers: pd.DataFrame, display: pd.DataFrame, caption: str
    ) -> Table:
        return Table(display, caption, csv=self.write_csv(name, numbers))

    def add_figure(self, name: str, fig, caption: str) -> Figure:
        data = F.png_bytes(fig)
        path = self.out / "figures" / f"{name}.png"
        atomic_write_bytes(path, data)
        self.figures.append(path)
        return Figure(f"figures/{name}.png", caption, data)


# ---------------------------------------------------------------- cell formatting


def _vs(ours, paper) -> str:
    """Our value beside the paper's and the difference."""
    if paper is None or not np.isfinite(paper):
        return fmt_number(ours)
    return f"{fmt_number(ours)} (paper {fmt_number(paper)}, \u0394 {ours - paper:+.4f})"


def _ci(mean, lo, hi) -> str:
    if not np.isfinite(lo):
        return fmt_number(mean)
    return f"{fmt_number(mean, digits=3)} [{lo:.3f}, {hi:.3f}]"


def _label_of(ctx: _Context, label: str) -> str:
    return _display_name(ctx.metadata, label)


def _named(ctx: _Context, frame: pd.DataFrame) -> pd.DataFrame:
    """``frame`` with display names in ``label`` (for figure legends)."""
    return frame.assign(label=[_label_of(ctx, lab) for lab in frame["label"]])


def _missing(what: str) -> Paragraph:
    return Paragraph(f"Not in this results directory: {what}.")


# ---------------------------------------------------------------- sections


def _intro(ctx: _Context) -> list:
    prof, prov = ctx.profile, ctx.provenance
    size = prof.get("size", ["?", "?"])
    return [
        Heading("csm-bench report: the combined submatrix method against Sobel, Canny and HED", 1),
        Paragraph(
            f"Built from the profile `{prof.get('name', 'unknown')}`"
            + (f" ({prof['description']})" if prof.get("description") else "")
            + f": {size[0]}x{size[1]} scenes, "
            f"evaluation seeds {prof.get('seeds', '?')}, tuning seeds "
            f"{prof.get('tuning_seeds', '?')}, {len(ctx.table)} result rows, run on "
            f"{prov.get('date', 'an unknown date')}."
            + (
                " The `quick` profile is a CI-sized smoke grid; quote the `full` profile's numbers."
                if prof.get("source") == "'quick' (shipped)"
                else ""
            )
        ),
        Paragraph(
            f"Paper: {CITATION}. Its learned model is a YOLO-like network; ours is HED "
            "(Xie & Tu 2015) run with ONNX Runtime, labelled `hed`, and compared with the "
            'paper\'s "YOLO" row.'
        ),
    ]


def _num(value) -> str:
    """A generator parameter for the text: pixels to 0.1, other numbers as they are."""
    return f"{round(value, 1):g}" if isinstance(value, float) else str(value)


def _drawn_text(name: str, draw: dict, group: dict) -> str:
    """One drawn parameter of a generator, or what the profile's group does with it."""
    sweep = group.get("sweep") or {}
    if name in sweep:
        return f"{name} swept over {sweep[name]} by the profile"
    if name in group.get("params", {}):
        return f"{name} = {group['params'][name]!r}, fixed by the profile"
    unit = draw.get("unit", "")
    unit = "\u00b0" if unit == "degrees" else f" {unit}"
    if "range" in draw:
        return f"{name} {_num(draw['range'][0])}-{_num(draw['range'][1])}{unit}"
    low, high = draw.get("fraction", [np.nan, np.nan])
    of = str(draw.get("of", "?")).replace("_", " ")
    return f"{name} {low:.3g}-{high:.3g} x the {of}"


def _street_text(entry: dict) -> Paragraph | None:
    """The camera, materials and light of a group of obstacle scenes, as recorded."""
    shape = next((s for s in entry.get("shapes", {}).values() if s.get("camera")), None)
    if shape is None:
        return None
    cam, light = shape["camera"], shape.get("lighting", {})
    width = (entry.get("size") or [0, 0])[1]
    focal = width / 2 / np.tan(np.radians(cam["hfov"]) / 2) if width else float("nan")
    materials = ", ".join(
        f"{k} {m['reflectance']:g} ({m.get('description', '')})"
        for k, m in shape.get("materials", {}).items()
    )
    sun = light.get("sun_default", {})
    return Paragraph(
        f"A pinhole camera {cam['height']:g} m above the ground, pitched {cam['pitch']:g}\u00b0 "
        f"down, roll {cam.get('roll', 0):g}\u00b0, {cam['hfov']:g}\u00b0 wide: a focal length "
        f"of {focal:.0f} px at {width} px wide. Surfaces and their reflectances: {materials}. "
        f"Light: {light.get('ambient', '?')} of it from the sky on a level surface "
        f"({light.get('ambient_by_orientation', 'the same on every surface')}; shadows "
        "included), "
        f"{light.get('direct', '?')} from the sun; a reflectance of "
        f"{light.get('white_reflectance', '?')} fully lit is white; the sun "
        f"{sun.get('elevation', '?')}\u00b0 high "
        f"at azimuth {sun.get('azimuth', '?')}\u00b0 unless the profile sets it, casting "
        "shadows. A critical part's pixels are those of the contour within "
        f"{shape.get('part_tolerance_px', '?')} px of its projected polyline."
    )


def _obstacle_text(name: str, shape: dict, group: dict) -> str:
    """An obstacle's description and parameters (the profile's, else the defaults)."""
    given = group.get("params", {})
    values = []
    for key, p in shape.get("params", {}).items():
        value = given.get(key, p.get("default"))
        source = "the profile's" if key in given else "default"
        values.append(f"{key} {value!r} ({p.get('description', '')}; {source})")
    description = shape.get("description", "").rstrip(".")
    return f"`{name}`: {description}; " + ", ".join(values) + "."


def _shape_text(name: str, shape: dict, group: dict) -> str:
    """A generator's description from the parameters the run recorded."""
    if shape.get("camera"):
        return _obstacle_text(name, shape, group)
    levels = ", ".join(f"{k} {v}" for k, v in shape.get("gray_levels", {}).items())
    drawn = [_drawn_text(k, d, group) for k, d in shape.get("drawn", {}).items()]
    description = shape.get("description", "").rstrip(".")
    parts = [f"`{name}`: {description}", f"gray levels fixed ({levels})"]
    if drawn:
        parts.append("drawn uniformly from the seed: " + ", ".join(drawn))
    steps = shape.get("steps")
    if steps:
        low, high = steps.get("range", ["?", "?"])
        parts.append(
            f"steps {low}-{high} (at most one per {steps.get('at_most_one_per_rows', '?')} rows)"
        )
    position = shape.get("position")
    if position:
        parts.append(
            f"centre {position.get('rule', 'drawn')}: x in {position.get('x')}, "
            f"y in {position.get('y')}"
        )
    fixed = {k: v for k, v in shape.get("fixed", {}).items() if k not in group.get("params", {})}
    if fixed:
        parts.append("fixed: " + ", ".join(f"{k} = {v!r}" for k, v in fixed.items()))
    return "; ".join(parts) + "."


def _one_sided_text(name: str, entry: dict) -> list:
    """The cap that ``inner4`` puts on a 1-px detector's recall in multi-region scenes."""
    shapes = [s for s in entry.get("shapes", {}) if s in ONE_SIDED_RECALL]
    if entry.get("contour", {}).get("name") != "inner4" or not shapes:
        return []
    caps = " and ".join(
        f"{ONE_SIDED_RECALL[s]:.2f} on the {s} (F1 about {ONE_SIDED_F1[s]:.2f})" for s in shapes
    )
    return [
        Paragraph(
            f"In group `{name}` several regions meet ({', '.join(shapes)}), and under "
            "`inner4` both sides of every internal boundary are truth pixels, while "
            "against the ground only the object side is. A thin detector that marks each "
            "step on one side only is therefore capped: with one-to-one matching its 1-px "
            "recall is about that of the truth's one-sided version (each internal boundary "
            f"on one side, `synthetic.one_sided_contour`): {caps}, at full precision, "
            "measured on seeds 0-2 at 256 x 256 (other seeds and sizes differ by a few "
            "thousandths). A detector marking both sides, or a thicker line, is not capped."
        )
    ]


def _scenes(ctx: _Context) -> list:
    blocks = [Heading("Scenes")]
    described = ctx.metadata.get("scenes")
    if not described:
        return blocks + [_missing("the scene generators' parameters (`scenes` in metadata.json)")]
    groups = {g.get("group"): g for g in ctx.profile.get("scenes", [])}
    order = [g for g in groups if g in described] + [g for g in described if g not in groups]
    blocks.append(
        Paragraph(
            "Every scene is drawn by `synthetic.make_scene` from its seed, one per evaluation "
            "seed; the parameters below are the generators' own, as the run recorded them. "
            "Degradations are applied to the drawn image; the ground truth is exact from the "
            "geometry."
        )
    )
    for name in order:
        entry, group = described[name], groups.get(name, {})
        contour = entry.get("contour", {})
        size = "x".join(str(v) for v in entry.get("size", []))
        blocks.append(
            Paragraph(
                f"Group `{name}`, {size} images. Ground truth `{contour.get('name', '?')}`: "
                f"{contour.get('definition', 'not recorded')}."
            )
        )
        street = _street_text(entry)
        if street is not None:
            blocks.append(street)
        shapes = entry.get("shapes", {})
        blocks.append(Bullets(tuple(_shape_text(k, v, group) for k, v in shapes.items())))
        blocks += _one_sided_text(name, entry)
    return blocks


#: How the defaults of the shipped methods were chosen (baselines/presets/README.md).
_DEFAULTS_CHOSEN = (
    "MATLAB-parity thresholds for Sobel and Canny, CSM's and SM's from the paper's own GA "
    "and fitness on images no profile evaluates, HED at its decision boundary"
)


def _chosen_text(ctx: _Context, labels) -> str:
    """How the parameters of the rows ``labels`` were chosen, from ``metadata.json``'s
    methods: the defaults, what the profile sets otherwise, and what was tuned on ground
    truth (a sentence continuing "each method with its profile parameters")."""
    methods = ctx.metadata.get("methods", {})
    labels = list(dict.fromkeys(labels))
    where = "(how each was chosen: the Methods table under Provenance)"
    overrides = [
        f"`{lab}` "
        + ", ".join(f"{k}={json.dumps(v)}" for k, v in methods[lab]["overrides"].items())
        for lab in labels
        if methods.get(lab, {}).get("overrides")
    ]
    truth = [f"`{lab}`" for lab in labels if methods.get(lab, {}).get("tuned_on_ground_truth")]
    if not overrides and not truth:
        return f", none chosen on ground truth: {_DEFAULTS_CHOSEN} {where}."
    text = f" {where}. The defaults were chosen without ground truth ({_DEFAULTS_CHOSEN})"
    if overrides:
        text += "; the profile sets otherwise " + "; ".join(overrides)
    if truth:
        return text + (
            f". Chosen on ground truth: {', '.join(truth)} (tuned on ground truth, see its "
            "Methods row), so this table does not put every method on the same footing."
        )
    return text + "; none of them was chosen on ground truth."


def _table1_paper(ctx: _Context) -> list:
    blocks = [Heading("Table 1 (a): the paper's protocol")]
    frame = T.table1_paper(ctx.table, ctx.paper, ctx.labels)
    if frame.empty:
        return blocks + [
            _missing(f"clean default-protocol rows of the shapes group ({', '.join(PAPER_SHAPES)})")
        ]
    display = pd.DataFrame(
        {
            "shape": frame["shape"],
            "method": [_label_of(ctx, lab) for lab in frame["label"]],
            "paper row": frame["paper_method"],
            **{
                name: [_vs(o, p) for o, p in zip(frame[m], frame[f"{m}_paper"])]
                for m, name in (
                    ("precision", "precision"),
                    ("recall", "recall"),
                    ("f1", "F1"),
                    ("iou", "IoU"),
                )
            },
            "time (s)": [
                f"{fmt_number(o)} (paper {fmt_number(p)})" if np.isfinite(p) else fmt_number(o)
                for o, p in zip(frame["time_s"], frame["time_s_paper"])
            ],
        }
    )
    blocks += [
        Paragraph(
            "Pixel-exact matching (a detected pixel counts only on a ground-truth contour "
            "pixel), one clean scene per shape (the first evaluation seed), each method with "
            f"its profile parameters{_chosen_text(ctx, frame['label'])} \u0394 = "
            "ours minus the paper's. Times are ours on this machine and the paper's on its "
            "own; compare ratios, not seconds."
        ),
        ctx.add_table(
            "table1_paper_protocol",
            frame,
            display,
            "Table 1 under the paper's protocol: ours (paper, difference)",
        ),
    ]
    return blocks


def _condition_text(degradation: str, level: float) -> str:
    return "clean" if degradation == "none" or level == 0 else f"{degradation} {level:g}"


def _tuned_setting(tuned: dict, label: str, *, group: str = "shapes") -> str:
    """The parameters a tuned method uses on the clean scenes of ``group`` (JSON), or ""."""
    for record in tuned.get(label, {}).get("chosen", []):
        if record["group"] == group and record["degradation"] == "none":
            return json.dumps(record["params"], sort_keys=True)
    return ""


def _tuning_text(ctx: _Context) -> str:
    """What the tuned protocol tuned on what, from metadata.json's ``tuning``."""
    tuning = ctx.metadata.get("tuning")
    if not tuning:
        return "Each method's parameters tuned on the tuning seeds (highest mean tolerance F1). "
    groups = ", ".join(f"`{g}`" for g in tuning["groups"])
    return (
        f"Every tuned method ({', '.join(tuning['methods'])}) scored the same budget of "
        f"{tuning['budget']} parameter settings, its own defaults first, on the same tuning "
        f"cases (tuning seeds {tuning['seeds']}, never evaluated). Per scene family "
        f"({groups}) and per condition (clean, and each degradation level on its own) the "
        "setting with the highest mean tolerance F1 on that family's tuning cases of that "
        "condition is kept, ties to the method's own, and scores that family and condition "
        "on the evaluation seeds. "
        + _space_text(ctx)
        + "This table: the clean shapes, each method under its setting chosen on the clean "
        "tuning shapes (column `tuned`). "
    )


def _leaves(value, path: str = ""):
    """(path, value) of every leaf of a setting: ``configs.m``, ``threshold_scale``."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _leaves(item, f"{path}.{key}" if path else key)
    elif isinstance(value, list):
        for item in value:
            yield from _leaves(item, path)
    else:
        yield path, value


def _span(values: list) -> str:
    """A parameter's values over a tuning space: other values listed, numbers as a range."""
    numeric = [isinstance(v, (int, float)) and not isinstance(v, bool) for v in values]
    numbers = [float(v) for v, n in zip(values, numeric) if n]
    words = list(dict.fromkeys(json.dumps(v) for v, n in zip(values, numeric) if not n))
    if numbers:
        low, high = min(numbers), max(numbers)
        words.append(f"{low:.4g}" + (f" to {high:.4g}" if high > low else ""))
    return " or ".join(words)


def _space_text(ctx: _Context) -> str:
    """How wide each method's tuning space is: the range of every parameter over the
    settings tuning.csv records (its own setting included)."""
    if ctx.tuning.empty or not {"label", "setting", "params"} <= set(ctx.tuning.columns):
        return ""
    parts = []
    for label, rows in ctx.tuning.groupby("label", sort=False):
        ranges: dict[str, list] = {}
        for params in rows.drop_duplicates("setting")["params"]:
            for path, value in _leaves(json.loads(params)):
                ranges.setdefault(path, []).append(value)
        spans = ", ".join(f"{path} {_span(v)}" for path, v in ranges.items())
        count = rows["setting"].nunique()
        parts.append(f"{_label_of(ctx, label)}, {count} settings: {spans or 'no parameters'}")
    return "Each method's tuning space (its parameters' ranges over the settings): " + (
        "; ".join(parts) + ". "
    )


#: A tuned setting below the defaults by more than this (tolerance F1) is named.
BELOW_DEFAULTS = 0.01


def _tuned_below_defaults(ctx: _Context) -> str:
    """The clean shapes where a method's tuned setting scores below its defaults on the
    evaluation seeds: the tuning seeds can prefer a setting by less than the spread
    between seeds, and the table should not hide it."""
    keys = ["shape", "label"]
    if "tol_f1" not in ctx.table.columns:
        return ""
    means = {
        protocol: T.clean_rows(ctx.table, protocol=protocol, groups=["shapes"])
        .groupby(keys)["tol_f1"]
        .mean()
        for protocol in ("default", "tuned")
    }
    both = pd.concat(means, axis=1).dropna()
    below = both[both["tuned"] < both["default"] - BELOW_DEFAULTS]
    if below.empty:
        return ""
    listed = "; ".join(
        f"{_label_of(ctx, label)} on the {shape}: {r['tuned']:.3f} tuned against "
        f"{r['default']:.3f} at its defaults"
        for (shape, label), r in below.iterrows()
    )
    return (
        f" Tuned is below the defaults by more than {BELOW_DEFAULTS:g} in {len(below)} of "
        f"{len(both)} (shape, method) pairs: {listed}. The rule keeps the best mean on the "
        "tuning seeds, which need not be the best on the evaluation seeds; the tuning "
        "table of the Provenance section gives the chosen setting's tuning F1 beside the "
        "defaults' (own)."
    )


def _table1_fair(ctx: _Context) -> list:
    blocks = [Heading("Table 1 (b): a fair protocol")]
    frame = T.table1_fair(ctx.table, ctx.paper, ctx.labels)
    if frame.empty:
        return blocks + [
            _missing(
                "tuned-protocol rows of the shapes group (methods marked `tune` in the profile)"
            )
        ]
    tuned = ctx.metadata.get("tuned", {})
    display = pd.DataFrame(
        {
            "shape": frame["shape"],
            "method": [_label_of(ctx, lab) for lab in frame["label"]],
            "paper row": frame["paper_method"],
            "seeds": frame["n"],
            "tuned": [_tuned_setting(tuned, lab) for lab in frame["label"]],
            **{
                name: [
                    f"{_ci(r[m], r[f'{m}_lo'], r[f'{m}_hi'])} (paper "
                    f"{fmt_number(r[f'{m}_paper'])}, \u0394 {r[f'{m}_diff']:+.4f})"
                    if np.isfinite(r[f"{m}_paper"])
                    else _ci(r[m], r[f"{m}_lo"], r[f"{m}_hi"])
                    for _, r in frame.iterrows()
                ]
                for m, name in (
                    ("tol_precision", "precision (1 px)"),
                    ("tol_recall", "recall (1 px)"),
                    ("tol_f1", "F1 (1 px)"),
                )
                if m in frame.columns
            },
        }
    )
    untuned = [lab for lab in ctx.labels if lab not in set(frame["label"])]
    blocks += [
        Paragraph(
            f"Tolerance matching (one-to-one, within {ctx.profile.get('max_dist', 1.0):g} px). "
            + _tuning_text(ctx)
            + INTERVAL_NOTE
            + " The paper's values are pixel-exact, at its own parameters, on its own scenes: "
            "the difference from them mixes the 1-px tolerance, the tuning and the scenes, "
            "and isolates none of them. Against Table 1 (a) (pixel-exact, default "
            "parameters, the same scene generator, its first evaluation seed) the change is "
            "the tolerance, the tuning and the mean over every evaluation seed together."
            + _tuned_below_defaults(ctx)
        ),
        ctx.add_table(
            "table1_fair_protocol",
            frame,
            display,
            "Table 1 under the fair protocol: mean [95% interval] (paper, difference)",
        ),
    ]
    needed = {"label", "group", "level", "setting", "tol_f1"}
    if not ctx.tuning.empty and needed <= set(ctx.tuning.columns):
        # The clean tuning shapes, the cases behind this table's settings; x is the
        # setting's index in the method's tuning space (a setting may set several
        # parameters: CSM's sizes and threshold, Canny's two thresholds).
        clean = ctx.tuning[(ctx.tuning["group"] == "shapes") & (ctx.tuning["level"] == 0)]
        sweep = clean.assign(param="setting (0: its own)", value=clean["setting"])
        chosen = {
            _label_of(ctx, lab): {"value": r["setting"]}
            for lab, t in tuned.items()
            for r in t.get("chosen", [])
            if r["group"] == "shapes" and r["degradation"] == "none"
        }
        if not sweep.empty:
            blocks.append(
                ctx.add_figure(
                    "tuning",
                    F.tuning_figure(_named(ctx, sweep), chosen, colors=ctx.colors),
                    "The tuning sweep on the clean tuning shapes: mean tolerance F1 of each "
                    "setting of a method's tuning space (0: its own); dashed = the setting "
                    "chosen (parameters in the Provenance section)",
                )
            )
    if untuned:
        blocks.append(Paragraph(f"Not tuned in this profile (absent above): {', '.join(untuned)}."))
    return blocks


def _with_cross_jaccard(ctx: _Context) -> pd.DataFrame:
    """The table with ``cross_jaccard_<label>`` columns on the rows whose maps were saved
    (the default protocol's first evaluation seed): each row's Jaccard with that label's
    map of the same case, read back from ``maps/``. Other rows get NaN."""
    table = ctx.table.copy()
    if not (ctx.results_dir / "maps").is_dir():
        return table
    keys = ["group", "shape", "sweep", "sweep_value", "degradation", "level"]
    first_seed = table["seed"].min()
    saved = table[(table["protocol"] == "default") & (table["seed"] == first_seed)]
    columns = {f"{CROSS_JACCARD}{label}": np.full(len(table), np.nan) for label in ctx.labels}
    position = {index: i for i, index in enumerate(table.index)}
    for case, rows in saved.groupby(keys, sort=False):
        group, shape, sweep, sweep_value, degradation, level = case
        folder = (
            ctx.results_dir
            / "maps"
            / group
            / f"{shape}_{sweep}{sweep_value:g}_{degradation}{level:g}"
        )
        maps = {}
        for label in ctx.labels:
            image = _read_map(folder / f"{label}.png")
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


def _claims(ctx: _Context) -> list:
    path = ctx.results_dir / "optimizers.json"
    optimizers = json.loads(path.read_text()) if path.is_file() else None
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


def _degradation_unit(ctx: _Context, name: str) -> str:
    """The unit the run recorded for degradation ``name`` ("" if it recorded none)."""
    return ctx.metadata.get("degradations", {}).get(name, {}).get("unit", "")


def _robustness(ctx: _Context) -> list:
    blocks = [Heading("Robustness to degradations (Figure 14)")]
    summary = T.robustness_summary(ctx.table)
    if summary.empty:
        return blocks + [_missing("degraded scenes of the shapes group")]
    blocks.append(
        Paragraph(
            "F1 and IoU (default parameters, pixel-exact, as the paper's Figure 14) and F1 with "
            "1-px tolerance under the setting tuned per scene family and per degradation "
            "level (each method's tuning space: CSM's block sizes with its thresholds, the "
            "others' thresholds), against the level of each degradation; one panel per shape, "
            "one line per method, the band is the 95% t-interval over seeds."
        )
    )
    csv = ctx.write_csv("robustness", summary)  # too long to print: CSV only
    blocks.append(Paragraph(f"Every point of the curves (mean, interval, n): `{csv}`."))
    for deg in dict.fromkeys(summary["degradation"]):
        fig = F.robustness_figure(
            _named(ctx, summary),
            degradation=deg,
            unit=_degradation_unit(ctx, deg),
            colors=ctx.colors,
        )
        blocks.append(
            ctx.add_figure(f"robustness_{deg}", fig, f"F1 and IoU against {deg} level, per shape")
        )
    if not {"salt_pepper", "blur"} & set(summary["degradation"]):
        blocks.append(Paragraph("No salt-and-pepper or blur levels in this profile."))
    return blocks


def _wide(summary: pd.DataFrame, index: str, ctx) -> pd.DataFrame:
    """Methods as rows, ``metric`` x ``index`` as columns, mean [interval] cells."""
    cells = summary.assign(
        cell=[_ci(m, lo, hi) for m, lo, hi in zip(summary["mean"], summary["lo"], summary["hi"])]
    )
    wide = cells.pivot_table(
        index="label", columns=["metric", index], values="cell", aggfunc="first", sort=False
    )
    wide.columns = [f"{m} {v if isinstance(v, str) else format(v, 'g')}" for m, v in wide.columns]
    wide = wide.reindex([lab for lab in ctx.labels if lab in wide.index])
    wide.insert(0, "method", [_label_of(ctx, lab) for lab in wide.index])
    return wide.reset_index(drop=True).fillna("\u2014")


def _similarity(ctx: _Context) -> list:
    blocks = [Heading("Similarity to the image and to the reference edges (Figures 10-11)")]
    summary = T.similarity_summary(ctx.table)
    if summary.empty:
        return blocks + [_missing("cosine, angle_deg and jaccard columns on clean scenes")]
    blocks += [
        Paragraph(
            "Cosine similarity and angle between the binary contour matrix and the original "
            "image (the paper's Figures 10-11), and Jaccard similarity with the reference "
            "edges; our reference is the exact ground-truth contour (the paper used Canny's "
            "contours of a staircase photograph). Default parameters, clean scenes, mean over "
            "seeds with 95% intervals."
        ),
        ctx.add_table(
            "similarity",
            summary,
            _wide(summary, "shape", ctx),
            "Cosine, angle (degrees) and Jaccard per method and scene",
        ),
        ctx.add_figure(
            "similarity",
            F.bars_figure(
                _named(ctx, summary), metrics=["cosine", "angle_deg", "jaccard"], colors=ctx.colors
            ),
            "Cosine similarity, angle and Jaccard per scene and method",
        ),
    ]
    return blocks


def _prf(ctx: _Context) -> list:
    blocks = [Heading("Precision, recall and F1 per shape (Figure 13)")]
    frame = T.table1_paper(ctx.table, ctx.paper, ctx.labels)
    if frame.empty:
        return blocks + [_missing("clean default-protocol rows of the shapes group")]
    blocks += [
        Paragraph("The paper's protocol (as Table 1 (a)); crosses mark the paper's values."),
        ctx.add_figure(
            "prf_per_shape",
            F.prf_figure(_named(ctx, frame), colors=ctx.colors),
            "Precision, recall and F1 per shape and method (pixel-exact)",
        ),
    ]
    return blocks


def _spread(values, k=3):
    """Up to ``k`` values: the first, the last and one in the middle."""
    values = sorted(dict.fromkeys(values))
    if len(values) <= k:
        return values
    idx = np.unique(np.linspace(0, len(values) - 1, k).round().astype(int))
    return [values[i] for i in idx]


def _map_rows(ctx: _Context, rows: pd.DataFrame, *, vary: str):
    """The grid rows (title, cells) of the maps of ``rows``' cases, varying ``vary``."""
    grid = []
    for case in rows.drop_duplicates(
        ["shape", "sweep", "sweep_value", "degradation", "level"]
    ).itertuples(index=False):
        folder = (
            ctx.results_dir
            / "maps"
            / case.group
            / f"{case.shape}_{case.sweep}{case.sweep_value:g}_{case.degradation}"
            f"{case.level:g}"
        )
        if not folder.is_dir():
            continue
        if vary == "level":
            title = "clean" if case.level == 0 else f"{case.degradation} {case.level:g}"
        else:
            title = f"{case.sweep} {case.sweep_value:g}"
        cells = [
            ("image", _read_map(folder / "image.png")),
            ("ground truth", _read_map(folder / "truth.png")),
        ]
        cells += [(_label_of(ctx, lab), _read_map(folder / f"{lab}.png")) for lab in ctx.labels]
        grid.append((f"{case.shape}\n{title}", cells))
    return grid


def _maps(ctx: _Context) -> list:
    blocks = [Heading("Contour maps (Figure 12)")]
    if not (ctx.results_dir / "maps").is_dir():
        return blocks + [_missing("example contour maps (`maps/`; the run used --no-maps)")]
    blocks.append(
        Paragraph(
            "The first evaluation seed: image, ground-truth contour and each method's contour "
            "map (default parameters) at a few noise levels. "
            f"Maps higher than {F.TILE_PIXELS} px are shown reduced by an integer factor, each "
            "pixel the maximum of its block (the mean for the image), so that every contour "
            "pixel stays visible."
        )
    )
    table = ctx.table[ctx.table["protocol"] == "default"]
    added = 0
    for group in dict.fromkeys(table["group"]):
        rows = table[table["group"] == group]
        sweep = rows[rows["sweep"] != "none"]
        if len(sweep):  # a sweep: its values on the clean image
            clean = sweep[sweep["level"] == 0]
            rows = clean[clean["sweep_value"].isin(_spread(clean["sweep_value"], 4))]
            grids = [("all", _map_rows(ctx, rows, vary="sweep"))]
        else:
            noisy = rows[rows["degradation"].isin(["gaussian_noise", "none"])]
            noisy = noisy[noisy["level"].isin(_spread(noisy["level"]))]
            grids = [
                (shape, _map_rows(ctx, noisy[noisy["shape"] == shape], vary="level"))
                for shape in dict.fromkeys(noisy["shape"])
            ]
        for name, grid in grids:
            if not grid:
                continue
            key = group if name == "all" else f"{group}_{name}"
            caption = f"Contour maps: {group}" + ("" if name == "all" else f", {name}")
            blocks.append(ctx.add_figure(f"maps_{key}", F.maps_figure(grid), caption))
            added += 1
    if not added:
        blocks.append(_missing("map images for the cases of the table"))
    return blocks


def _shine(ctx: _Context) -> list:
    blocks = [Heading("Where CSM should shine: horizontal and vertical structures")]
    blocks.append(
        Paragraph(
            "The paper recommends CSM when objects consist mainly of horizontal and vertical "
            "elements (stairs, doors, pillars). A rectangle rotated away from the axes should "
            "hurt CSM more than the gradient methods; staircases and doors should favour it."
        )
    )
    rot = T.rotation_summary(ctx.table)
    if rot.empty:
        blocks.append(_missing("an orientation sweep (group `orientation`)"))
    else:
        blocks += [
            ctx.add_figure(
                "rotation",
                F.rotation_figure(_named(ctx, rot), colors=ctx.colors),
                "F1 against rotation angle per method (default parameters)",
            ),
            ctx.add_table(
                "rotation",
                rot,
                _wide(rot[rot["degradation"] == "none"], "sweep_value", ctx),
                "F1 against rotation (clean); columns are metric and angle",
            ),
        ]
    nav = T.navigation_summary(ctx.table)
    if nav.empty:
        blocks.append(_missing("staircase/door scenes (group `navigation`)"))
    else:
        wide = nav.assign(
            cell=[_ci(m, lo, hi) for m, lo, hi in zip(nav["mean"], nav["lo"], nav["hi"])]
        )
        wide = wide.pivot_table(
            index=["shape", "degradation", "level", "label"],
            columns="metric",
            values="cell",
            aggfunc="first",
            sort=False,
        ).reset_index()
        wide["label"] = [_label_of(ctx, lab) for lab in wide["label"]]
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


def _isa_text(cpu_flags: dict | None) -> str:
    """``"; x86-avx2: avx avx2 ..."``: the instruction sets of a record's ``cpu_flags``
    (bench_common.cpu.cpu_flags), which decide onnxruntime's kernels; "" when not recorded."""
    if not isinstance(cpu_flags, dict):
        return ""
    return f"; {cpu_flags.get('class', '?')}: {' '.join(cpu_flags.get('flags', [])) or 'none'}"


def _timing_source_text(source: dict | None, prov: dict) -> str:
    """Which run the timing benchmarks come from, and whether it timed this run's code."""
    if not source or not source.get("commit"):
        return "The file does not say which run or code it timed."
    commit = source["commit"]
    text = f"Timed at commit `{commit[:12]}`" + (
        " with uncommitted changes" if source.get("dirty") else ""
    )
    text += (
        f" on {source.get('datetime') or 'an unknown date'}, "
        f"{source.get('cpu') or 'an unknown CPU'} ({source.get('cpus') or '?'} logical CPUs"
        f"{_isa_text(source.get('cpu_flags'))})"
    )
    results_commit = prov.get("git", {}).get("commit")
    if results_commit and results_commit != commit:
        text += f"; the results above come from commit `{results_commit[:12]}`"
    return text + "."


def _timing(ctx: _Context) -> list:
    prov, prof = ctx.provenance, ctx.profile
    size = prof.get("size", ["?", "?"])
    blocks = [Heading("Timing")]
    timing_path = ctx.results_dir / "timing.json"
    if timing_path.is_file():
        rows, source = timing.read_timing(timing_path)
        bench = pd.DataFrame(rows)
        blocks += [
            Paragraph(
                "From the timing benchmarks (`timing.json`, pytest-benchmark, "
                "single-threaded): each method against `cv2.Canny` and against "
                "`cv2.Sobel` dx plus dy (two CV_16S calls) on the same frame, measured in "
                "the same run, on three frames (clean synthetic, the same with noise of "
                "sigma 10, a photograph), since Canny's cost depends on what a frame holds. "
                "The ratios compare compiled code with compiled code: CSM's numba kernel "
                "(uint8 frames) against OpenCV's SIMD C++. `extra_config_to_sobel_pass` is "
                "what each configuration that 4 adds to 2 costs, in passes of one Sobel "
                "derivative; `target` marks this suite's own speed targets (not the paper's) "
                "PASS or FAIL, and `meets_target` whether the row meets all of them. "
                f"{_timing_source_text(source, prov)}"
            ),
            ctx.add_table(
                "timing_benchmarks",
                bench,
                bench.copy(),
                "Time per image and ratio to single-threaded cv2.Canny",
            ),
        ]
    else:
        blocks.append(
            Paragraph(
                "No `timing.json` (the timing benchmarks of `tox -e bench`) "
                "in this results directory; the times below come from the "
                "run itself."
            )
        )
    frame = T.timing_from_results(ctx.table, ctx.labels)
    display = pd.DataFrame(
        {
            "method": [_label_of(ctx, lab) for lab in frame["label"]],
            "calls": frame["n"],
            "median (ms)": frame["median_s"] * 1e3,
            "IQR (ms)": [
                f"{a * 1e3:.3f}-{b * 1e3:.3f}" for a, b in zip(frame["p25_s"], frame["p75_s"])
            ],
            "ratio to canny": frame["ratio_to_canny"],
            "ratio to sobel": frame["ratio_to_sobel"],
        }
    )
    blocks += [
        Paragraph(
            f"Wall time of one `detect` call per image at {size[0]}x{size[1]}, "
            f"single-threaded (OpenCV threads = 1), median over every default-protocol case, "
            f"on {prov.get('cpu', 'an unknown CPU')} ({prov.get('cpu_count', '?')} logical "
            f"CPUs{_isa_text(prov.get('cpu_flags'))}, {prov.get('platform', '?')}); "
            f"{prov.get('workers', '?')} worker processes "
            "ran side by side, so absolute times are noisy: compare ratios. The ratios are "
            "to the suite's `canny` and `sobel` detectors, MATLAB-parity re-implementations "
            "in numpy that are far slower than OpenCV's; the timing benchmarks compare "
            "every method with OpenCV's own `cv2.Canny`."
        ),
        ctx.add_table("timing", frame, display, "Time per image from the run"),
    ]
    tradeoff = T.quantization_tradeoff(ctx.table)
    if tradeoff is not None:
        verdict = (
            "kept: faster at a small accuracy cost"
            if tradeoff["keep"]
            else "not worth keeping (the rule: at least 1.5x faster, at most 0.02 F1 lost)"
        )
        isa = (prov.get("cpu_flags") or {}).get("class", "instruction sets not recorded")
        blocks.append(
            Paragraph(
                f"HED quantised to int8 against fp32, on the {tradeoff['cases']} cases both ran, "
                f"measured on {prov.get('cpu', 'an unknown CPU')} ({isa}): "
                f"{tradeoff['speedup']:.2f}x faster (median detect time), mean tolerance F1 "
                f"{tradeoff['delta_tol_f1']:+.4f}; {verdict}. onnxruntime picks its int8 "
                "kernels by instruction set (VNNI or not), so the speed-up holds for this "
                "class of CPU."
            )
        )
    return blocks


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


def _optimizers(ctx: _Context) -> list:
    blocks = [Heading("Optimizers of the CSM parameters")]
    path = ctx.results_dir / "optimizers.json"
    if not path.is_file():
        return blocks + [
            _missing(
                "`optimizers.json` (GA vs random search vs differential evolution: a profile's "
                "`[optimizers]` section, or `csm-bench optimize --compare`)"
            )
        ]
    # Written by benchmarks.optimizer_comparison (the runner and `optimize --compare`).
    data = json.loads(path.read_text())
    data = data if isinstance(data, dict) else {}
    runs = pd.DataFrame(data.get("records", [])).rename(columns={"best": "best_fitness"})
    need = {"optimizer", "fitness", "evaluations", "best_fitness"}
    if not need <= set(runs.columns):
        return blocks + [_missing(f"columns {sorted(need - set(runs.columns))} in optimizers.json")]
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


def _kv(pairs) -> pd.DataFrame:
    from benchmarks.imageio import display_name

    # display_name: a path or command with bytes that are not UTF-8 (a folder's name) fits
    # a pandas string column, the Markdown and the HTML.
    values = [display_name(str(v)) for _, v in pairs]
    return pd.DataFrame({"item": [k for k, _ in pairs], "value": values})


def _provenance(ctx: _Context) -> list:
    prov, prof, meta = ctx.provenance, ctx.profile, ctx.metadata
    git = prov.get("git", {})
    pairs = [
        ("profile", prof.get("name", "unknown")),
        ("profile file", prof.get("source", "")),
        ("profile sha256", meta.get("profile_sha256", "")),
        ("evaluation seeds", prof.get("seeds", "")),
        ("tuning seeds", prof.get("tuning_seeds", "")),
        ("image size", "x".join(str(s) for s in prof.get("size", []))),
        ("git commit", f"{git.get('commit', 'unknown')}{' (dirty)' if git.get('dirty') else ''}"),
        ("code version", prov.get("code_version", "")),
        ("date", prov.get("date", "")),
        ("command", prov.get("command", "")),
        ("executor", f"{prov.get('executor', '')}, {prov.get('workers', '?')} workers"),
        (
            "cpu",
            f"{prov.get('cpu', '')} ({prov.get('cpu_count', '?')} logical CPUs"
            f"{_isa_text(prov.get('cpu_flags'))})",
        ),
        ("platform", prov.get("platform", "")),
        ("rows", meta.get("rows", len(ctx.table))),
        ("run time (s)", meta.get("elapsed_s", "")),
        ("results directory", str(ctx.results_dir)),
    ]
    pairs += [(f"model {lab}", h or "(no model file)") for lab, h in prov.get("models", {}).items()]
    kv = _kv(pairs)
    packages = _kv(sorted(prov.get("packages", {}).items()))
    methods = pd.DataFrame(
        [
            {
                "label": lab,
                "method": m.get("method", ""),
                "params": json.dumps(m.get("params", {}), sort_keys=True),
                "description": m.get("description", ""),
                "defaults chosen": m.get("defaults_chosen", ""),
            }
            for lab, m in meta.get("methods", {}).items()
        ],
        columns=["label", "method", "params", "description", "defaults chosen"],
    )
    tuned = pd.DataFrame(
        [
            {
                "label": lab,
                "budget": t.get("budget"),
                "group": r["group"],
                "condition": _condition_text(r["degradation"], r["level"]),
                "setting": r["setting"],
                "params": json.dumps(r["params"], sort_keys=True),
                "mean_tol_f1": r["mean_tol_f1"],
                "own_tol_f1": r.get("own_tol_f1"),
            }
            for lab, t in meta.get("tuned", {}).items()
            for r in t.get("chosen", [])
        ],
        columns=[
            "label",
            "budget",
            "group",
            "condition",
            "setting",
            "params",
            "mean_tol_f1",
            "own_tol_f1",
        ],
    )
    return [
        Heading("Provenance"),
        ctx.add_table("provenance", kv, kv, "What produced these results"),
        ctx.add_table("packages", packages, packages, "Package versions"),
        ctx.add_table(
            "methods",
            methods,
            methods,
            "Methods, their full parameters and how they were chosen (the defaults never on "
            "ground truth; each row says what its profile sets otherwise, and whether that "
            "was tuned on ground truth)",
        ),
        ctx.add_table(
            "tuned",
            tuned,
            tuned,
            "Tuned settings per method, scene family and condition, chosen on the tuning "
            "seeds (mean tolerance F1 there, and that of the method's own setting); none if "
            "empty",
        ),
    ]


def _differences(ctx: _Context) -> list:
    prof, meta = ctx.profile, ctx.metadata
    size = prof.get("size", ["?", "?"])
    levels = []
    for group in prof.get("scenes", []):
        degs = "; ".join(f"{k} {v}" for k, v in group.get("degradations", {}).items())
        sweep = group.get("sweep")
        levels.append(
            f"`{group.get('group')}` ({', '.join(group.get('shapes', []))}): "
            f"{degs}" + (f"; sweep {sweep}" if sweep else "")
        )
    params = [
        f"`{lab}` ({m.get('method')}): {json.dumps(m.get('params', {}), sort_keys=True)}"
        for lab, m in meta.get("methods", {}).items()
    ]
    items = [
        f"Image size: ours {size[0]}x{size[1]} synthetic scenes; the paper does not state the "
        "size of its rectangle, triangle and circle images.",
        "Scenes: the paper's shapes are single images with known contour coordinates; ours "
        "are drawn by `synthetic` from a seed, one scene per evaluation seed, with exact "
        "ground truth (their parameters are in the Scenes section). The paper's protocol "
        "uses the first seed only; the fair protocol every seed.",
        "Noise and degradations: the paper's Figure 14 does not state its noise model or "
        "levels; ours (" + " | ".join(levels) + ") with the units in the run's `metadata.json`.",
        "Parameters the paper does not state for Table 1: CSM's submatrix sizes and "
        "thresholds, Sobel's and Canny's thresholds (we assume MATLAB's automatic "
        "thresholds, `edge(I,'sobel')` / `edge(I,'canny')`), the learned model. Ours: "
        + "; ".join(params)
        + ".",
        'Learned model: the paper\'s "YOLO-like" model is not specified; we run HED (ONNX, '
        "BSDS500 weights) and compare it with the paper's YOLO row.",
        f"Matching: the paper's metrics are pixel-exact; Table 1 (b) and the tolerance "
        f"columns use one-to-one matching within {prof.get('max_dist', 1.0):g} px, because a "
        "contour one pixel off the ground truth is a correct contour.",
        "Figures 10-11: the paper compares against a staircase photograph and takes Canny's "
        "edges as the reference for Jaccard; we use synthetic scenes and their exact "
        "ground-truth contour.",
        "Timing: the paper's times come from its own (unstated) machine and software; ours "
        "are single-threaded on the machine in the Provenance section, so only ratios "
        "between methods are comparable.",
        INTERVAL_NOTE,
    ]
    return [Heading("What differs from the paper and why"), Bullets(tuple(items))]


#: The sections in report order (the introduction has no heading of level 2).
SECTIONS = (
    _intro,
    _scenes,
    _table1_paper,
    _table1_fair,
    table1c,
    _claims,
    _robustness,
    _similarity,
    _prf,
    _maps,
    _shine,
    navigation_tuned,
    wearable,
    _timing,
    _optimizers,
    _provenance,
    _differences,
)


def _labels(table: pd.DataFrame, metadata: dict) -> list[str]:
    present = list(dict.fromkeys(table["label"]))
    profile = [
        m.get("label", m.get("name")) for m in metadata.get("profile", {}).get("methods", [])
    ]
    ordered = [lab for lab in dict.fromkeys(profile) if lab in present]
    return ordered + [lab for lab in present if lab not in ordered]


def build_report(results_dir, *, out=None) -> dict:
    """Build the report of a results directory.

    Parameters
    ----------
    results_dir : str or Path
        A directory written by :func:`benchmarks.runner.run_profile`.
    out : str or Path, optional
        Where to write the report (default ``results_dir / "report"``).

    Returns
    -------
    dict
        ``markdown`` and ``html`` (paths of ``report.md`` and ``report.html``),
        ``figures`` and ``tables`` (lists of the PNG and CSV paths written).

    Raises
    ------
    ValueError
        ``results_dir`` is not a results directory or lacks required columns.

    Notes
    -----
    Runs no detector. Every file is written atomically; figures are deterministic.
    """
    results_dir = Path(results_dir)
    table, tuning, metadata = load_results(results_dir)
    out = results_dir / "report" if out is None else Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"Invalid out. Should be a directory. Got: {str(out)!r}")
    labels = _labels(table, metadata)
    ctx = _Context(
        table=table,
        tuning=tuning,
        metadata=metadata,
        results_dir=results_dir,
        out=out,
        paper=load_paper_table1(),
        labels=labels,
        colors=F.method_colors([_display_name(metadata, lab) for lab in labels]),
    )
    blocks = [block for section in SECTIONS for block in section(ctx)]
    title = f"csm-bench report ({ctx.profile.get('name', 'unknown')} profile)"
    md_path = atomic_write_text(out / "report.md", render_markdown(blocks))
    html_path = atomic_write_text(out / "report.html", render_html(blocks, title=title))
    return {
        "markdown": md_path,
        "html": html_path,
        "figures": list(ctx.figures),
        "tables": list(ctx.tables),
    }
