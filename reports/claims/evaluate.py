"""Running the claims: every claim under each of its views, one verdict per claim, and the tally."""

from __future__ import annotations

import pandas as pd

from ..paper import paper_as_results
from .basis import VERDICTS
from .catalogue import CLAIMS

__all__ = ["evaluate_claims", "tally"]


def _verdict(results: list[bool | None]) -> str:
    known = [r for r in results if r is not None]
    if not known:
        return "no data"
    if all(known):
        return "reproduced"
    return "partly reproduced" if any(known) else "not reproduced"


def _word(passed: bool | None) -> str:
    return "no data" if passed is None else ("reproduced" if passed else "not reproduced")


def evaluate_claims(
    table: pd.DataFrame, *, claims=CLAIMS, paper=None, optimizers=None
) -> pd.DataFrame:
    """Every claim under each of its views: one row per claim.

    Parameters
    ----------
    table : pandas.DataFrame
        A results table.
    claims : sequence of Claim
        The claims to check (default :data:`CLAIMS`).
    paper : pandas.DataFrame, optional
        Table 1 as returned by :func:`reports.paper.paper_as_results` (default: the
        shipped one).
    optimizers : dict, optional
        The optimiser comparison (``optimizers.json``), for the genetic algorithm's
        claims; without it they have no data.

    Returns
    -------
    pandas.DataFrame
        Columns ``key, kind, claim, test, lines, phrases, verdict, protocols, numbers,
        paper_table``. ``verdict`` is one of :data:`VERDICTS` over the views with data;
        ``protocols`` gives each view's result and ``numbers`` each view's figures
        ("view: ..." joined by " | "); ``paper_table`` says whether the paper's own
        Table 1 passes the same check ("holds", "fails" or "n/a" where Table 1 lacks
        the data).
    """
    paper = paper_as_results() if paper is None else paper
    out = []
    for claim in claims:
        data = optimizers if claim.source == "optimizers" else table
        checks = {view: claim.check(data, view=view) for view in claim.views}
        on_paper = claim.check(paper, view="paper") if "paper" in claim.views else None
        out.append(
            {
                "key": claim.key,
                "kind": claim.kind,
                "claim": claim.text,
                "test": claim.test,
                "lines": claim.lines,
                "phrases": " / ".join(phrase for _, phrase in claim.cited),
                "verdict": _verdict([c.passed for c in checks.values()]),
                "protocols": "; ".join(f"{v}: {_word(c.passed)}" for v, c in checks.items()),
                "numbers": " | ".join(f"{v}: {c.numbers}" for v, c in checks.items()),
                "paper_table": "n/a"
                if on_paper is None or on_paper.passed is None
                else ("holds" if on_paper.passed else "fails"),
            }
        )
    return pd.DataFrame(out)


def tally(frame: pd.DataFrame) -> dict[str, int]:
    """How many claims (not observations) have each verdict, each claim counted once.

    Parameters
    ----------
    frame : pandas.DataFrame
        As returned by :func:`evaluate_claims`.

    Returns
    -------
    dict of str to int
        One entry per verdict of :data:`VERDICTS`, in that order.
    """
    claims = frame[frame["kind"] == "claim"].drop_duplicates("key")
    counts = claims["verdict"].value_counts()
    return {verdict: int(counts.get(verdict, 0)) for verdict in VERDICTS}
