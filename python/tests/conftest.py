"""Shared by the tests: the repository's scenarios, and variants of them as text."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.rlgrid"))


def scenario(name: str) -> Path:
    return ROOT / "scenarios" / f"{name}.rlgrid"


def variant(name: str, old: str, new: str) -> str:
    """The text of a shipped scenario with one line changed (it must be there)."""
    text = scenario(name).read_text()
    assert old in text, f"`{old}` is not in {name}.rlgrid"
    return text.replace(old, new)


@pytest.fixture(autouse=True)
def _run_in_the_repository(monkeypatch):
    # The examples and the docs name scenarios relative to the repository.
    monkeypatch.chdir(ROOT)
