"""Plan, simulate and study the ISAC UAV-USV inspection team from Python.

The planner and the Rapier co-simulator are the project's Rust crates; this package calls them
directly (no CLI, no files unless asked). Every call that plans or simulates releases the GIL.

>>> import isac_uav_usv as iu
>>> s = iu.load_scenario("paper-default")
>>> p = iu.plan(s)
>>> p.verify()["ok"]
True
>>> slots = iu.simulate(p)
>>> round(slots.summary["energy_overrun_pct"], 1) < 10
True

Errors: bad input (an unknown scenario, a key out of range, NaN, a bad action) raises
``ValueError`` with the CLI's one-line message, which names the field and its allowed range;
a plan that fails raises :class:`PlanError`.
"""

from __future__ import annotations

import math
import os
from typing import Any, Iterable, Mapping, Optional, Union

from . import _native
from ._native import PlanError, Plan, Scenario

__all__ = [
    "PlanError",
    "Plan",
    "Scenario",
    "Table",
    "scenarios",
    "load_scenario",
    "with_params",
    "plan",
    "simulate",
    "monte_carlo",
    "compare",
    "sweep",
    "RECORDING",
]

#: Whether this build writes rerun recordings (the `recording` feature).
RECORDING: bool = _native.RECORDING


class Table(dict):
    """Columns by name (numpy arrays, or lists of strings), ready for ``pandas.DataFrame(t)``;
    ``t.summary`` holds the summary the CLI writes beside the table."""

    summary: dict

    def __init__(self, columns: Mapping[str, Any], summary: Optional[dict] = None):
        super().__init__(columns)
        self.summary = summary if summary is not None else {}

    def __repr__(self) -> str:
        rows = len(next(iter(self.values()))) if self else 0
        return f"Table({len(self)} columns, {rows} rows)"


def scenarios() -> list:
    """The built-in scenarios' names."""
    return list(_native.scenarios())


def _check_finite(value: Any, path: str) -> None:
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{path} = {value} is not a finite number")
    if isinstance(value, Mapping):
        for k, v in value.items():
            _check_finite(v, f"{path}.{k}" if path else str(k))
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _check_finite(v, f"{path}[{i}]")


def load_scenario(source: Union[str, os.PathLike, Mapping[str, Any], Scenario]) -> Scenario:
    """A scenario: a built-in's name (:func:`scenarios`), a TOML file's path, or a dict in the
    file's shape (``extends`` works, relative to the working folder). Validated as the CLI
    validates it."""
    if isinstance(source, Scenario):
        return source
    if isinstance(source, Mapping):
        _check_finite(source, "")
        return _native.load_dict(dict(source), os.getcwd())
    if isinstance(source, os.PathLike):
        return _native.load_file(os.fspath(source))
    if isinstance(source, str):
        if source in _native.scenarios():
            return _native.load_builtin(source)
        if source.endswith(".toml") or os.path.exists(source):
            return _native.load_file(source)
        return _native.load_builtin(source)  # the loader's error names the built-ins
    raise ValueError(
        f"scenario: a {type(source).__name__} is not a scenario: allowed a built-in's name, "
        "a path or a dict"
    )


def with_params(scenario: Union[str, Scenario], **params: Any) -> Scenario:
    """A copy of ``scenario`` with ``[params]`` keys changed, checked as a file with them
    would be (``Scenario.with_params`` does the same)."""
    _check_finite(params, "params")
    return load_scenario(scenario).with_table("params", params)


def _scenario_with_params(self: Scenario, **params: Any) -> Scenario:
    return with_params(self, **params)


def _scenario_with_planner(self: Scenario, **keys: Any) -> Scenario:
    _check_finite(keys, "planner")
    return self.with_table("planner", keys)


Scenario.with_params = _scenario_with_params  # type: ignore[attr-defined]
Scenario.with_planner = _scenario_with_planner  # type: ignore[attr-defined]


def plan(
    scenario: Union[str, os.PathLike, Mapping[str, Any], Scenario],
    method: str = "proposed",
    options: Optional[Mapping[str, Any]] = None,
) -> Plan:
    """Plans ``scenario`` with ``method`` (``"proposed"``, the paper's method, or a baseline:
    ``"sequential-access"``, ``"leader-follower"``) and verifies the plan.

    ``options`` sets keys of the scenario's ``[planner]`` table (the README's scenario keys),
    checked as in a file: the planner's tuned numbers are its sub-tables, for example
    ``options={"search": {"screen_margin": 0.05}}`` (a sub-table given replaces the scenario's
    whole)."""
    s = load_scenario(scenario)
    if options:
        s = _scenario_with_planner(s, **dict(options))
    return _native.plan(s, method)


def simulate(
    scenario_or_plan: Union[str, os.PathLike, Mapping[str, Any], Scenario, Plan],
    replan: bool = True,
    seed: Optional[int] = None,
    recording: Optional[Union[str, os.PathLike]] = None,
    substeps: Optional[int] = None,
) -> Table:
    """Flies a plan through the Rapier world with the in-loop replanner (``replan=False``:
    open loop), as ``sim run`` does. Given a scenario, plans it first with the paper's method.

    ``seed`` replaces the scenario's ``[truth] seed``; ``recording="run.rrd"`` writes the rerun
    recording (when :data:`RECORDING`). Returns the columns of ``slots.csv`` with
    ``summary.json`` as ``.summary``."""
    if isinstance(scenario_or_plan, Plan):
        columns, summary = _native.simulate(
            None, scenario_or_plan, replan, seed, _path(recording), substeps
        )
    else:
        columns, summary = _native.simulate(
            load_scenario(scenario_or_plan), None, replan, seed, _path(recording), substeps
        )
    return Table(columns, summary)


def _path(p: Optional[Union[str, os.PathLike]]) -> Optional[str]:
    return None if p is None else os.fspath(p)


def monte_carlo(
    scenario: Union[str, os.PathLike, Mapping[str, Any], Scenario],
    runs: int = 100,
    seed: int = 1,
    jobs: Optional[int] = None,
    out: Optional[Union[str, os.PathLike]] = None,
    compare_open_loop: bool = False,
    progress: bool = False,
) -> Table:
    """A Monte Carlo robustness study (``sim monte-carlo``): ``runs`` runs drawn from ``seed``
    with the scenario's ``[monte_carlo]`` ranges, on ``jobs`` threads (every core by default).
    ``out`` keeps the study's folder (``runs.csv``, ``summary.json``, ...); without it nothing
    is left on disk. Returns the columns of ``runs.csv`` with ``summary.json`` as ``.summary``:
    ``pandas.DataFrame(table)`` is the runs."""
    columns, summary = _native.monte_carlo(
        load_scenario(scenario), runs, seed, jobs, _path(out), compare_open_loop, progress
    )
    return Table(columns, summary)


def compare(scenario: Union[str, os.PathLike, Mapping[str, Any], Scenario]) -> Table:
    """The paper's method and both baselines on one scenario (``sim compare``): one row per
    method (energy split in kJ, hover points, mission time, planning time, verified)."""
    rows = _native.compare(load_scenario(scenario))
    columns: dict = {}
    for r in rows:
        flat = dict(r)
        energy = flat.pop("energy_kj")
        flat.pop("margins")
        for k, v in energy.items():
            flat[f"energy_{k}_kj"] = v
        for k, v in flat.items():
            columns.setdefault(k, []).append(v)
    return Table(columns, {"rows": rows})


def sweep(
    studies: Union[str, Iterable[str]],
    scenario: Union[str, os.PathLike, Mapping[str, Any], Scenario] = "paper-default",
    seeds: Optional[int] = None,
    jobs: Optional[int] = None,
    out: Optional[Union[str, os.PathLike]] = None,
    progress: bool = False,
) -> dict:
    """The paper's sweeps (``sim sweep``): ``studies`` by name (``"sigma"``, ``"z-gamma-s"``,
    ``"gamma-c"``, ``"power"``, ``"wave"``, ``"k"``,
    as the CLI names them). Returns each study's rows as a :class:`Table`, by name; ``out``
    keeps the CSV and SVG files."""
    names = [studies] if isinstance(studies, str) else list(studies)
    result = _native.sweep(names, load_scenario(scenario), seeds, jobs, _path(out), progress)
    return {k: Table(v) for k, v in result.items()}


# The Gymnasium environment, registered when gymnasium is installed.
try:
    from .env import InspectionEnv  # noqa: E402

    __all__.append("InspectionEnv")
except ImportError:  # pragma: no cover - gymnasium is optional
    pass
