"""Shared fixtures: the workspace's paths and the `simulate` example, whose figures the
package must reproduce."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SOLUTIONS = ROOT / "bt-sim" / "tasks" / "solutions"
STUDY_TASKS = ["cubes_and_bowl", "tableware", "trashpicking"]


def solution_text(task: str) -> str:
    return (SOLUTIONS / f"{task}.bt").read_text()


@pytest.fixture(scope="session")
def simulate_cli():
    """Runs the `simulate` example (BETR_SIMULATE names its binary; else cargo builds it)
    and returns its --json output as a dict."""
    binary = os.environ.get("BETR_SIMULATE")
    base = [binary] if binary else ["cargo", "run", "-q", "--release", "--example", "simulate", "--"]

    def run(task: str, tree_path: pathlib.Path) -> dict:
        out = subprocess.run(
            base + ["--task", task, "--tree", str(tree_path), "--json"],
            cwd=ROOT,
            check=True,
            capture_output=True,
            text=True,
        )
        return json.loads(out.stdout)

    return run
