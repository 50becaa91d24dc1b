"""Report section: timing, from the timing benchmarks (``timing.json``) and from the run."""

from __future__ import annotations

import pandas as pd

from bench_common.results.timing import TIMING_FILE, read_timing

from .. import tables as T
from ..document import Heading, Paragraph
from .context import Context, isa_text, label_of

__all__ = ["timing"]


def _timing_source_text(source: dict | None, prov: dict) -> str:
    """Which run the timing benchmarks come from, and whether it timed this run's code."""
    if not source or not source.get("commit"):
        return "The file does not say which run or code it timed."
    commit = source["commit"]
    text = f"Timed at commit `{commit[:12]}`" + (
        " with uncommitted changes" if source.get("dirty") else ""
    )
    text += (
        f" on {source.get('datetime') or 'an unknown date'}, "
        f"{source.get('cpu') or 'an unknown CPU'} ({source.get('cpus') or '?'} logical CPUs"
        f"{isa_text(source.get('cpu_flags'))})"
    )
    results_commit = prov.get("git", {}).get("commit")
    if results_commit and results_commit != commit:
        text += f"; the results above come from commit `{results_commit[:12]}`"
    return text + "."


def timing(ctx: Context) -> list:
    prov, prof = ctx.provenance, ctx.profile
    size = prof.get("size", ["?", "?"])
    blocks = [Heading("Timing")]
    timing_path = ctx.results_dir / TIMING_FILE
    if timing_path.is_file():
        rows, source = read_timing(timing_path)
        bench = pd.DataFrame(rows)
        blocks += [
            Paragraph(
                "From the timing benchmarks (`timing.json`, pytest-benchmark, "
                "single-threaded): each method against `cv2.Canny` and against "
                "`cv2.Sobel` dx plus dy (two CV_16S calls) on the same frame, measured in "
                "the same run, on three frames (clean synthetic, the same with noise of "
                "sigma 10, a photograph), since Canny's cost depends on what a frame holds. "
                "The ratios compare compiled code with compiled code: CSM's numba kernel "
                "(uint8 frames) against OpenCV's SIMD C++. `extra_config_to_sobel_pass` is "
                "what each configuration that 4 adds to 2 costs, in passes of one Sobel "
                "derivative: the median, with its quartiles (`extra_config_q1`, "
                "`extra_config_q3`), over rounds that time 2 configurations, 4 and Sobel "
                "dx+dy side by side (a paired row's time is that of such a round, so it has "
                "no ratios); `target` marks "
                "this suite's own speed targets (not the paper's) PASS or FAIL, and "
                "`meets_target` whether the row meets all of them. "
                f"{_timing_source_text(source, prov)}"
            ),
            ctx.add_table(
                "timing_benchmarks",
                bench,
                bench.copy(),
                "Time per image and ratio to single-threaded cv2.Canny",
            ),
        ]
    else:
        blocks.append(
            Paragraph(
                "No `timing.json` (the timing benchmarks of `tox -e bench`) "
                "in this results directory; the times below come from the "
                "run itself."
            )
        )
    frame = T.timing_from_results(ctx.table, ctx.labels)
    display = pd.DataFrame(
        {
            "method": [label_of(ctx, lab) for lab in frame["label"]],
            "calls": frame["n"],
            "median (ms)": frame["median_s"] * 1e3,
            "IQR (ms)": [
                f"{a * 1e3:.3f}-{b * 1e3:.3f}" for a, b in zip(frame["p25_s"], frame["p75_s"])
            ],
            "ratio to canny": frame["ratio_to_canny"],
            "ratio to sobel": frame["ratio_to_sobel"],
        }
    )
    blocks += [
        Paragraph(
            f"Wall time of one `detect` call per image at {size[0]}x{size[1]}, "
            f"single-threaded (OpenCV threads = 1), median over every default-protocol case, "
            f"on {prov.get('cpu', 'an unknown CPU')} ({prov.get('cpu_count', '?')} logical "
            f"CPUs{isa_text(prov.get('cpu_flags'))}, {prov.get('platform', '?')}); "
            f"{prov.get('workers', '?')} worker processes "
            "ran side by side, so absolute times are noisy: compare ratios. The ratios are "
            "to the suite's `canny` and `sobel` detectors, MATLAB-parity re-implementations "
            "in numpy that are far slower than OpenCV's; the timing benchmarks compare "
            "every method with OpenCV's own `cv2.Canny`."
        ),
        ctx.add_table("timing", frame, display, "Time per image from the run"),
    ]
    tradeoff = T.quantization_tradeoff(ctx.table)
    if tradeoff is not None:
        verdict = (
            "kept: faster at a small accuracy cost"
            if tradeoff["keep"]
            else "not worth keeping (the rule: at least 1.5x faster, at most 0.02 F1 lost)"
        )
        isa = (prov.get("cpu_flags") or {}).get("class", "instruction sets not recorded")
        blocks.append(
            Paragraph(
                f"HED quantised to int8 against fp32, on the {tradeoff['cases']} cases both ran, "
                f"measured on {prov.get('cpu', 'an unknown CPU')} ({isa}): "
                f"{tradeoff['speedup']:.2f}x faster (median detect time), mean tolerance F1 "
                f"{tradeoff['delta_tol_f1']:+.4f}; {verdict}. onnxruntime picks its int8 "
                "kernels by instruction set (VNNI or not), so the speed-up holds for this "
                "class of CPU."
            )
        )
    return blocks
