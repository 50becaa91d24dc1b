"""bench_common.cpu: the instruction-set flags and class of this machine (where they are
recorded: tests/test_benchmarks/test_cpu_recorded.py)."""

import pytest

from bench_common import cpu

X86_AVX2 = (
    "processor\t: 0\nmodel name\t: AMD EPYC\nflags\t\t: fpu sse4_2 avx avx2 fma f16c sha_ni\n"
)
X86_VNNI = "flags\t: sse4_2 avx avx2 fma avx512f avx512bw avx512vl avx512_vnni\n"
ARM = "processor\t: 0\nFeatures\t: fp asimd evtstrm aes crc32 asimddp\nCPU part\t: 0xd0c\n"


class TestProcFlags:
    def test_x86_flags_line(self):
        assert cpu._proc_flags(X86_AVX2, "x86") >= {"avx2", "fma", "sha_ni"}

    def test_arm_features_line(self):
        assert cpu._proc_flags(ARM, "arm") >= {"asimd", "asimddp"}

    def test_no_line_gives_nothing(self):
        assert cpu._proc_flags("processor : 0\n", "x86") == set()


class TestClassify:
    @pytest.mark.parametrize(
        ("text", "family", "expected"),
        [
            (X86_AVX2, "x86", "x86-avx2"),
            (X86_VNNI, "x86", "x86-avx512vnni"),
            ("flags : avx avx2 fma avx_vnni\n", "x86", "x86-avxvnni"),
            ("flags : avx avx2 fma avx512f avx512bw\n", "x86", "x86-avx512"),
            ("flags : sse4_2\n", "x86", "x86-sse"),
            (ARM, "arm", "arm-dotprod"),
            ("Features : fp asimd\n", "arm", "arm-neon"),
        ],
    )
    def test_known_values(self, text, family, expected):
        assert cpu._classify(family, cpu._proc_flags(text, family)) == expected

    def test_other_architecture(self):
        assert cpu._classify("other", set()) == "other-generic"

    @pytest.mark.parametrize(
        ("machine", "family"),
        [
            ("x86_64", "x86"),
            ("AMD64", "x86"),
            ("aarch64", "arm"),
            ("armv7l", "arm"),
            ("riscv64", "other"),
        ],
    )
    def test_family(self, machine, family):
        assert cpu._family(machine) == family


def test_this_machine_is_consistent():
    info = cpu.cpu_flags()
    assert info["class"] == cpu.isa_class()
    assert info["flags"] == sorted(info["flags"])
    family = cpu._family(info["machine"])
    assert set(info["flags"]) <= set(cpu.ISA_FLAGS.get(family, ()))
