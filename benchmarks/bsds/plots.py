"""The precision-recall figure of BSDS results (matplotlib, Agg backend)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bench_common.atomic import atomic_save_figure  # noqa: E402

__all__ = ["plot_pr_curves"]


def plot_pr_curves(curves: dict, path, *, title: str = "BSDS500 boundaries") -> None:
    """Draw PR curves with their ODS points and iso-F lines, written atomically to ``path``.

    Parameters
    ----------
    curves : dict
        Label -> :class:`~benchmarks.bsds.evaluate.Summary` (its ``recall``,
        ``precision``, ``ods``, ``ods_recall``, ``ods_precision`` are used).
    path : str or Path
        Output image (PNG).
    title : str, optional
        Figure title.
    """
    if not curves:
        raise ValueError("Invalid curves. Should hold at least one result. Got: {}")
    fig, ax = plt.subplots(figsize=(5.5, 5.5), dpi=120)
    # Iso-F curves, as the benchmark's plots: P = F R / (2R - F).
    for f in np.arange(0.1, 1.0, 0.1):
        r = np.linspace(f / 2 + 1e-6, 1.0, 200)
        p = f * r / (2 * r - f)
        keep = p <= 1.0
        ax.plot(r[keep], p[keep], color="0.85", lw=0.8, zorder=0)
    for label, s in curves.items():
        keep = s.recall > 0
        (line,) = ax.plot(s.recall[keep], s.precision[keep], lw=2, label=f"[F={s.ods:.3f}] {label}")
        ax.plot(s.ods_recall, s.ods_precision, "o", color=line.get_color(), ms=6)
    ax.set(xlim=(0, 1), ylim=(0, 1), xlabel="Recall", ylabel="Precision", title=title)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    atomic_save_figure(fig, path, dpi=fig.dpi)
