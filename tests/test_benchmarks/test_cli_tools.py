"""The subcommands that were stand-alone scripts: memory and tune-defaults."""

from __future__ import annotations

import json
import sys

import pytest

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
        assert figures["peak_rss_mb"] >= 60 and figures["max_child_rss_mb"] >= 60
        assert "peak RSS" in capsys.readouterr().err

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

    def test_bad_workers(self, tmp_path, capsys):
        assert main(["tune-defaults", "--workers", "0", "--out", str(tmp_path / "p.json")]) == 2
        assert "Invalid --workers" in capsys.readouterr().err
        assert not (tmp_path / "p.json").exists()
