"""``csm-bench methods``: list the registered detectors and metrics."""

from __future__ import annotations

HELP = "List the registered contour detectors and metrics."


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("methods", help=HELP, description=HELP)
    p.set_defaults(func=run)


def run(args) -> int:
    import baselines
    from benchmarks import metrics

    print("Methods:")
    for name, description in baselines.describe().items():
        print(f"  {name:<12} {description}")
    print("Metrics (higher is better unless marked lower):")
    for name, metric in metrics.METRICS.items():
        arrow = "higher" if metric.higher_is_better else "lower"
        print(f"  {name:<14} {arrow:<7} {metric.description}")
    return 0
