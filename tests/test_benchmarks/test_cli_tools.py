"""The subcommands that were stand-alone scripts: memory and tune-defaults."""

from __future__ import annotations

import json
import signal
import sys
import time

import pytest
from cli_helpers import console_status_when_interrupted

from benchmarks.cli import main


class TestMemory:
    def test_measures_a_command_and_writes_json(self, tmp_path, capsys):
        out = tmp_path / "memory.json"
        # A child that holds about 60 MB for a moment: the tree's peak must see it.
        child = "import time; x = bytearray(60 * 2**20); time.sleep(0.8)"
        code = main(
            ["memory", "--interval", "0.05", "--json", str(out), "--", sys.executable, "-c", child]
        )
        assert code == 0
        figures = json.loads(out.read_text())
        assert figures["returncode"] == 0 and figures["command"][-1] == child
        assert figures["peak_rss_mb"] >= 60 and figures["max_process_hwm_mb"] >= 60
        assert "peak RSS" in capsys.readouterr().err

    def test_largest_process_is_the_command_s_not_the_pre_exec_fork(self, tmp_path, capsys):
        # This test process holds far more than 100 MB (numpy, scipy, skimage imported);
        # getrusage(RUSAGE_CHILDREN) would report that for a 2 MB `sleep`.
        out = tmp_path / "memory.json"
        ballast = bytearray(200 * 2**20)  # and at least this much, pages touched
        ballast[::4096] = b"\1" * len(ballast[::4096])
        assert main(["memory", "--interval", "0.05", "--json", str(out), "--", "sleep", "0.5"]) == 0
        figures = json.loads(out.read_text())
        assert figures["samples"] >= 1
        assert 0 < figures["max_process_hwm_mb"] <= figures["peak_rss_mb"] < 50, figures
        del ballast

    def test_no_sample_gives_null_figures_and_a_warning(self, tmp_path, monkeypatch, capsys):
        import subprocess

        # A command that is gone before the first sample: Popen returns only once it ended.
        popen = subprocess.Popen

        def popen_and_wait(*args, **kwargs):
            proc = popen(*args, **kwargs)
            proc.wait()
            return proc

        monkeypatch.setattr(subprocess, "Popen", popen_and_wait)
        out = tmp_path / "memory.json"
        assert main(["memory", "--json", str(out), "--", "true"]) == 0
        figures = json.loads(out.read_text())
        assert figures["samples"] == 0 and figures["returncode"] == 0
        assert figures["peak_rss_mb"] is None and figures["peak_pss_mb"] is None
        assert figures["max_process_hwm_mb"] is None
        err = capsys.readouterr().err.splitlines()[-1]
        assert err.startswith("warning: no sample taken") and "samples: 0" in err, err
        assert "0.0 MB" not in err

    @pytest.mark.parametrize("kind", ["directory", "under a file"])
    def test_bad_json_path_is_refused_before_the_command_runs(self, kind, tmp_path, capsys):
        (tmp_path / "file").write_text("")
        target = tmp_path if kind == "directory" else tmp_path / "file" / "m.json"
        marker = tmp_path / "ran"
        command = [sys.executable, "-c", f"open({str(marker)!r}, 'w')"]
        assert main(["memory", "--json", str(target), "--", *command]) == 2
        err = capsys.readouterr().err
        assert err.startswith("csm-bench memory: error: Invalid --json"), err
        assert len(err.strip().splitlines()) == 1 and not marker.exists()

    def test_the_command_s_failure_is_the_exit_status(self, tmp_path):
        assert main(["memory", "--", sys.executable, "-c", "raise SystemExit(3)"]) == 3

    @pytest.mark.parametrize(
        ("argv", "message"),
        [
            (["memory"], "no command to measure"),
            (["memory", "--"], "no command to measure"),
            (["memory", "--interval", "0", "--", "true"], "Invalid interval"),
        ],
    )
    def test_bad_input_is_one_line(self, argv, message, capsys):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


class TestTuneDefaults:
    def test_quick_run_writes_a_loadable_preset(self, tmp_path, capsys):
        import csm

        out = tmp_path / "preset.json"
        assert main(["tune-defaults", "--quick", "--workers", "1", "--out", str(out)]) == 0
        doc = json.loads(out.read_text())
        assert csm.load_configs(out)["configs"], doc
        printed = capsys.readouterr().out
        assert "chosen" in printed and str(out) in printed

    @pytest.mark.parametrize("kind", ["directory", "under a file", "empty"])
    def test_bad_out_is_refused_before_tuning(self, kind, tmp_path, capsys):
        (tmp_path / "file").write_text("")
        out = {"directory": str(tmp_path), "under a file": str(tmp_path / "file" / "p.json")}
        argv = ["tune-defaults", "--quick", "--workers", "1", "--out", out.get(kind, "")]
        started = time.perf_counter()
        assert main(argv) == 2
        assert time.perf_counter() - started < 5  # refused, not tuned first
        err = capsys.readouterr().err
        assert err.startswith("csm-bench tune-defaults: error: Invalid --out"), err
        assert len(err.strip().splitlines()) == 1

    def test_quick_without_out_is_refused(self, capsys):
        from benchmarks.studies.tune_defaults import DEFAULT_OUT

        before = DEFAULT_OUT.read_bytes()
        assert main(["tune-defaults", "--quick", "--workers", "1"]) == 2
        err = capsys.readouterr().err
        assert "--quick needs --out" in err and len(err.strip().splitlines()) == 1, err
        assert DEFAULT_OUT.read_bytes() == before

    def test_bad_workers(self, tmp_path, capsys):
        assert main(["tune-defaults", "--workers", "0", "--out", str(tmp_path / "p.json")]) == 2
        assert "Invalid --workers" in capsys.readouterr().err
        assert not (tmp_path / "p.json").exists()


class TestStartUpInterrupt:
    def test_ctrl_c_while_the_parser_is_built_is_one_line_and_130(self, monkeypatch, capsys):
        # Building the parser imports every subcommand's module: a Ctrl-C at start-up
        # lands there, and must take the same path as one during a command.
        import benchmarks.cli as cli

        def build_parser():
            signal.raise_signal(signal.SIGINT)  # by the handler the program installed

        monkeypatch.setattr(cli, "build_parser", build_parser)
        monkeypatch.setattr(sys, "argv", ["csm-bench", "methods"])
        assert console_status_when_interrupted() == 130
        assert capsys.readouterr().err == "csm-bench: interrupted.\n"
