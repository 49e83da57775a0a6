"""Steps per second of `env.step` from Python, rlscript's FrozenLake against Gymnasium's,
and of the batch API (`rlscript.load(path).run()`), where the native speed is.

Run by hand from the repository (`python python/examples/bench_step.py`); never by the
tests. Each figure is the best of five repetitions.
"""

import os
import time

import gymnasium
import rlscript

STEPS = 200_000


def steps_per_second(env, steps=STEPS):
    best = 0.0
    for repetition in range(5):
        env.reset(seed=repetition)
        actions = [i % 4 for i in range(steps)]
        start = time.perf_counter()
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        best = max(best, steps / (time.perf_counter() - start))
    return best


def batch_steps_per_second(path):
    best = 0.0
    scenario = rlscript.load(path)
    for repetition in range(5):
        report = scenario.run(seed=repetition + 1)
        for learner in report["learners"]:
            best = max(best, learner["total_steps"] / learner["train_seconds"])
    return best


def main():
    rows = [
        ("gymnasium FrozenLake-v1 (unwrapped)", gymnasium.make("FrozenLake-v1").unwrapped),
        ("rlscript frozen_lake_4x4 (make)", rlscript.make("scenarios/frozen_lake_4x4.rlgrid")),
        ("gymnasium FrozenLake-v1 (gymnasium.make)", gymnasium.make("FrozenLake-v1")),
    ]
    rlscript.register("scenarios/frozen_lake_4x4.rlgrid", id="FrozenLake-rlgrid-v0")
    rows.append(("rlscript frozen_lake_4x4 (gymnasium.make)", gymnasium.make("FrozenLake-rlgrid-v0")))
    print(f"load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores")
    for name, env in rows:
        print(f"{name:45} {steps_per_second(env) / 1e3:8.0f} k steps/s")
    batch = batch_steps_per_second("scenarios/frozen_lake_8x8.rlgrid")
    print(f"{'rlscript frozen_lake_8x8 run() (batch)':45} {batch / 1e6:8.1f} M steps/s")


if __name__ == "__main__":
    main()
