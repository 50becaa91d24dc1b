"""The report's sections, one module per family; :mod:`reports.build` lists them in order.

A section is a function ``section(ctx) -> list`` of report blocks (:mod:`reports.document`)
over the loaded results (:class:`~reports.sections.context.Context`):

- :mod:`~reports.sections.context`: the context, and the cells and notes sections share;
- :mod:`~reports.sections.about`: the introduction, the provenance, the differences from the
  paper;
- :mod:`~reports.sections.scenes`: the scenes, from the generators' recorded parameters;
- :mod:`~reports.sections.table1`: Table 1 under the paper's protocol and a fair one;
- :mod:`~reports.sections.table1c`: Table 1 under the conditions that best reproduce it;
- :mod:`~reports.sections.checklist`: the paper's claims as checks;
- :mod:`~reports.sections.paper_figures`: robustness, similarity, precision-recall and maps;
- :mod:`~reports.sections.shine`: the orientation sweep and the staircase and door scenes;
- :mod:`~reports.sections.navigation`: the navigation scenes, defaults against tuned;
- :mod:`~reports.sections.wearable`: the urban obstacles of a chest-worn camera;
- :mod:`~reports.sections.timing`: the timing benchmarks and the run's own times;
- :mod:`~reports.sections.optimizers`: the optimisers of CSM's parameters.
"""
