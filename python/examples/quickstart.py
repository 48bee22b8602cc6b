"""The package in one page: plan paper-default, simulate wave3, a 20-run Monte Carlo study, and the
reference policy rolled through the Gymnasium environment; prints a small table.

    .venv/bin/python python/examples/quickstart.py
"""

import time

import gymnasium as gym
import numpy as np

import isac_uav_usv as iu


def main() -> None:
    rows = []

    t = time.perf_counter()
    plan = iu.plan("paper-default")
    rows.append(("plan paper-default", f"{plan.energy_kj['total']:.2f} kJ planned",
                 f"{len(plan.hover_points)} hover points, {plan.slots} slots, "
                 f"verified {plan.verify()['ok']}", time.perf_counter() - t))

    t = time.perf_counter()
    run = iu.simulate("wave3")
    s = run.summary
    rows.append(("simulate wave3", f"{s['realized_total_kj']:.2f} kJ realized",
                 f"{s['slots']} slots, overrun {s['energy_overrun_pct']:+.2f}%, "
                 f"min rate {np.min(run['rate']):.2f} bit/s/Hz", time.perf_counter() - t))

    t = time.perf_counter()
    study = iu.monte_carlo("paper-default", runs=20, seed=1)
    m = study.summary
    rows.append(("monte_carlo x20", f"{100 * m['success_rate']:.0f}% clean",
                 f"mean overrun {np.nanmean(study['overrun_pct']):+.2f}%",
                 time.perf_counter() - t))

    t = time.perf_counter()
    env = gym.make("isac_uav_usv/Inspection-v0", scenario="paper-default")
    obs, _ = env.reset(seed=0)
    total, steps, energy = 0.0, 0, 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(env.unwrapped.reference_action())
        total, steps = total + reward, steps + 1
        energy += sum(info["energy_j"].values())
        if terminated or truncated:
            break
    rows.append(("env reference policy", f"{energy / 1e3:.2f} kJ realized",
                 f"{steps} steps, return {total:.1f}, terminated {terminated}",
                 time.perf_counter() - t))

    width = max(len(r[0]) for r in rows)
    for name, value, detail, seconds in rows:
        print(f"{name:<{width}}  {value:<20} {detail}  ({seconds:.1f} s)")


if __name__ == "__main__":
    main()
