"""Shared fixtures: the repository's fixtures directory, and a small labels file made once per session."""

from __future__ import annotations

import pathlib

import pytest

import clamber

REPO = pathlib.Path(__file__).resolve().parents[2]
FIXTURES = REPO / "fixtures"


@pytest.fixture(scope="session")
def labels(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    """400 labelled transitions of LEMUR IIb on the paper's wall (a few seconds)."""
    out = tmp_path_factory.mktemp("labels") / "labels.jsonl"
    outcome = clamber.label(clamber.Robot.lemur2b(), 400, out, seed=3, budget=5000)
    assert outcome["complete"] and outcome["written"] == 400
    return out


@pytest.fixture(scope="session")
def paper1_plan() -> clamber.Plan:
    plan = clamber.plan("paper-1")
    assert plan.found
    return plan


@pytest.fixture(scope="session")
def wall3m_plan() -> clamber.Plan:
    plan = clamber.plan("wall-3m")
    assert plan.found
    return plan
