"""Every line of the paper that the claims checklist cites states what the checklist says.

The paper's text is ``../shared/paper/csm-paper.txt``; a clone has no ``../shared``, so
this is not part of the default test run (``.ci/run`` runs this folder as a separate
step), and a missing paper fails every test here.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from reports.claims import CLAIMS

PAPER = Path(__file__).resolve().parents[2] / "shared" / "paper" / "csm-paper.txt"

CITED = [(claim.key, line, phrase) for claim in CLAIMS for line, phrase in claim.cited]


@pytest.fixture(scope="module")
def lines():
    if not PAPER.is_file():
        pytest.fail(f"The shared paper text is missing: {PAPER}")
    return PAPER.read_text(encoding="utf-8").splitlines()


@pytest.mark.parametrize(("key", "line", "phrase"), CITED, ids=[f"{k}:{n}" for k, n, _ in CITED])
def test_cited_line_holds_its_phrase(lines, key, line, phrase):
    assert 1 <= line <= len(lines), f"{key}: line {line} is past the end ({len(lines)} lines)"
    assert phrase in lines[line - 1], f"{key}: line {line} does not say {phrase!r}"


def test_each_phrase_is_on_one_line_only(lines):
    # A phrase repeated elsewhere would let a citation of the wrong line pass.
    for key, line, phrase in CITED:
        found = [n for n, text in enumerate(lines, start=1) if phrase in text]
        assert found == [line], (key, phrase, found)
