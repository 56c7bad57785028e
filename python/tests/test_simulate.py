"""Episodes from Python: the CLI's figures to the last digit, batches equal to one by one,
Ctrl-C ending a batch cleanly, replays, and the parameter vector as numpy arrays."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import betr
from conftest import SOLUTIONS, STUDY_TASKS, solution_text


@pytest.mark.parametrize("name", STUDY_TASKS)
def test_simulate_gives_the_clis_figures(name, simulate_cli):
    task = betr.Task(name)
    score = task.simulate(solution_text(name))
    cli = simulate_cli(name, SOLUTIONS / f"{name}.bt")
    assert score.score == cli["score"]
    assert score.true_score == cli["true_score"]
    assert score.normalised == cli["normalised"]
    assert score.success == cli["success"] is True
    assert score.ticks == cli["ticks"]
    assert score.end == cli["end"]
    assert score.breakdown == cli["breakdown"]
    assert score.goals_reached == cli["goals_reached"] == cli["goals"] == len(score.goals)
    assert score.metrics["net_score"] == cli["net_score"]


def variants(task, n):
    """`n` trees: the solution with its parameter vector moved at random (seeded)."""
    tree = task.parse(solution_text(task.name))
    x = task.encode(tree)
    rng = np.random.default_rng(5)
    return [task.decode(tree, np.clip(x + rng.normal(0, 0.05, x.shape), 0, 1)) for _ in range(n)]


def test_a_batch_equals_one_by_one_on_any_thread_count():
    task = betr.Task("cubes_and_bowl")
    trees = variants(task, 12)
    one_by_one = [task.simulate(t) for t in trees]
    for threads in (1, 2, None):
        batch = task.simulate_batch(trees, threads=threads)
        assert [s.score for s in batch] == [s.score for s in one_by_one], threads
        assert [s.breakdown for s in batch] == [s.breakdown for s in one_by_one]
    assert len({s.score for s in one_by_one}) > 1, "the variants differ"


def test_a_bad_tree_in_a_batch_is_named_by_its_index():
    task = betr.Task("cubes_and_bowl")
    good = solution_text("cubes_and_bowl")
    with pytest.raises(betr.TreeError, match=r"^tree 2: .*fly"):
        task.simulate_batch([good, good, 's( fly to "bowl"! )'])
    with pytest.raises(ValueError, match="betr.Tree or a string form, not int"):
        task.simulate(3)


def test_ctrl_c_ends_a_batch_with_keyboard_interrupt():
    task = betr.Task("cubes_and_bowl")
    trees = [solution_text("cubes_and_bowl")] * 4000
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        task.simulate_batch(trees, threads=2)
    stopped = time.monotonic() - start
    timer.join()
    # The whole batch takes several seconds; the interrupt ends it within a chunk.
    assert stopped < 2.5, stopped
    assert task.simulate(trees[0]).success, "the task still works afterwards"


def test_a_replay_has_a_frame_a_tick_ending_as_the_episode():
    task = betr.Task("cubes_and_bowl")
    tree = task.parse(solution_text("cubes_and_bowl"))
    frames = task.replay(tree)
    score = task.simulate(tree)
    assert [f.tick for f in frames] == list(range(1, len(frames) + 1))
    assert frames[-1].root == "success"
    assert any(f.held == "green cube" for f in frames)
    assert all(isinstance(s, betr.NodeStatus) for s in frames[0].statuses)
    assert frames[0].statuses[0] == betr.NodeStatus(node=0, status="running")
    assert {o.name for o in frames[-1].objects} >= {"green cube", "bowl"}
    assert len(task.replay(tree, every=10)) == len(frames) // 10 + (len(frames) % 10 != 0)
    assert score.ticks >= len(frames)
    with pytest.raises(betr.BetrError, match="every"):
        task.replay(tree, every=0)


def test_the_parameter_vector_is_a_numpy_array_that_decodes_back():
    task = betr.Task("cubes_and_bowl")
    tree = task.parse(solution_text("cubes_and_bowl"))
    x = task.encode(tree)
    variables = task.variables(tree)
    assert isinstance(x, np.ndarray) and x.dtype == np.float64
    assert x.shape == (len(variables),) and ((0 <= x) & (x <= 1)).all()
    assert task.decode(tree, x) == tree, "an unmoved vector is the tree itself"
    assert variables[0].param in ("target", "offset", "angle", "position", "yaw")
    moved = task.decode(tree, np.zeros_like(x))
    assert moved != tree and task.encode(moved).max() < x.max() + 1e-9
    bad = x.copy()
    bad[1] = np.nan
    with pytest.raises(ValueError, match=r"x\[1\] is NaN"):
        task.decode(tree, bad)
    with pytest.raises(ValueError, match="variables"):
        task.decode(tree, x[:-1])


def test_an_unknown_task_is_a_task_error_naming_it():
    for make in (betr.Task, betr.Session):
        with pytest.raises(betr.TaskError, match="no_such_task"):
            make("no_such_task")


def test_a_failing_action_is_named_with_the_worlds_message():
    task = betr.Task("cubes_and_bowl")
    # Placing a cube the robot does not hold: the world refuses on the first tick.
    bad = 's( place "red cube" in "bowl"! )'
    score = task.simulate(bad)
    assert score.end == "failure" and score.failed_action == 'place "red cube" in "bowl"!'
    assert score.failure == "Object not grasped", score.failure
    assert task.simulate(solution_text("cubes_and_bowl")).failure is None
    batch = task.simulate_batch([bad], threads=1)
    assert (batch[0].failure, batch[0].failed_action) == (score.failure, score.failed_action)
