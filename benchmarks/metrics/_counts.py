"""Precision, recall, F1 and IoU from counts, with the empty-set conventions of the package.

The single rule (see the table in :mod:`benchmarks.metrics`): when a ratio's denominator
is zero, the score is 1.0 if *both* sets are empty (perfect agreement) and 0.0 otherwise,
so that an empty prediction never scores well against a non-empty truth, and vice versa.
"""

from __future__ import annotations

__all__ = ["f1_from", "iou_from", "precision_recall"]


def precision_recall(matched: int, n_pred: int, n_gt: int) -> tuple[float, float]:
    both_empty = n_pred == 0 and n_gt == 0
    precision = matched / n_pred if n_pred else float(both_empty)
    recall = matched / n_gt if n_gt else float(both_empty)
    return float(precision), float(recall)


def f1_from(precision: float, recall: float) -> float:
    total = precision + recall
    return float(2.0 * precision * recall / total) if total > 0 else 0.0


def iou_from(intersection: int, union: int) -> float:
    return float(intersection / union) if union else 1.0
