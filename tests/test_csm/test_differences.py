"""Tests of csm.differences that look inside :class:`csm.PairDifferences` (its memory).

The maps themselves are tested in tests/test_csm/test_submatrix.py (the numpy reference) and
tests/test_csm/test_kernel.py (the kernel against it).
"""

from __future__ import annotations

import numpy as np

from csm import Config, PairDifferences, combined_edges
from csm.differences import one_shot_edges


class TestOneShot:
    def test_one_shot_frees_each_direction_and_recomputes_on_demand(self):
        img = np.random.default_rng(10).integers(0, 256, (20, 30), dtype=np.uint8)
        diffs = PairDifferences._one_shot(img)
        edges = diffs.edges([Config(4, 4, 50.0)])
        assert diffs._store == [None, None]
        np.testing.assert_array_equal(edges, combined_edges(img, [(4, 4, 50.0)]))
        np.testing.assert_array_equal(diffs.rows, PairDifferences(img).rows)

    def test_one_shot_edges_are_the_kept_differences_edges(self):
        img = np.random.default_rng(11).integers(0, 256, (33, 41), dtype=np.uint8)
        # Thresholds below 256 only (saturated uint16 sums), and one above.
        for configs in ([(6, 2, 40.0), (2, 6, 90.0)], [(6, 2, 40.0), (2, 6, 300.0)]):
            for mode in ("raw", "rms"):
                np.testing.assert_array_equal(
                    one_shot_edges(img, configs, threshold_mode=mode, seams=True),
                    PairDifferences(img).edges(configs, threshold_mode=mode, seams=True),
                )
