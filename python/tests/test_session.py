"""Sessions from Python: goals of the user's own, typed events, the best tree, and an
ask-and-tell optimiser of one's own in BO's place, whose failures are error events that
leave the session usable."""

import numpy as np
import pytest

import betr
from conftest import solution_text


def budget(evaluations, **settings):
    return {"settings": {"seed": 1, "budget": {"evaluations": evaluations}, **settings}}


def test_a_session_reaches_the_users_own_goals():
    with betr.Session("cubes_and_bowl", config=budget(60)) as s:
        t = s.set_goals_text("put the green cube in the bowl")
        assert t.goals == ['"green cube" in "bowl"?'] and t.unparsed == []
        events = s.wait(t.run, timeout=120)
        kinds = [e.kind for e in events]
        assert kinds[-1] == "finished" and "planned" in kinds and "improved" in kinds
        improved = [e for e in events if e.kind == "improved"]
        assert isinstance(improved[0].tree, betr.Tree)
        assert improved[-1].success and improved[-1].goals_reached == 1
        assert repr(improved[0]).startswith("Improved(run=")
        with pytest.raises(AttributeError, match="no field 'nonsense'"):
            improved[0].nonsense
        tree, score = s.best()
        assert score.success and score.score == improved[-1].score
        assert s.simulate(tree).score == score.score
    with pytest.raises(betr.BetrError, match="closed"):
        s.send(tree)


def test_words_read_two_ways_or_not_at_all_are_reported():
    with betr.Session("cubes_and_bowl", config=budget(1)) as s:
        t = s.set_goals_text("put the green cube gently in the bowl and the blue cube next to it")
        assert t.unparsed == [
            {"line": "put the green cube gently in the bowl", "reason": 'words not understood: "gently"'}
        ]
        assert t.ambiguous == [
            {
                "line": "the blue cube next to it",
                "chosen": '"it" as "bowl"',
                "alternatives": ['"it" as "green cube"'],
            }
        ]


class RandomSearch:
    """Parameter vectors around the seed's, drawn with a seeded generator."""

    batch_size = 4

    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)
        self.told = []

    def start(self, seed, x0, variables):
        assert isinstance(seed, betr.Tree) and x0.shape == (len(variables),)
        self.x0 = x0

    def ask(self, n):
        assert n <= self.batch_size
        return [np.clip(self.x0 + self.rng.normal(0, 0.03, self.x0.shape), 0, 1) for _ in range(n)]

    def tell(self, results):
        for x, score in results:
            assert isinstance(x, np.ndarray) and isinstance(score, betr.Score)
            self.told.append(score.score)


def run_parameters(optimiser, evaluations):
    """A NO_GP run on tableware (the planned tree, then parameters only) with `optimiser`
    in BO's place."""
    config = budget(evaluations, variant="NO_GP")
    with betr.Session("tableware", config=config, optimiser=optimiser, role=betr.Role.PARAMETERS, name="random") as s:
        run = s.set_goals_text(betr.Task("tableware").goal_text).run
        return s.wait(run, timeout=300), s


def test_a_python_optimiser_improves_the_planned_tree():
    optimiser = RandomSearch(3)
    events, _ = run_parameters(optimiser, 41)
    improved = [e for e in events if e.kind == "improved"]
    seed = next(e for e in improved if e.method == "seed")
    ours = [e for e in improved if e.method == "random"]
    assert ours and ours[-1].score > seed.score, [(e.method, e.score) for e in improved]
    assert max(optimiser.told) == ours[-1].score
    finished = events[-1]
    assert finished.kind == "finished" and finished.evaluations == 41
    # The session evaluates the planned seed and its four other goal orders (tableware's;
    # docs/algorithms.md, "Goal order"), the optimiser's first step too (its start).
    assert len(optimiser.told) == 35


class FailingTell(RandomSearch):
    def tell(self, results):
        raise RuntimeError("the model diverged")


def test_an_exception_in_tell_is_an_error_event_and_the_session_goes_on():
    events, _ = run_parameters(FailingTell(1), 20)
    errors = [e for e in events if e.kind == "error"]
    assert errors and "tell: RuntimeError: the model diverged" in errors[0].message
    assert events[-1].kind == "finished" and events[-1].reason == "failed"
    with betr.Session("cubes_and_bowl", config=budget(5, variant="NO_GP"), optimiser=FailingTell(1), role=betr.Role.PARAMETERS) as s:
        s.set_goals_text("put the green cube in the bowl")
        s.wait(1, timeout=120)
        run = s.send(solution_text("cubes_and_bowl"))
        after = s.wait(run, timeout=120)
        assert after[-1].kind == "finished", "the session still takes commands"
        assert any(e.kind == "evaluated" for e in after)


def test_an_object_without_ask_and_tell_is_refused():
    with pytest.raises(TypeError, match="needs a method ask"):
        betr.Session("cubes_and_bowl", optimiser=object())
