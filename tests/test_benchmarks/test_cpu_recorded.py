"""The CPU flags of bench_common.cpu recorded with every run's provenance and timing.json."""

from bench_common import cpu


class TestRecordedWithResults:
    """Every run's provenance and every timing.json carry this machine's flags."""

    def test_provenance(self):
        from benchmarks.running import provenance

        assert provenance.collect()["cpu_flags"] == cpu.cpu_flags()

    def test_benchmark_json_and_timing_source(self, tmp_path):
        from bench_common.results.timing import read_timing, write_timing
        from benchmarks.checks import conftest, timing

        machine_info = {"cpu": {"brand_raw": "AMD EPYC", "count": 2}}
        conftest.pytest_benchmark_update_machine_info(None, machine_info)  # at bench time
        source = timing.timing_source({"machine_info": machine_info})
        assert source["cpu_flags"] == cpu.cpu_flags() and source["cpu"] == "AMD EPYC"
        write_timing([], tmp_path, source=source)
        assert read_timing(tmp_path / "timing.json")[1]["cpu_flags"] == cpu.cpu_flags()
