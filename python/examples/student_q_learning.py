"""A student's tabular Q-learning on the cliff, scored exactly against the optimum."""
import numpy as np
import rlscript

env = rlscript.make("scenarios/cliff_walking.rlgrid")
q = np.zeros((env.observation_space.n, env.action_space.n))
rng = np.random.default_rng(0)
alpha, epsilon, gamma = 0.5, 0.1, 1.0
for episode in range(500):
    state, _ = env.reset(seed=0 if episode == 0 else None)
    done = False
    while not done:
        explore = rng.random() < epsilon
        action = int(rng.integers(4)) if explore else int(np.argmax(q[state]))
        next_state, reward, terminated, truncated, _ = env.step(action)
        target = reward + gamma * (0.0 if terminated else q[next_state].max())
        q[state, action] += alpha * (target - q[state, action])
        state, done = next_state, terminated or truncated

score = rlscript.evaluate("scenarios/cliff_walking.rlgrid", q)
print(f"success probability {score['success_probability']:.4f}")
print(f"expected return {score['expected_return']:.2f} (optimum {score['optimal_return']:.2f})")
