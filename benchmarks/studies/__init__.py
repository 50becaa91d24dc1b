"""Studies built on the engine: the search for the conditions of the paper's Table 1
(:mod:`.fit_paper`), the optimiser comparison (:mod:`.optimizer_comparison`) and the
GA's choice of CSM's default preset (:mod:`.tune_defaults`)."""
