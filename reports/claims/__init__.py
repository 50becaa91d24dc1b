"""The claims checklist: one row per claim of the paper, each tested on our results.

Every claim is stated in our words, with the lines of ``csm-paper.txt`` where the paper
makes it and a key phrase of each line (a test in ``tests_shared/`` checks that every
cited line holds its phrase), and with the test that decides it, thresholds included.

A check is a small pure function. Those over the results table (the layout of
``results.csv``) are ``check(table, *, view) -> Check``; they find the methods by their
registry name (column ``method``; the first label of each method when a profile lists
one twice). ``view`` says which rows and which metrics stand for the paper's quantities:

``paper``
    default parameters, clean scene, first evaluation seed, pixel-exact metrics
    (the paper's protocol for Table 1);
``default``
    default parameters, clean scenes, every evaluation seed, 1-px tolerance metrics;
``tuned``
    parameters tuned on the tuning seeds, clean scenes, every evaluation seed, 1-px
    tolerance metrics;
``both``
    default against tuned (claims about what tuning changes), 1-px tolerance;
``optimizers``
    the optimiser comparison, ``optimizers.json`` (:mod:`benchmarks.studies.optimizer_comparison`
    writes it): ``records``, one per generation (the initial population is generation
    0) of each run, ``{"optimizer", "fitness", "evaluations", "best"}``, and
    ``final[fitness][optimizer]`` with ``elapsed_s``, ``evaluations``, ``cosine`` (of the
    optimum's maps with the images), ``default_cosine`` (of CSM's default setting) and
    ``scores["reference"]`` (the optimum's precision, recall and F1 against the Canny
    reference). The genetic algorithm's claims read the GA run with the paper's fitness;
    their checks are ``check(optimizers, *, view)``.

A check without the data it needs (a missing group, method, column or file) returns
``passed=None`` ("no data") instead of failing. :func:`evaluate_claims` runs every claim
under each of its views and gives one verdict per claim over the views with data:
"reproduced" (under every one), "partly reproduced" (under some), "not reproduced"
(under none) or "no data". It also applies each check to the paper's own Table 1 where
the claim can be read there. Rows of kind "observation" are facts of Table 1 (or our
hypotheses about it) that the paper's text does not state; :func:`tally` leaves them out.

The package, one job per module: :mod:`~reports.claims.basis` (views, thresholds, the
:class:`Check` and :class:`Claim` records, the rows a view stands for),
:mod:`~reports.claims.checks` (the checks over the results table), :mod:`~reports.claims.ga`
(the genetic algorithm's checks), :mod:`~reports.claims.catalogue` (the claims, :data:`CLAIMS`)
and :mod:`~reports.claims.evaluate` (:func:`evaluate_claims`, :func:`tally`).
"""

from __future__ import annotations

from .basis import (
    CROSS_JACCARD,
    KINDS,
    ONE_SIDED_F1,
    ONE_SIDED_RECALL,
    VERDICTS,
    VIEWS,
    Check,
    Claim,
)
from .catalogue import CLAIMS
from .evaluate import evaluate_claims, tally

__all__ = [
    "CLAIMS",
    "CROSS_JACCARD",
    "KINDS",
    "ONE_SIDED_F1",
    "ONE_SIDED_RECALL",
    "VERDICTS",
    "VIEWS",
    "Check",
    "Claim",
    "evaluate_claims",
    "tally",
]
