"""The Python package against the CLI: the same histories bit for bit, the
same sweep table, the same messages; stepping reproduces a run; a sweep on a
Dask cluster equals the local one."""

import csv
import io
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import vdsim

ROOT = pathlib.Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"


def cli() -> str:
    """The `vdsim` binary (VDSIM_BIN, or the workspace's release build)."""
    path = os.environ.get("VDSIM_BIN", str(ROOT / "target" / "release" / "vdsim"))
    if not os.path.exists(path):
        pytest.skip(f"no vdsim binary at {path} (cargo build --release -p vdsim-cli)")
    return path


def cli_history(tmp_path, config, *sets):
    out = tmp_path / "cli"
    args = [cli(), "run", str(config), "--plot", "none", "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True)
    with open(out / "history.csv") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(v) for v in r] for r in rows[1:]]


@pytest.mark.parametrize("name", ["hw1-linear", "hw1-fiala", "fourwheel-step", "braking-lock", "data-steer", "circle-lanekeeping"])
def test_history_equals_the_clis_history_csv_bit_for_bit(tmp_path, name):
    config = EXAMPLES / f"{name}.toml"
    header, rows = cli_history(tmp_path, config)
    run = vdsim.run(str(config))
    assert [c.name for c in run.columns] == header
    for j, column in enumerate(header):
        values = run.history[column]
        assert values.dtype == np.float64 and len(values) == len(rows)
        expected = np.array([r[j] for r in rows])
        assert np.array_equal(values.view(np.uint64), expected.view(np.uint64)), column


@pytest.mark.parametrize("name", ["hw1-fiala", "braking-lock"])
def test_the_clis_parquet_history_reads_back_in_pandas_bit_for_bit(tmp_path, name):
    pandas = pytest.importorskip("pandas")
    pyarrow = pytest.importorskip("pyarrow.parquet")
    config = EXAMPLES / f"{name}.toml"
    out = tmp_path / "both"
    subprocess.run(
        [cli(), "run", str(config), "--plot", "none", "--format", "both", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    frame = pandas.read_parquet(out / "history.parquet")
    with open(out / "history.csv") as f:
        rows = list(csv.reader(f))
    assert list(frame.columns) == rows[0]
    for j, column in enumerate(rows[0]):
        values = frame[column].to_numpy()
        expected = np.array([float(r[j]) for r in rows[1:]])
        assert values.dtype == np.float64
        assert np.array_equal(values.view(np.uint64), expected.view(np.uint64)), column
    # Units and descriptions in each column's metadata.
    schema = pyarrow.read_schema(out / "history.parquet")
    r = schema.field("r")
    assert r.metadata[b"unit"] == b"rad/s"
    assert b"yaw rate" in r.metadata[b"description"]
    assert schema.field("t").metadata[b"unit"] == b"s"


def test_overrides_dicts_and_toml_text_are_the_same_config(tmp_path):
    path = EXAMPLES / "hw1-fiala.toml"
    a = vdsim.run(str(path), set={"driver.deltaf_deg": 4})
    header, rows = cli_history(tmp_path, path, "driver.deltaf_deg=4")
    assert np.array_equal(a.history["r"], np.array([r[header.index("r")] for r in rows]))
    text = path.read_text()
    b = vdsim.run(text, set={"driver.deltaf_deg": 4})
    assert np.array_equal(a.history["r"], b.history["r"])
    as_dict = vdsim.check(str(path))
    c = vdsim.run(as_dict, set={"driver.deltaf_deg": 4})
    assert np.array_equal(a.history["r"], c.history["r"])


def test_the_summary_is_summary_json(tmp_path):
    path = EXAMPLES / "hw1-fiala.toml"
    out = tmp_path / "s"
    subprocess.run([cli(), "run", str(path), "--plot", "none", "--out", str(out)], check=True, capture_output=True)
    import json

    expected = json.loads((out / "summary.json").read_text())
    got = vdsim.run(str(path)).summary
    for timing in ["integration_seconds"]:
        expected.pop(timing), got.pop(timing)
    assert got == expected


def test_to_pandas_has_the_history_columns():
    pd = pytest.importorskip("pandas")
    run = vdsim.run(None)
    df = run.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == [c.name for c in run.columns]
    assert np.array_equal(df["ay"].to_numpy(), run.history["ay"])
    assert run.columns[1].unit == "m/s"


def test_the_sweep_equals_sweep_csv(tmp_path):
    pd = pytest.importorskip("pandas")
    path = EXAMPLES / "hw1-fiala.toml"
    out = tmp_path / "sw"
    subprocess.run(
        [cli(), "sweep", str(path), "--vary", "simulation.speed=10,20,30", "--vary", "driver.deltaf_deg=1,2", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    expected = vdsim._sweep_frame((out / "sweep.csv").read_text())
    got = vdsim.sweep(str(path), vary={"simulation.speed": [10, 20, 30], "driver.deltaf_deg": [1, 2]})
    assert list(got.columns) == list(expected.columns)
    pd.testing.assert_frame_equal(got, expected, check_exact=True)


def cli_error(*args):
    p = subprocess.run([cli(), *args], capture_output=True, text=True)
    assert p.returncode == 2
    return p.stderr.strip().removeprefix("error: ")


def test_bad_input_raises_config_error_with_the_clis_message():
    path = str(EXAMPLES / "hw1-fiala.toml")
    with pytest.raises(vdsim.ConfigError) as e:
        vdsim.run(path, set={"vehicle.m": -1})
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli_error("check", path, "--set", "vehicle.m=-1")
    with pytest.raises(vdsim.ConfigError) as e:
        vdsim.run(path, set={"simulation.tmodel": "fialaa"})
    assert "`simulation.tmodel` = \"fialaa\"" in str(e.value)
    with pytest.raises(vdsim.ConfigError, match="run 2 of the sweep"):
        vdsim.sweep(path, vary={"simulation.dt": [0.001, -1]})
    with pytest.raises(vdsim.ConfigError, match="nothing called `nosuch`"):
        vdsim.explain("nosuch")


def test_a_failed_run_raises_simulation_error_with_where_and_the_history():
    with pytest.raises(vdsim.SimulationError) as e:
        vdsim.run(None, set={"vehicle.Ca": 1.7e308, "driver.deltaf_deg": 80, "simulation.small_angle": True}, allow_unstable=True)
    err = e.value
    assert isinstance(err, RuntimeError)
    assert (err.t, err.block, err.quantity, err.wheel) == (0.1, "tireforces", "Fy_lf", "lf")
    assert len(err.run.history["t"]) == 100
    with pytest.raises(vdsim.SimulationError, match="the integration is unstable") as e:
        vdsim.run(None, set={"simulation.dt": 0.1})
    assert e.value.kind == "unstable"
    # A stiff run under dopri5 stops early, naming the state of its fastest mode.
    with pytest.raises(vdsim.SimulationError, match="the run is stiff") as e:
        vdsim.run(str(EXAMPLES / "accel-out-of-corner.toml"),
                  set={"vehicle.Jw": 1e-5, "simulation.integrator": "dopri5"})
    assert (e.value.kind, e.value.block) == ("stiff", "integrate")
    assert e.value.quantity.startswith("omega_")


def test_explain_is_the_clis_text():
    # Python gives the Markdown source (a notebook renders it).
    p = subprocess.run([cli(), "explain", "tireforces", "--markdown"], capture_output=True, text=True, check=True)
    assert vdsim.explain("tireforces") == p.stdout
    p = subprocess.run([cli(), "explain", "--markdown"], capture_output=True, text=True, check=True)
    assert vdsim.explain() == p.stdout
    assert "dopri5" in vdsim.explain("ode45")
    # A config key's definition, and every key.
    p = subprocess.run([cli(), "explain", "vehicle.Ca", "--markdown"], capture_output=True, text=True, check=True)
    assert vdsim.explain("vehicle.Ca") == p.stdout and "N/rad" in p.stdout
    assert "| `mu_peak` | 1 | required |" in vdsim.explain("keys")


def test_analyses_are_their_json_files(tmp_path):
    import json

    path = str(EXAMPLES / "hw1-fiala.toml")
    for name, args, call in [
        ("linear", ["linear"], lambda: vdsim.analyze.linear(path)),
        ("handling", ["handling"], lambda: vdsim.analyze.handling(path)),
        ("equilibria", ["equilibria", "--delta-deg", "-10"], lambda: vdsim.analyze.equilibria(path, delta_deg=-10)),
    ]:
        out = tmp_path / name
        subprocess.run([cli(), "analyze", args[0], path, *args[1:], "--plot", "none", "--out", str(out)], check=True, capture_output=True)
        expected = json.loads((out / f"{name}.json").read_text())
        assert call() == expected, name


def test_stepping_with_a_step_steers_inputs_reproduces_the_run():
    for integrator in ["euler", "rk4"]:
        for config in ["hw1-fiala", "fourwheel-step"]:
            path = str(EXAMPLES / f"{config}.toml")
            sets = {"simulation.integrator": integrator}
            run = vdsim.run(path, set=sets)
            sim = vdsim.Simulator(path, set=sets)
            resolved = vdsim.check(path)["driver"]
            sim.reset()
            steps = len(run.history["t"]) - 1
            for k in range(steps):
                t = k * sim.dt
                steer = resolved["deltaf"] if t >= resolved["steertime"] else resolved.get("delta0", 0.0)
                sim.step(steer=steer)
            stepped = sim.history()
            for c in run.columns:
                a, b = run.history[c.name], stepped.history[c.name]
                assert np.array_equal(a[:-1], b[:-1]), (integrator, config, c.name)
            for name in [q.name for q in run.columns][:3]:
                assert run.history[name][-1] == stepped.history[name][-1]


def test_stepping_observes_every_column_whatever_the_config_records():
    sets = {"simulation.record": ["r"], "simulation.record_every": 10}
    path = str(EXAMPLES / "hw1-fiala.toml")
    run = vdsim.run(path, set=sets)
    assert [c.name for c in run.columns] == ["t", "r"]
    sim = vdsim.Simulator(path, set=sets)
    obs = sim.step(steer=0.01)
    assert "Uy" in sim.names and list(obs) == sim.names
    assert len(sim.history().history["t"]) == 2, "stepping records every step"


def test_stepping_follows_a_python_controller():
    # A proportional yaw-rate controller in Python: r settles near its target.
    sim = vdsim.Simulator(str(EXAMPLES / "hw1-fiala.toml"))
    obs = sim.reset()
    for _ in range(2000):
        obs = sim.step(steer=0.05 * (0.2 - obs["r"]) * 10)
    assert abs(obs["r"] - 0.2) < 0.05
    assert math.isclose(obs["t"], 2.0)
    with pytest.raises(vdsim.ConfigError, match="fixed-step"):
        vdsim.Simulator(str(EXAMPLES / "hw1-dopri5.toml"))


def test_a_simulator_steps_from_any_thread():
    # Made on one thread, stepped on others (a thread pool, an async
    # server): before, a Rust panic "Stepper is unsendable" that escaped
    # `except Exception`. The same steps give the same history.
    import threading
    from concurrent.futures import ThreadPoolExecutor

    path = str(EXAMPLES / "hw1-fiala.toml")
    here = vdsim.Simulator(path)
    for _ in range(100):
        here.step(steer=0.03)
    there = vdsim.Simulator(path)
    errors = []

    def drive():
        try:
            for _ in range(100):
                there.step(steer=0.03)
        except BaseException as e:  # noqa: B902 (a panic is a BaseException)
            errors.append(e)

    worker = threading.Thread(target=drive)
    worker.start()
    worker.join()
    assert errors == []
    assert np.array_equal(here.history().history["r"], there.history().history["r"])
    with ThreadPoolExecutor(max_workers=1) as pool:
        assert pool.submit(lambda: there.step(steer=0.03)["t"]).result() == pytest.approx(0.101)


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_a_sweep_on_a_dask_cluster_equals_the_local_sweep(client):
    pd = pytest.importorskip("pandas")
    path = str(EXAMPLES / "hw1-fiala.toml")
    vary = {"simulation.speed": [10, 15, 20, 25, 30], "driver.deltaf_deg": [1, 2, 3]}
    local = vdsim.sweep(path, vary=vary)
    remote = vdsim.distributed.sweep(client, path, vary=vary, chunk=4)
    pd.testing.assert_frame_equal(remote, local, check_exact=True)
    with pytest.raises(vdsim.ConfigError, match="run 2 of the sweep"):
        vdsim.distributed.sweep(client, path, vary={"simulation.dt": [0.001, -1]})


def test_monte_carlo_is_reproducible(client):
    path = str(EXAMPLES / "hw1-fiala.toml")
    dists = {"vehicle.m": {"dist": "normal", "mean": 1737, "std": 80}, "vehicle.Ca": {"dist": "uniform", "low": 1.5e5, "high": 2.1e5}}
    a = vdsim.distributed.monte_carlo(client, path, distributions=dists, n=12, seed=7, chunk=5)
    b = vdsim.distributed.monte_carlo(client, path, distributions=dists, n=12, seed=7, chunk=3)
    assert len(a) == 12 and (a["status"] == "ok").all()
    assert a.equals(b)
    rng = np.random.default_rng(7)
    assert np.allclose(a["vehicle.m"], rng.normal(1737, 80, 12))


def test_fit_recovers_known_cornering_stiffnesses(tmp_path):
    vehicle = (
        "[vehicle]\nm = 1737.0\nCa = [{f}, {f}, {r}, {r}]\nIzz = 3600.0\nL = 2.709\na = 1.168\nb = 1.541\n"
        "mu_peak = 1.2\nmu_slide = 0.8\n"
    )
    drive = vehicle.format(f=150000.0, r=240000.0) + (
        '[simulation]\ntmodel = "fiala"\ndt = 0.005\nt_end = 6.0\n'
        '[driver]\nsteer_mode = "sine"\namplitude = 0.04\nfrequency = 0.6\n'
    )
    h = vdsim.run(drive).history
    import pandas as pd

    pd.DataFrame(
        {"time": h["t"], "steer": h["delta_lf"], "speed": h["Ux"], "yaw_rate": h["r"], "lat_acc": h["ay"]}
    ).to_csv(tmp_path / "log.csv", index=False, float_format="%.17g")
    cfg = tmp_path / "fit.toml"
    cfg.write_text(
        vehicle.format(f=180000.0, r=216000.0)
        + '[simulation]\ntmodel = "fiala"\ndt = 0.005\nt_start = "data"\nt_end = "data"\n'
        + '[log]\nfile = "log.csv"\nt_column = "time"\ndelta_column = "steer"\nUx_column = "speed"\n'
        + 'compare = { r = "yaw_rate", ay = "lat_acc" }\n'
    )
    result = vdsim.fit(cfg, ["vehicle.Ca.front", "vehicle.Ca.rear"], ["r", "ay"])
    for name, truth in [("vehicle.Ca.front", 150000.0), ("vehicle.Ca.rear", 240000.0)]:
        p = result["params"][name]
        assert abs(p["value"] / truth - 1) < 0.01, p
        assert p["determined"]
    assert result["runs"] > 3
    with pytest.raises(vdsim.ConfigError, match="no key `vehicle.Caa`"):
        vdsim.fit(cfg, ["vehicle.Caa"], ["r"])


def test_standard_tests_are_their_test_json(tmp_path):
    import json

    path = str(EXAMPLES / "hw1-fiala.toml")
    ratio = {"vehicle.steering_ratio": 16}
    for name, args, call in [
        ("sine-dwell", [], lambda: vdsim.test.sine_dwell(path, set=ratio)),
        ("step-steer", [], lambda: vdsim.test.step_steer(path, set=ratio)),
        ("frequency-response", ["--ay", "3"], lambda: vdsim.test.frequency_response(path, set=ratio, ay=3)),
    ]:
        out = tmp_path / name
        subprocess.run(
            [cli(), "test", name, path, "--set", "vehicle.steering_ratio=16", *args, "--plot", "none", "--out", str(out)],
            check=True,
            capture_output=True,
        )
        expected = json.loads((out / "test.json").read_text())
        assert call() == expected, name
    # A vehicle-only config: the test defines the driver.
    vehicle = {"vehicle": {"m": 1737.0, "Ca": [180000.0, 180000.0, 216000.0, 216000.0], "Izz": 3600.0, "L": 2.709,
                           "a": 1.168, "b": 1.541, "mu_peak": 1.2, "mu_slide": 0.8, "steering_ratio": 16.0},
               "simulation": {"tmodel": "fiala"}}
    result = vdsim.test.step_steer(vehicle)
    assert result["r"]["response_time"] > 0.1 and result["warnings"] == [], result
    # On ice the 4 m/s^2 cannot be reached: SimulationError, with what it reached.
    with pytest.raises(vdsim.SimulationError, match="the most it reached was"):
        vdsim.test.step_steer(vehicle, set={"vehicle.mu_peak": 0.05, "vehicle.mu_slide": 0.05})
    with pytest.raises(vdsim.ConfigError, match="steering_ratio"):
        vdsim.test.sine_dwell(path)


def test_the_package_shows_its_public_names_only():
    names = dir(vdsim)
    for private in ["Any", "Dict", "np", "os", "json", "io", "dataclass"]:
        assert private not in names, names
    for public in ["run", "sweep", "fit", "test", "analyze", "Simulator", "ConfigError"]:
        assert public in names, names


PUBLIC = [
    "vdsim.load", "vdsim.run", "vdsim.sweep", "vdsim.fit", "vdsim.check", "vdsim.explain", "vdsim.Run.to_pandas",
    "vdsim.Simulator", "vdsim.Simulator.reset", "vdsim.Simulator.step", "vdsim.Simulator.state",
    "vdsim.Simulator.history", "vdsim.analyze.linear", "vdsim.analyze.handling", "vdsim.analyze.equilibria",
    "vdsim.test.sine_dwell", "vdsim.test.step_steer", "vdsim.test.frequency_response", "vdsim.test.constant_radius",
    "vdsim.test.lane_change", "vdsim.test.j_turn", "vdsim.distributed.sweep", "vdsim.distributed.monte_carlo",
]


@pytest.mark.parametrize("name", PUBLIC)
def test_public_docstrings_are_numpydoc(name):
    # Every parameter documented, none that is not one, a Returns section
    # where the function returns, each with its type and a description.
    validate = pytest.importorskip("numpydoc.validate")
    errors = [(code, text) for code, text in validate.validate(name)["errors"]
              if code in ("GL08", "PR01", "PR02", "PR07", "RT01", "RT03")]
    assert errors == [], name
