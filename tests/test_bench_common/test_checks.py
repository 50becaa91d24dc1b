"""bench_common.checks: the one argument check of every package but csm."""

import numpy as np
import pytest

from bench_common.checks import check_int, check_number, is_integer


class TestCheckInt:
    def test_accepts_python_and_numpy_integers(self):
        assert check_int(3, name="workers") == 3
        assert type(check_int(np.int64(3), name="workers")) is int
        assert check_int(0, name="seed", minimum=0) == 0

    @pytest.mark.parametrize("value", [0, -1, True, np.bool_(True), 2.0, "2", None])
    def test_refuses_with_name_and_value(self, value):
        with pytest.raises(ValueError, match=r"^Invalid limit\. Should be an integer >= 1\. Got: "):
            check_int(value, name="limit")

    def test_is_integer(self):
        assert is_integer(np.uint8(1)) and not is_integer(False) and not is_integer(1.0)


class TestCheckNumber:
    def test_accepts_finite_reals(self):
        assert check_number(np.float32(0.5), name="threshold") == 0.5
        assert check_number(-2, name="threshold") == -2.0
        assert check_number(1e-9, name="alpha", positive=True) == 1e-9

    @pytest.mark.parametrize("value", [float("nan"), float("inf"), True, "1", None])
    def test_refuses_non_finite_and_non_numbers(self, value):
        with pytest.raises(ValueError, match=r"^Invalid scale\. Should be a finite number\. Got: "):
            check_number(value, name="scale")

    @pytest.mark.parametrize("value", [0, -0.5])
    def test_positive(self, value):
        with pytest.raises(ValueError, match=r"Should be a finite number > 0\. Got: "):
            check_number(value, name="max_dist", positive=True)


def test_call_sites_refuse_bools_with_the_shared_message():
    # Former hand-written checks that let True through as 1 (max_dist) or took it as a count.
    from baselines.thinning import edge_nms
    from benchmarks.bsds.correspond import match_radius
    from benchmarks.bsds.evaluate import thresholds
    from benchmarks.running.executor import LocalExecutor

    with pytest.raises(ValueError, match=r"Invalid workers\. Should be an integer >= 1"):
        LocalExecutor(workers=True)
    with pytest.raises(ValueError, match=r"Invalid n\. Should be an integer >= 1"):
        thresholds(0)
    with pytest.raises(ValueError, match=r"Invalid max_dist\. Should be a finite number > 0"):
        match_radius((3, 4), max_dist=True)
    with pytest.raises(ValueError, match=r"Invalid radius\. Should be an integer >= 1"):
        edge_nms(np.ones((8, 8)), radius=0)
