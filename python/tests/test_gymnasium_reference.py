"""rlscript's FrozenLake and CliffWalking against Gymnasium's own environments."""

import math
from collections import Counter

import gymnasium
import pytest

import rlscript
from conftest import scenario, variant

DETERMINISTIC = ("dynamics slippery", "dynamics deterministic")
# Gymnasium 1.4 has CliffWalking-v1; 1.1, the newest for Python 3.9, has CliffWalking-v0
# (the same model, `is_slippery` included).
CLIFF = "CliffWalking-v1" if "CliffWalking-v1" in gymnasium.registry else "CliffWalking-v0"

# (rlscript scenario, Gymnasium id and keyword arguments)
CASES = {
    "frozen-lake-4x4-slippery": (
        scenario("frozen_lake_4x4"),
        ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True}),
    ),
    "frozen-lake-4x4": (
        variant("frozen_lake_4x4", *DETERMINISTIC),
        ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": False}),
    ),
    "frozen-lake-8x8-slippery": (
        scenario("frozen_lake_8x8"),
        ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}),
    ),
    "frozen-lake-8x8": (
        variant("frozen_lake_8x8", *DETERMINISTIC),
        ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": False}),
    ),
    "cliff-walking": (
        scenario("cliff_walking"),
        (CLIFF, {}),
    ),
    "cliff-walking-slippery": (
        variant("cliff_walking", "dynamics deterministic", "dynamics slippery"),
        (CLIFF, {"is_slippery": True}),
    ),
}


def reference(gym_id, kwargs):
    try:
        return gymnasium.make(gym_id, **kwargs).unwrapped
    except TypeError as error:
        pytest.skip(f"this gymnasium's {gym_id} does not take {sorted(kwargs)}: {error}")


def merged(outcomes):
    """Gymnasium lists an outcome once per slip; sum those that lead to the same place."""
    total = Counter()
    for prob, nxt, reward, terminated in outcomes:
        total[(int(nxt), float(reward), bool(terminated))] += prob
    return total


@pytest.mark.parametrize("case", CASES)
def test_p_equals_gymnasium_entry_by_entry(case):
    source, (gym_id, kwargs) = CASES[case]
    ours = rlscript.make(source).unwrapped
    theirs = reference(gym_id, kwargs)
    assert ours.observation_space == theirs.observation_space
    assert ours.action_space == theirs.action_space
    terminal = set(rlscript.load(source).export()["terminal"])
    compared = 0
    for s in range(theirs.observation_space.n):
        for a in range(theirs.action_space.n):
            if s in terminal:
                # rlscript gives a terminal state no outcomes; Gymnasium a self-loop
                # (FrozenLake) or moves nobody makes (CliffWalking's goal).
                assert ours.P[s][a] == []
                continue
            want = merged(theirs.P[s][a])
            got = merged(ours.P[s][a])
            assert got.keys() == want.keys(), (s, a)
            for key in want:
                assert got[key] == pytest.approx(want[key], abs=1e-12), (s, a, key)
            compared += 1
    n_states, n_actions = theirs.observation_space.n, theirs.action_space.n
    assert len(terminal) < n_states / 2
    assert compared == (n_states - len(terminal)) * n_actions
    assert ours.initial_state_distrib.tolist() == pytest.approx(
        list(theirs.initial_state_distrib)
    )


def chi_square_sf(x, df):
    """P(X > x) for a chi-square variable with `df` degrees of freedom (an integer)."""
    if df % 2 == 0:
        term, total = 1.0, 1.0
        for k in range(1, df // 2):
            term *= (x / 2) / k
            total += term
        return math.exp(-x / 2) * total
    total = math.erfc(math.sqrt(x / 2))
    term = math.sqrt(2 * x / math.pi) * math.exp(-x / 2)
    for k in range(1, (df + 1) // 2):
        total += term
        term *= x / (2 * k + 1)
    return total


def test_the_chi_square_tail_is_right():
    # Values of scipy.stats.chi2.sf.
    assert chi_square_sf(3.841458820694124, 1) == pytest.approx(0.05, rel=1e-9)
    assert chi_square_sf(5.991464547107979, 2) == pytest.approx(0.05, rel=1e-9)
    assert chi_square_sf(16.26623619623813, 3) == pytest.approx(0.001, rel=1e-9)
    assert chi_square_sf(18.46682695290317, 4) == pytest.approx(0.001, rel=1e-9)


def homogeneity_p(a, b):
    """The p-value of Pearson's chi-square test that two samples share a distribution."""
    keys = sorted(set(a) | set(b))
    n_a, n_b = sum(a.values()), sum(b.values())
    statistic = 0.0
    for key in keys:
        column = a[key] + b[key]
        for counts, n in ((a, n_a), (b, n_b)):
            expected = column * n / (n_a + n_b)
            statistic += (counts[key] - expected) ** 2 / expected
    return chi_square_sf(statistic, (len(keys) - 1))


def test_the_homogeneity_test_tells_samples_apart():
    same = Counter({"a": 3300, "b": 3350, "c": 3350})
    assert homogeneity_p(same, same) == pytest.approx(1.0)
    # 36% against 33% of 10,000 draws is beyond chance.
    skewed = Counter({"a": 3600, "b": 3200, "c": 3200})
    assert homogeneity_p(same, skewed) < 0.001


def sample(env, state, action, steps, seed):
    env.reset(seed=seed)
    seen = Counter()
    for _ in range(steps):
        env.s = state
        obs, reward, terminated, _, _ = env.step(action)
        seen[(int(obs), float(reward), bool(terminated))] += 1
    return seen


@pytest.mark.parametrize(
    "case, state, action",
    [
        ("frozen-lake-4x4-slippery", 14, 1),
        ("frozen-lake-4x4-slippery", 6, 0),
        ("frozen-lake-8x8-slippery", 0, 3),
        ("frozen-lake-8x8-slippery", 50, 2),
        ("cliff-walking-slippery", 36, 0),
        ("cliff-walking-slippery", 25, 2),
    ],
)
def test_10000_sampled_steps_agree_with_gymnasium(case, state, action):
    source, (gym_id, kwargs) = CASES[case]
    ours = sample(rlscript.make(source).unwrapped, state, action, 10_000, seed=1)
    theirs = sample(reference(gym_id, kwargs), state, action, 10_000, seed=2)
    assert len(theirs) >= 2, "a state and action with a choice of outcomes"
    assert ours.keys() == theirs.keys()
    assert homogeneity_p(ours, theirs) > 0.001
