"""The rest of rlscript from Python: load, solve, run, check, evaluate, errors."""

import threading
import time

import numpy as np
import pytest

import rlscript
from conftest import ROOT, scenario

CLIFF = scenario("cliff_walking")
BAD = "grid {\n  S.G\n}\ntiles {\n  S start\n  . flor\n  G goal\n}\n"


def test_solve_gives_the_optimum_as_arrays():
    best = rlscript.load(CLIFF).solve()
    assert best.converged
    assert best.values.shape == (48,)
    assert best.q.shape == (48, 4)
    assert best.policy.dtype == np.int64
    assert best.values[36] == -13.0
    assert best.policy[36] == 0  # up, then along the edge
    assert best.policy[47] == -1  # the goal: no action
    assert np.isneginf(best.q[47]).all()


def test_solve_with_iterations_gives_cs188s_v_k():
    grid = rlscript.load(scenario("book_grid"))
    v1 = grid.solve(iterations=1).values.reshape(grid.rows, grid.cols)
    v2 = grid.solve(iterations=2).values.reshape(grid.rows, grid.cols)
    assert (v1[0, 3], v1[1, 3], v1[0, 2]) == (1.0, -1.0, 0.0)
    assert v2[0, 2] == pytest.approx(0.72)
    assert grid.solve(discount=0.5, iterations=2).values[2] == pytest.approx(0.4)


def test_solve_refuses_a_bad_discount():
    with pytest.raises(ValueError, match="between 0 and 1"):
        rlscript.load(CLIFF).solve(discount=1.5)


def test_run_returns_the_report_with_arrays_and_is_reproducible():
    cliff = rlscript.load(CLIFF)
    report = cliff.run(seed=3, episodes=40, runs=2, learner="q-learning")
    assert [l["name"] for l in report["learners"]] == ["q-learning"]
    learner = report["learners"][0]
    assert learner["episodes"] == 40
    assert learner["curve"]["return_mean"].shape == (40,)
    assert learner["mean_q"].shape == (48, 4)
    assert np.isnan(learner["mean_q"][47]).all()  # `null` in the JSON: not allowed
    assert len(learner["runs"]) == 2
    assert report["optimal"]["values"][36] == -13.0
    again = cliff.run(seed=3, episodes=40, runs=2, learner="q-learning")
    assert np.array_equal(
        learner["curve"]["return_mean"], again["learners"][0]["curve"]["return_mean"]
    )
    other = cliff.run(seed=4, episodes=40, runs=2, learner="q-learning")
    assert not np.array_equal(
        learner["curve"]["return_mean"], other["learners"][0]["curve"]["return_mean"]
    )


def test_run_checks_the_files_expectations():
    report = rlscript.load(CLIFF).run()
    assert report["passed"] is True
    assert [l["name"] for l in report["learners"]] == ["q-learning", "sarsa"]


def test_a_bad_override_raises_the_diagnostic():
    with pytest.raises(rlscript.ScenarioError) as caught:
        rlscript.load(CLIFF).run(learner="q-learrning")
    assert "did you mean `q-learning`?" in str(caught.value)
    assert [d["code"] for d in caught.value.diagnostics] == ["rlgrid::check::unknown_learner"]


def test_check_returns_the_diagnostics_as_dicts():
    assert rlscript.check(CLIFF) == []
    found = rlscript.check(BAD)
    assert [d["code"] for d in found] == ["rlgrid::check::unknown_tile_kind"]
    assert found[0]["labels"][0]["start"] == {"line": 6, "column": 5, "column_utf16": 5}
    assert found[0]["help"] == "did you mean `floor`?"
    missing = rlscript.check("no/such/file.rlgrid")
    assert [d["code"] for d in missing] == ["rlgrid::io::unreadable"]


def test_a_bad_file_raises_scenario_error_with_the_rendered_diagnostic():
    with pytest.raises(rlscript.ScenarioError) as caught:
        rlscript.make(BAD)
    error = caught.value
    assert isinstance(error, ValueError)
    message = str(error)
    assert "unknown tile kind `flor`" in message
    assert "<text>:6:5" in message
    assert "help: did you mean `floor`?" in message
    assert error.diagnostics[0]["code"] == "rlgrid::check::unknown_tile_kind"
    with pytest.raises(rlscript.ScenarioError, match="no such file"):
        rlscript.load("no/such/file.rlgrid")


def test_limits_are_keyword_arguments():
    with pytest.raises(rlscript.ScenarioError) as caught:
        rlscript.load(CLIFF, max_cells=10)
    assert "--max-cells" in str(caught.value)
    with pytest.raises(TypeError, match="unknown limit `max_cell`"):
        rlscript.load(CLIFF, max_cell=10)


def test_evaluate_scores_a_policy_exactly():
    best = rlscript.load(CLIFF).solve()
    score = rlscript.evaluate(CLIFF, best.policy)
    assert score == {
        "success_probability": 1.0,
        "expected_return": -13.0,
        "expected_length": 13.0,
        "optimal_success_probability": 1.0,
        "optimal_return": -13.0,
        "gap_to_optimum": 0.0,
        "converged": True,
    }
    assert rlscript.evaluate(CLIFF, best.q) == score


def test_evaluate_reports_a_policy_that_never_arrives():
    always_up = np.zeros(48, dtype=int)
    score = rlscript.evaluate(CLIFF, always_up)
    assert score["success_probability"] == 0.0
    assert score["expected_return"] is None
    assert score["expected_length"] is None
    assert score["gap_to_optimum"] is None


def test_evaluate_within_the_episode_limit():
    lake = rlscript.load(scenario("frozen_lake_4x4"))
    best = lake.solve()
    score = lake.evaluate(best.policy)
    # The file's comment: the optimum reaches the goal with probability 0.8235 without a
    # limit; within 100 steps a little less.
    assert 0.7 < score["success_probability"] < 0.8235
    assert score["success_probability"] == score["optimal_success_probability"]


def test_evaluate_refuses_a_malformed_policy():
    with pytest.raises(ValueError, match="48 states"):
        rlscript.evaluate(CLIFF, [0, 1, 2])
    with pytest.raises(ValueError, match="not one of the scenario's 4 actions"):
        rlscript.evaluate(CLIFF, np.full(48, 7))
    with pytest.raises(ValueError, match="one integer action per state"):
        rlscript.evaluate(CLIFF, np.zeros(48))


def test_training_releases_the_gil():
    # While a long run trains on another thread, this thread keeps running Python: with
    # the GIL held it could not take a single sample inside the run's interval.
    lake = rlscript.load(scenario("frozen_lake_8x8"))
    window = {}

    def train():
        window["start"] = time.perf_counter()
        lake.run(runs=2)
        window["end"] = time.perf_counter()

    worker = threading.Thread(target=train)
    worker.start()
    samples = []
    while worker.is_alive():
        samples.append(time.perf_counter())
    worker.join()
    inside = [t for t in samples if window["start"] < t < window["end"]]
    assert len(inside) > 1000


def test_report_lists_of_numbers_become_arrays_and_the_rest_stays():
    report = rlscript.load(CLIFF).run(episodes=10, runs=2, learner="sarsa")
    learner = report["learners"][0]
    assert learner["curve"]["runs"].dtype == np.int64
    assert learner["mean_values"].dtype == np.float64
    assert isinstance(learner["majority_policy"], list)
    assert learner["majority_policy"][47] is None
    assert report["scenario"]["actions"] == ["up", "right", "down", "left"]
    assert np.isnan(learner["agreement"][47])


def test_warnings_are_reported_but_do_not_stop_loading(tmp_path):
    path = ROOT / "tests/corpus/warn_no_terminal.rlgrid"
    codes = [d["code"] for d in rlscript.check(path)]
    assert codes == ["rlgrid::lint::no_terminal"]
    assert rlscript.check(path)[0]["severity"] == "warning"
    assert "rlgrid::lint::no_terminal" in rlscript.load(path).warnings
    assert rlscript.load(CLIFF).warnings == ""


def test_a_directory_is_not_a_scenario(tmp_path):
    with pytest.raises(rlscript.ScenarioError) as caught:
        rlscript.load(tmp_path)
    assert [d["code"] for d in caught.value.diagnostics] == ["rlgrid::io::unreadable"]
