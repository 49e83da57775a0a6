"""The Python in docs/python.md and README.md is the example that runs, with its output."""

import contextlib
import io
import re
import subprocess
import sys

import pytest

from conftest import ROOT

EXAMPLE = "python/examples/student_q_learning.py"
DOCS = ["docs/python.md", "README.md"]


def fenced_after(lines, i, language):
    """The body of the fenced block that opens on the line after `i`."""
    assert lines[i + 1].strip() == f"```{language}", f"line {i + 2}: not a ```{language} fence"
    body = []
    for line in lines[i + 2 :]:
        if line.strip() == "```":
            return "".join(l + "\n" for l in body)
        body.append(line)
    raise AssertionError(f"line {i + 2}: the block is not closed")


def marked(doc):
    """(marker, block) for each `<!-- ... -->` marker that stands above a fence."""
    lines = (ROOT / doc).read_text().splitlines()
    found = []
    for i, line in enumerate(lines):
        m = re.fullmatch(r"<!-- (.*) -->", line.strip())
        if m and i + 1 < len(lines) and lines[i + 1].startswith("```"):
            language = lines[i + 1].strip()[3:]
            found.append((m.group(1), language, fenced_after(lines, i, language), i))
    return found


def run_example():
    done = subprocess.run(
        [sys.executable, EXAMPLE], cwd=ROOT, capture_output=True, text=True, check=True
    )
    return done.stdout


@pytest.mark.parametrize("doc", DOCS)
def test_the_student_example_and_its_output_are_the_real_ones(doc):
    blocks = marked(doc)
    code = [b for m, lang, b, _ in blocks if m == EXAMPLE and lang == "python"]
    output = [b for m, lang, b, _ in blocks if m == f"output of: python {EXAMPLE}"]
    assert code == [(ROOT / EXAMPLE).read_text()]
    assert output == [run_example()]


def test_the_student_example_reaches_the_optimum():
    lines = run_example().splitlines()
    assert lines == ["success probability 1.0000", "expected return -13.00 (optimum -13.00)"]


def test_each_python_block_marked_with_its_output_prints_it():
    lines = (ROOT / "docs/python.md").read_text().splitlines()
    checked = 0
    for marker, language, expected, i in marked("docs/python.md"):
        if marker != "output of: the python above":
            continue
        above = max(j for j in range(i) if lines[j].strip() == "```python")
        code = fenced_after(lines, above - 1, "python")
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            exec(compile(code, f"docs/python.md:{above + 1}", "exec"), {})
        assert printed.getvalue() == expected
        checked += 1
    assert checked >= 1


@pytest.mark.parametrize("doc", DOCS)
def test_every_python_block_runs(doc):
    lines = (ROOT / doc).read_text().splitlines()
    starts = [i for i, line in enumerate(lines) if line.strip() == "```python"]
    assert starts, f"{doc} has no python block"
    for i in starts:
        code = fenced_after(lines, i - 1, "python")
        with contextlib.redirect_stdout(io.StringIO()):
            exec(compile(code, f"{doc}:{i + 1}", "exec"), {"__name__": "__docs__"})
