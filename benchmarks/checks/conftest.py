"""pytest hooks of the timing benchmarks (``benchmarks/checks/bench_*.py``)."""

from __future__ import annotations

from bench_common.cpu import cpu_flags


def pytest_benchmark_update_machine_info(config, machine_info):
    """Record the CPU's instruction-set flags in the JSON's ``machine_info``.

    Taken on the machine that runs the benchmarks, as :func:`bench_common.cpu.cpu_flags`
    (py-cpuinfo's own list holds every flag, spelled differently on each OS), for
    :func:`benchmarks.checks.timing.timing_source`.
    """
    machine_info["cpu_flags"] = cpu_flags()
