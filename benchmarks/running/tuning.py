"""The tuned protocol's choice: which setting of each tuned method is scored.

The tuning cases are the tuning seeds of the scene groups marked ``tune``, each clean
scene once (:func:`tuning_cases`); every method marked ``tune`` is swept over its
detector's ``tune_budget`` settings on them (:meth:`baselines.Detector.tune_space`, its
own first), and per scene group and per condition (:func:`condition`: clean, and each
degradation level on its own) the setting with the highest mean tolerance F1 is chosen,
ties to the first (:func:`choose_settings`, :data:`TUNING_RULE`).
"""

from __future__ import annotations

import dataclasses
import json

import pandas as pd

from bench_common.results import TUNING_COLUMNS
from benchmarks.running.cases import Case, build_cases
from benchmarks.running.profiles import Profile

__all__ = ["TUNING_RULE", "choose_settings", "condition", "tuning_cases"]

#: How the tuned protocol chooses, in the words of metadata.json.
TUNING_RULE = (
    "per tuned method, scene group and condition (clean, or one degradation level): of "
    "the method's tune_budget settings (its own first), the one with the highest mean "
    "tolerance F1 over that group's tuning cases of that condition; ties to the first"
)


def condition(degradation: str, level: float) -> tuple[str, float]:
    """A case's condition: ``("none", 0.0)`` for every clean case (level 0 of any kind
    is the clean image, see :func:`benchmarks.running.cases.render_case`), else its own."""
    return ("none", 0.0) if degradation == "none" or level == 0 else (degradation, float(level))


def tuning_cases(profile: Profile) -> list[Case]:
    """The tuning cases, each clean scene once: the level-0 cases of every degradation
    are one case of condition "none" (the same image, tuned on once)."""
    cases, seen = [], set()
    for case in build_cases(profile, role="tune"):
        degradation, level = condition(case.degradation, case.level)
        case = dataclasses.replace(case, degradation=degradation, level=level)
        key = json.dumps(case.to_dict(), sort_keys=True, default=str)
        if key not in seen:
            seen.add(key)
            cases.append(case)
    return cases


_CASE_KEYS = ["group", "shape", "sweep", "sweep_value", "degradation", "level", "seed"]


def choose_settings(tuning: pd.DataFrame, budget: int) -> dict[str, dict]:
    """The tuned setting of every method per scene group and condition.

    Parameters
    ----------
    tuning : pandas.DataFrame
        ``tuning.csv``'s rows: the case columns, ``label`` and :data:`TUNING_COLUMNS`,
        one row per (case, method, setting).
    budget : int
        The number of settings every method was given.

    Returns
    -------
    dict
        Per label: ``budget`` and ``chosen``, one record per (group, condition) in the
        order of the rows: ``group``, ``degradation``, ``level`` (``"none"``, 0 for
        clean), ``setting`` (index), ``params``, ``mean_tol_f1`` (its mean tolerance F1
        over the cases), ``own_tol_f1`` (the same for setting 0, the method's own) and
        ``cases``. The rule is :data:`TUNING_RULE`.

    Raises
    ------
    ValueError
        ``budget`` not an integer >= 1; a table without rows or without a column of
        :data:`TUNING_COLUMNS`, ``label`` or the case columns; a case whose settings are
        not exactly 0 (the method's own) to ``budget - 1``; or methods tuned on different
        cases.
    """
    from bench_common.checks import check_int

    budget = check_int(budget, name="budget")
    if not isinstance(tuning, pd.DataFrame) or tuning.empty:
        raise ValueError(f"Invalid tuning table. Should have rows. Got: {tuning!r}")
    missing = [c for c in ["label", *_CASE_KEYS, *TUNING_COLUMNS] if c not in tuning.columns]
    if missing:
        raise ValueError(
            f"Invalid tuning table. Should have the columns {', '.join(missing)}. "
            f"Got the columns: {', '.join(map(str, tuning.columns))}"
        )
    tuning = tuning.copy()
    conditions = [condition(d, lv) for d, lv in zip(tuning["degradation"], tuning["level"])]
    tuning["degradation"] = [d for d, _ in conditions]
    tuning["level"] = [lv for _, lv in conditions]
    chosen, cases = {}, {}
    for label, frame in tuning.groupby("label", sort=False):
        counts = frame.groupby(_CASE_KEYS, sort=False)["setting"].nunique()
        if (counts != budget).any() or len(frame) != budget * len(counts):
            raise ValueError(
                f"Invalid tuning table. Every case of {label!r} should have {budget} "
                f"distinct settings. Got: {sorted(set(counts))} (rows {len(frame)})"
            )
        settings = set(frame["setting"].tolist())
        if settings != set(range(budget)):
            raise ValueError(
                f"Invalid tuning table. The settings of {label!r} should be 0 (its own) to "
                f"{budget - 1}. Got: {sorted(settings, key=str)}"
            )
        cases[label] = set(counts.index)
        records = []
        for (group, degradation, level), rows in frame.groupby(
            ["group", "degradation", "level"], sort=False
        ):
            means = rows.groupby("setting", sort=True)["tol_f1"].mean()
            best = int(means.idxmax())  # the first maximum: ties go to the first setting
            records.append(
                {
                    "group": group,
                    "degradation": degradation,
                    "level": float(level),
                    "setting": best,
                    "params": json.loads(rows.loc[rows["setting"] == best, "params"].iloc[0]),
                    "mean_tol_f1": float(means.loc[best]),
                    "own_tol_f1": float(means.iloc[0]),
                    "cases": int(rows["seed"].size // budget),
                }
            )
        chosen[label] = {"budget": budget, "chosen": records}
    reference = next(iter(cases.values()), set())
    for label, own in cases.items():
        if own != reference:
            raise ValueError(
                f"Invalid tuning table: {label!r} was tuned on other cases than "
                f"{next(iter(cases))!r} ({len(own ^ reference)} differ); every tuned method "
                "must be tuned on the same cases"
            )
    return chosen
