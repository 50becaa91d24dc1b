"""The benchmark: detectors run on scenes and scored, in folders by job.

``metrics/``
    pure metric functions of arrays, and their registry (direction, unit, bounds);
``running/``
    profiles, cases, the one task engine, executors, the synthetic and walking-sequence
    runners, provenance;
``bsds/``
    the BSDS500 boundary evaluation, run on the same engine;
``checks/``
    the metrics regression check, the timing benchmarks and peak memory;
``studies/``
    the Table 1 condition search, the optimiser comparison, the choice of CSM's defaults;
``files/``
    images and sequences read and written at the program's edge, and its limits;
``cli/``
    the ``csm-bench`` command line: the only module that imports both this package and
    :mod:`reports`.

Results are written through :mod:`bench_common.results`, which the report reads.
"""
