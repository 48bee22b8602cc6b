"""The Gymnasium environment ``isac_uav_usv/Inspection-v0``: the co-simulator one slot per step.

A policy sets both vehicles' velocities and whether the slot senses; the Rapier world steps one
slot through the true current, and the slot's beams are designed optimally for the positions
reached (the link at Γ_c for the channel state's ε-quantile, the rest of ``p_max`` to the target
still short that is cheapest to sense from there, in closed form), so a policy learns
trajectories and hover decisions while the radio stays exact.

The in-loop replanner flying the paper's plan is the reference policy:
``env.unwrapped.reference_action()``. Stepping with exactly that action flies the replanner's
whole command, its beams included, so that the reference episode is ``sim run``'s closed loop
slot for slot.
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native

#: Observation entries before the per-target block, and per target.
HEADER_LEN = 13
PER_TARGET = 4
#: Every observation entry is clipped to plus or minus this.
OBSERVATION_BOUND = 10.0


class InspectionEnv(gym.Env):
    """One inspection mission of a scenario, one slot per step.

    Observation (float32, ``13 + 4 * max_targets``, each entry clipped to [-10, 10]; ``L`` is the scenario's size, the largest
    distance of the start or a target from the end point):

    ======== ==========================================================================
    0-1      UAV position minus the end point, over ``L``
    2-3      USV position minus the end point, over ``L``
    4-5      UAV velocity over ``v_uav_max``
    6-7      USV velocity over ``v_usv_max``
    8-9      the current (the planner's model) at the USV over ``v_usv_max``
    10       link headroom: ``p_max`` over the power the link alone needs, in 10 dB
    11       time left: 1 - slot / ``max_slots``
    12       fraction of the targets still short
    13+4k    target k: position minus the UAV's over ``L`` (2), fraction of its requirement
             still missing, 1 (0 in the padding)
    ======== ==========================================================================

    Action (float32, 5, each in [-1, 1]): the UAV's velocity over ``v_uav_max`` (2), the USV's
    over ``v_usv_max`` (2; held over the ground against the current), and sense (> 0: the UAV
    hovers, at most ``sensing_speed_max``, and the slot senses).

    Reward: minus the slot's energy over ``energy_scale_j`` (by default the UAV's hover power
    over one slot), minus ``rate_penalty`` if the rate fell below Γ_c, minus
    ``collision_penalty`` for a hull contact or the USV inside a safety circle; at the end,
    minus ``unsensed_penalty`` per target times the fraction of its requirement missing, and at
    truncation minus ``distance_penalty`` times both vehicles' distance to the end over ``L``.

    Terminated when both vehicles are within ``arrive_radius`` of the end with every target
    sensed; truncated at ``max_slots`` (twice the paper's plan by default). ``info`` carries the
    slot's constraint flags (``rate_ok``, ``power_ok``, ``speed_ok``, ``clearance``,
    ``contact``), its energy split, rate, the targets sensed and still short.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario: Any = "paper-default", **options: Any):
        from . import load_scenario

        self.scenario = load_scenario(scenario)
        self._env = _native.NativeEnv(self.scenario, options or None)
        n = self._env.observation_len
        self.max_targets = (n - HEADER_LEN) // PER_TARGET
        bound = np.float32(OBSERVATION_BOUND)
        self.observation_space = spaces.Box(-bound, bound, shape=(n,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(5,), dtype=np.float32)

    @property
    def plan(self):
        """The paper's plan the reference policy flies (:class:`isac_uav_usv.Plan`)."""
        return self._env.plan

    @property
    def options(self) -> dict:
        """The environment's options, resolved."""
        return self._env.options

    @property
    def max_slots(self) -> int:
        """Slots after which an episode is truncated."""
        return self._env.max_slots

    @property
    def state(self) -> dict:
        """Both vehicles' positions and velocities."""
        return self._env.state

    @property
    def sensed(self) -> np.ndarray:
        """Each target's cumulative realized sensing SNR so far (linear)."""
        return self._env.sensed

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts an episode. The episode's true current noise and link fading are drawn from
        the seed (Gymnasium's ``np_random``, seeded by ``seed``)."""
        super().reset(seed=seed)
        truth_seed = int(self.np_random.integers(0, 2**63 - 1))
        obs = self._env.reset(truth_seed)
        return obs, {"slot": 0, "truth_seed": truth_seed}

    def step(self, action):
        """One slot: ``(observation, reward, terminated, truncated, info)``."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        return self._env.step(a.tolist())

    def reference_action(self) -> np.ndarray:
        """The reference policy's action for the coming slot: the paper's in-loop replanner."""
        return np.asarray(self._env.reference_action(), dtype=np.float32)


gym.register(id="isac_uav_usv/Inspection-v0", entry_point="isac_uav_usv.env:InspectionEnv")
