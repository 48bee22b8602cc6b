"""Time per step of the Gymnasium environment (the simulator's slot plus the beam design) under
a random policy, and of the reference policy's replanner, on a scenario.

    .venv/bin/python python/examples/bench_env.py [scenario] [steps]

Prints the median and mean time per step over whole episodes (a benchmark, not a test: the
figure depends on the machine and the build's profile).
"""

import statistics
import sys
import time

import numpy as np

from isac_uav_usv.env import InspectionEnv


def main() -> None:
    scenario = sys.argv[1] if len(sys.argv) > 1 else "paper-default"
    budget = int(sys.argv[2]) if len(sys.argv) > 2 else 5000
    env = InspectionEnv(scenario)
    env.action_space.seed(0)
    times, episodes, seed = [], 0, 0
    while len(times) < budget:
        env.reset(seed=seed)
        seed += 1
        episodes += 1
        while True:
            a = env.action_space.sample()
            t = time.perf_counter()
            _, _, terminated, truncated, _ = env.step(a)
            times.append(time.perf_counter() - t)
            if terminated or truncated:
                break
    ms = [1e3 * x for x in times]
    print(f"{scenario}: random policy, {len(ms)} steps in {episodes} episodes: "
          f"median {statistics.median(ms):.3f} ms, mean {statistics.fmean(ms):.3f} ms, "
          f"p99 {np.percentile(ms, 99):.3f} ms per step")
    env.reset(seed=0)
    ref, steps = [], 0
    while True:
        t = time.perf_counter()
        a = env.reference_action()
        ref.append(time.perf_counter() - t)
        _, _, terminated, truncated, _ = env.step(a)
        steps += 1
        if terminated or truncated:
            break
    print(f"{scenario}: reference policy's replanner, {steps} steps: "
          f"median {1e3 * statistics.median(ref):.2f} ms per action")


if __name__ == "__main__":
    main()
