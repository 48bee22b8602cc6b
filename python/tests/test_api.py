"""The package against the CLI it shares its code with, and its errors."""

import csv
import json
import math
import threading
import time

import numpy as np
import pytest

import isac_uav_usv as iu


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def assert_columns_equal(table, rows):
    """Every column of `table` equals the CSV's, cell for cell."""
    assert len(rows) > 0
    assert list(table.keys()) == list(rows[0].keys())
    for name, column in table.items():
        cells = [r[name] for r in rows]
        assert len(column) == len(cells), name
        if isinstance(column, np.ndarray) and column.dtype == bool:
            assert [str(bool(x)).lower() for x in column] == cells, name
        elif isinstance(column, np.ndarray):
            want = np.array([float(c) if c != "" else np.nan for c in cells])
            np.testing.assert_array_equal(column, want, err_msg=name)
        else:
            assert list(column) == cells, name


def test_the_builtins_are_listed_and_load():
    names = iu.scenarios()
    assert "paper-default" in names and "wave3" in names
    s = iu.load_scenario("wave3")
    assert s.name == "wave3"
    assert s.targets.shape == (15, 2)
    assert s.params["gamma_c"] == 13.0


def test_a_plan_equals_sim_plans_plan_json(run_sim):
    out = run_sim("plan", "--scenario", "paper-default")
    cli = json.loads((out / "plan.json").read_text())
    p = iu.plan("paper-default")
    ours = p.to_dict()
    # Planning times are wall-clock: everything else is the same, field for field.
    cli.pop("solve_ms")
    ours.pop("solve_ms")
    assert ours == cli
    assert json.loads(p.to_json())["energy_kj"] == cli["energy_kj"]


def test_a_plans_arrays_have_their_shapes_and_meet_the_constraints():
    p = iu.plan("paper-default")
    s = iu.load_scenario("paper-default")
    n, m, k = p.slots, s.params["antennas"], len(s.targets)
    assert p.uav.shape == (n, 3) and p.usv.shape == (n, 2)
    assert p.w.shape == (n, m) and p.w.dtype == np.complex128
    assert p.v.shape == (n, k, m)
    assert p.energy_j.shape == (n, 3)
    assert p.hover_points.shape[1] == 2
    assert p.verify()["ok"]
    # (p0-8): every slot's rate meets Γ_c; the slots' energies add up to the plan's total.
    assert p.rate.min() >= s.params["gamma_c"] * (1 - 1e-6)
    assert math.isclose(p.energy_j.sum() / 1e3, p.energy_kj["total"], rel_tol=1e-9)
    # (p0-9): every target's cumulative sensing SNR meets Γ_s^total.
    need = 10 ** (s.params["gamma_s_total_db"] / 10)
    assert (p.sensing_snr.sum(axis=0) >= need * (1 - 1e-6)).all()
    # Sensing beams only in hovering slots.
    assert not np.abs(p.v[~p.hovering]).any()


def test_the_baselines_plan_too():
    sa = iu.plan("paper-default", method="sequential-access")
    assert sa.method == "sequential-access" and sa.verify()["ok"]
    assert sa.energy_kj["total"] > iu.plan("paper-default").energy_kj["total"]


def test_simulate_returns_the_columns_of_slots_csv(run_sim):
    out = run_sim("run", "--scenario", "wave3", "--no-recording")
    t = iu.simulate("wave3")
    assert_columns_equal(t, read_csv(out / "slots.csv"))
    cli = json.loads((out / "summary.json").read_text())
    for key in ["realized_total_kj", "slots", "rate_outage_slots", "targets_short"]:
        assert t.summary[key] == cli[key], key


def test_simulate_flies_a_given_plan_and_a_seed_changes_a_noisy_truth():
    p = iu.plan("paper-default")
    closed = iu.simulate(p)
    assert closed.summary["slots"] == len(closed["n"])
    assert closed.summary["plan_verified"]
    noisy = iu.load_scenario("paper-default").with_table("truth", {"noise": 0.3})
    a = iu.simulate(noisy, seed=1).summary["realized_total_kj"]
    b = iu.simulate(noisy, seed=2).summary["realized_total_kj"]
    assert a != b
    assert iu.simulate(noisy, seed=1).summary["realized_total_kj"] == a


def test_monte_carlo_returns_the_columns_of_runs_csv(run_sim, tmp_path):
    out = run_sim("monte-carlo", "--scenario", "paper-default", "--runs", "3", "--seed", "4")
    t = iu.monte_carlo("paper-default", runs=3, seed=4, jobs=2, out=tmp_path / "mc")
    assert_columns_equal(t, read_csv(out / "runs.csv"))
    assert (tmp_path / "mc" / "runs.csv").read_text() == (out / "runs.csv").read_text()
    assert t.summary["runs"] == 3
    pandas = pytest.importorskip("pandas")
    assert len(pandas.DataFrame(t)) == 3


def test_compare_has_a_row_per_method():
    t = iu.compare("paper-default")
    assert t["method"] == ["proposed", "sequential-access", "leader-follower"]
    assert all(t["verified"])
    assert t["energy_total_kj"][0] == min(t["energy_total_kj"])


@pytest.mark.parametrize(
    "source, field",
    [
        ("no-such-scenario", "no-such-scenario"),
        ({"name": "x", "start": [0, 0], "end": [300, 300], "targets": {"positions": [[1, 2]]},
          "speed": 3}, "speed"),
        ({"extends": "paper-default", "name": "x", "params": {"gamma_c": float("nan")}},
         "params.gamma_c"),
        ({"extends": "paper-default", "name": "x", "params": {"v_uav_max": -1.0}},
         "params.v_uav_max"),
        ({"extends": "paper-default", "name": "x", "params": {"gamma_c": "high"}}, "gamma_c"),
        ({"extends": "paper-default", "name": "x", "params": {"gamma_c": object()}},
         "params.gamma_c"),
    ],
)
def test_bad_input_is_a_value_error_naming_the_field(source, field):
    with pytest.raises(ValueError) as e:
        iu.load_scenario(source)
    assert field in str(e.value)
    assert "\n" not in str(e.value)


def test_bad_overrides_and_options_are_value_errors():
    s = iu.load_scenario("paper-default")
    with pytest.raises(ValueError, match="params.gamma_c"):
        s.with_params(gamma_c=-1.0)
    with pytest.raises(ValueError, match="hover_power_headroom"):
        iu.plan(s, options={"hover_power_headroom": 5.0})
    with pytest.raises(ValueError, match=r"planner\.search\.screen_margin"):
        iu.plan(s, options={"search": {"screen_margin": 1.5}})
    with pytest.raises(ValueError, match="method"):
        iu.plan(s, method="fastest")
    with pytest.raises(ValueError, match="runs"):
        iu.monte_carlo(s, runs=0)
    # A good override changes the plan.
    cheap = iu.plan(s.with_params(gamma_s_total_db=10.0)).energy_kj["total"]
    assert cheap < iu.plan(s).energy_kj["total"]


def test_plan_error_is_the_packages_runtime_error():
    # The loader refuses every scenario we know that the planner cannot plan, so a failed plan
    # is not reachable from a legal scenario here: the class is what callers catch.
    assert issubclass(iu.PlanError, RuntimeError)
    assert iu.PlanError.__module__.startswith("isac_uav_usv")


def test_planning_releases_the_gil():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    iu.plan("k32")
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # With the GIL held for the whole plan, the counter could not run until it returned.
    assert len(during) > 10, (len(during), end - start)


def test_a_file_a_path_and_a_dict_that_extends_load_alike(tmp_path):
    text = 'name = "mine"\nextends = "paper-default"\n[params]\ngamma_c = 12.0\n'
    (tmp_path / "mine.toml").write_text(text)
    from_file = iu.load_scenario(str(tmp_path / "mine.toml"))
    from_path = iu.load_scenario(tmp_path / "mine.toml")
    from_dict = iu.load_scenario({"name": "mine", "extends": "paper-default",
                                  "params": {"gamma_c": 12.0}})
    for s in (from_file, from_path, from_dict):
        assert s.name == "mine" and s.params["gamma_c"] == 12.0
        np.testing.assert_array_equal(s.targets, iu.load_scenario("paper-default").targets)
    assert from_dict.with_params(gamma_c=11.0).params["gamma_c"] == 11.0
    assert from_dict.params["gamma_c"] == 12.0, "a copy leaves the original alone"


def test_planner_options_reach_the_plan():
    s = iu.load_scenario("paper-default")
    reserved = iu.plan(s, options={"hover_link_reserve_db": 2.0})
    assert reserved.energy_kj["total"] > iu.plan(s).energy_kj["total"]


@pytest.mark.skipif(not iu.RECORDING, reason="this build has no `recording` feature")
def test_simulate_writes_the_recording(tmp_path):
    path = tmp_path / "wave3.rrd"
    iu.simulate("wave3", recording=path)
    data = path.read_bytes()
    assert len(data) > 10_000 and data[:4] == b"RRF2"
