"""The environment follows Gymnasium's API and the file's exact dynamics."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import rlscript
from conftest import SCENARIOS, scenario

TINY = """grid {
  S.G
  .H.
}
tiles {
  S start
  . floor
  G goal reward 1
  H hole
}
actions up right down left
dynamics deterministic
episode limit 3 steps
"""


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_check_env_passes_on_every_shipped_scenario(path):
    for mode in (None, "ansi", "rgb_array"):
        env = rlscript.make(path, render_mode=mode)
        assert isinstance(env, gymnasium.Env)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env, skip_render_check=False)
        # The checker warns where it finds a problem; the only warning allowed says that
        # an environment made without `gymnasium.make` has no spec to remake it from.
        assert [str(w.message) for w in caught if "spec" not in str(w.message)] == []


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_check_env_passes_through_gymnasium_make(path):
    rlscript.register(path, id=f"{path.stem}-check-v0")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gymnasium.make(f"{path.stem}-check-v0").unwrapped)
    assert [str(w.message) for w in caught] == []


def test_spaces_follow_the_model():
    env = rlscript.make(scenario("cliff_walking"))
    assert env.observation_space == gymnasium.spaces.Discrete(48)
    assert env.action_space == gymnasium.spaces.Discrete(4)
    assert env.metadata["render_fps"] > 0
    assert env.scenario.actions == ["up", "right", "down", "left"]


def test_p_is_the_export():
    scn = rlscript.load(scenario("frozen_lake_8x8"))
    env = rlscript.make(scn)
    exported = scn.export()["P"]
    assert len(env.unwrapped.P) == len(exported) == 64
    for s, row in enumerate(exported):
        for a, outcomes in enumerate(row):
            assert env.unwrapped.P[s][a] == [tuple(o) for o in outcomes]


def test_a_seed_reproduces_an_episode():
    def episode(seed):
        env = rlscript.make(scenario("frozen_lake_8x8"))
        env.action_space.seed(seed)
        trace = [env.reset(seed=seed)[0]]
        for _ in range(200):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            trace.append((obs, reward, terminated, truncated, info["prob"]))
            if terminated or truncated:
                break
        return trace

    assert episode(7) == episode(7)
    assert episode(7) != episode(8)


def test_reset_draws_the_start_from_the_start_distribution():
    env = rlscript.make("grid {\n  SS\n  .G\n}\ntiles {\n  S start\n  . floor\n  G goal\n}\n")
    assert env.initial_state_distrib.tolist() == [0.5, 0.5, 0.0, 0.0]
    starts = [env.reset(seed=seed)[0] for seed in range(200)]
    assert set(starts) == {0, 1}
    assert 60 < starts.count(0) < 140


def test_terminated_on_the_goal_and_truncated_at_the_episode_limit():
    env = rlscript.make(TINY)
    assert env.reset(seed=0)[0] == 0
    assert env.step(1)[:4] == (1, 0.0, False, False)
    assert env.step(1)[:4] == (2, 1.0, True, False)
    env.reset(seed=0)
    env.step(3)
    env.step(3)
    obs, reward, terminated, truncated, _ = env.step(3)
    assert (obs, terminated, truncated) == (0, False, True)


def test_the_episode_limit_can_be_overridden():
    env = rlscript.make(TINY, episode_limit=None)
    env.reset(seed=0)
    assert not any(env.step(3)[3] for _ in range(10))


def test_the_cliff_sends_the_agent_back_without_ending_the_episode():
    env = rlscript.make(scenario("cliff_walking"))
    assert env.reset(seed=0)[0] == 36
    obs, reward, terminated, truncated, info = env.step(1)
    assert (obs, reward, terminated, truncated, info["prob"]) == (36, -100.0, False, False, 1.0)


def test_a_disallowed_action_is_a_no_op_and_the_mask_says_so():
    env = rlscript.make(scenario("book_grid"))
    exit_action = env.scenario.actions.index("exit")
    state, info = env.reset(seed=0)
    assert info["action_mask"][exit_action] == 0
    assert env.step(exit_action)[:4] == (state, 0.0, False, False)
    with pytest.raises(ValueError):
        env.step(env.action_space.n)


def test_info_prob_is_the_probability_in_p():
    env = rlscript.make(scenario("frozen_lake_4x4"))
    env.reset(seed=3)
    for _ in range(50):
        s = env.s
        obs, reward, terminated, truncated, info = env.step(2)
        matches = [o for o in env.P[s][2] if o[1] == obs and o[2] == reward]
        assert [o[0] for o in matches] == [info["prob"]]
        if terminated or truncated:
            env.reset()


def test_ansi_shows_the_map_with_the_agent():
    env = rlscript.make(TINY, render_mode="ansi")
    env.reset(seed=0)
    env.step(2)
    assert env.render() == "  (down)\nS.G\n\x1b[41m.\x1b[0mH.\n"


def test_rgb_array_is_an_image_of_the_map():
    env = rlscript.make(TINY, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8
    assert frame.shape == (128, 192, 3)
    cell = 64
    agent = frame[cell // 2, cell // 2]
    floor = frame[cell // 2, cell + cell // 2]
    goal = frame[cell // 2, 2 * cell + cell // 2]
    hole = frame[cell + cell // 2, cell + cell // 2]
    assert len({tuple(c) for c in (agent, floor, goal, hole)}) == 4
    assert tuple(goal) == (0, 140, 70)
    assert tuple(hole) == (200, 30, 30)
    env.step(1)
    assert tuple(env.render()[cell // 2, cell + cell // 2]) == tuple(agent)


def test_render_without_a_mode_warns_and_returns_nothing():
    env = rlscript.make(TINY)
    env.reset(seed=0)
    with pytest.warns(UserWarning):
        assert env.render() is None


def test_an_unknown_render_mode_is_refused():
    with pytest.raises(ValueError, match="render_mode"):
        rlscript.make(TINY, render_mode="human")


def test_registration_works_with_gymnasium_make_and_its_wrappers():
    rlscript.register(scenario("cliff_walking"), id="Cliff-rlgrid-v0")
    env = gymnasium.make("Cliff-rlgrid-v0", max_episode_steps=5)
    assert isinstance(env.unwrapped, rlscript.RlgridEnv)
    env.reset(seed=0)
    ends = [env.step(0)[3] for _ in range(5)]
    assert ends == [False, False, False, False, True]
    wrapped = gymnasium.wrappers.RecordEpisodeStatistics(
        gymnasium.make("Cliff-rlgrid-v0", render_mode="ansi")
    )
    wrapped.reset(seed=0)
    assert "\x1b[41m" in wrapped.render()


def test_a_stochastic_reward_is_drawn_from_the_envs_generator():
    noisy = TINY.replace("episode limit 3 steps", "step reward choice(-1 with 0.5, -2 with 0.5)")
    env = rlscript.make(noisy, episode_limit=None)

    def rewards(seed):
        env.reset(seed=seed)
        return [env.step(3)[1] for _ in range(200)]

    assert rewards(5) == rewards(5)
    assert set(rewards(5)) == {-1.0, -2.0}
    assert 60 < rewards(5).count(-1.0) < 140
    assert env.P[0][3] == [(1.0, 0, -1.5, False)]


def test_vector_environments_agree_in_a_process_and_across_processes():
    rlscript.register(scenario("frozen_lake_4x4"), id="Lake-rlgrid-vector-v0")

    def trace(mode):
        envs = gymnasium.make_vec("Lake-rlgrid-vector-v0", num_envs=3, vectorization_mode=mode)
        try:
            steps = [envs.reset(seed=1)[0].tolist()]
            for action in [1, 2, 2, 1, 1, 2, 1, 2]:
                obs, reward, terminated, truncated, _ = envs.step([action] * 3)
                steps.append((obs.tolist(), reward.tolist(), terminated.tolist()))
            return steps
        finally:
            envs.close()

    sync = trace("sync")
    assert sync == trace("async")
    assert len({tuple(obs) for obs, _, _ in sync[1:]}) > 1


def test_a_copy_of_an_environment_goes_on_exactly_like_it():
    import copy
    import pickle

    env = rlscript.make(scenario("frozen_lake_8x8"), max_cells=100)
    env.reset(seed=11)
    for action in [1, 2, 2]:
        env.step(action)
    actions = [1, 2, 1, 2, 1, 2, 2, 1, 1, 1]

    def trace(e):
        return [(o, r, t, u, info["prob"]) for o, r, t, u, info in map(e.step, actions)]

    twins = [copy.deepcopy(env), pickle.loads(pickle.dumps(env))]
    for twin in twins:
        assert twin._model.file == env._model.file
        assert twin._model.limits["max_cells"] == 100
    assert [trace(t) for t in twins] == [trace(env)] * 2
