"""The running of grids: a profile read and checked (:mod:`.profiles`), its cases
(:mod:`.cases`), the one task engine with its cache and detector lifecycle
(:mod:`.engine`, :mod:`.cache_key`), the executors (:mod:`.executor`), the synthetic
runner (:mod:`.runner`, its tasks :mod:`.tasks` and the tuned protocol's choice
:mod:`.tuning`), the walking sequences (:mod:`.sequences`,
:mod:`.sequence_runner`), detection on a video (:mod:`.video`) and provenance
(:mod:`.provenance`)."""
