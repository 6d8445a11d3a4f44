"""The standard tests of `vdsim test`, returning the content of their
`test.json` as dicts (built by the same code as the CLI's).

Each takes a config (a path, TOML text, a dict of sections or None for the
built-in default) that needs a `[vehicle]` but no `[driver]`: the test
defines the driver. Bad input raises `ConfigError`; a test the vehicle cannot
do (a target it cannot reach) raises `SimulationError`. A metric the run
leaves undefined is None, with the reason in the run's `warnings`."""

from __future__ import annotations

import json
from typing import Any, Dict, Mapping, Optional

from . import _vdsim, load

__all__ = ["sine_dwell", "step_steer", "frequency_response", "constant_radius", "lane_change", "j_turn"]


def _run(name: str, config, set, speed_kph: float, **options) -> Dict[str, Any]:
    cfg = load(config, set, vehicle_only=True)
    return json.loads(_vdsim.standard_test(cfg, name, float(speed_kph), **options))


def sine_dwell(config=None, set: Optional[Mapping[str, Any]] = None, speed_kph: float = 80.0) -> Dict[str, Any]:
    """FMVSS 126 (49 CFR 571.126): the slowly increasing steer, then the
    sine-with-dwell series.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        A config with a ``[vehicle]`` (see `vdsim.load`); the test defines
        the driver.
    set : dict, optional
        Overrides applied first, ``{"vehicle.steering_ratio": 16}``.
    speed_kph : float, default 80.0
        The test speed, km/h.

    Returns
    -------
    dict
        The content of the CLI's test.json: A (S7.6), and per run BOS, COS, the peak yaw rate
        after the reversal, the yaw ratios at COS + 1.00 and 1.75 s (S5.2.1-2)
        and the lateral displacement at BOS + 1.07 s (S5.2.3, S7.11.9).

    Raises
    ------
    ConfigError
        The config or an override is not valid (it needs
        `vehicle.steering_ratio`).
    SimulationError
        A target the vehicle cannot reach, with what it needed and the most
        it gave.
    """
    return _run("sine-dwell", config, set, speed_kph)


def step_steer(config=None, set: Optional[Mapping[str, Any]] = None, speed_kph: float = 80.0, ay: float = 4.0) -> Dict[str, Any]:
    """ISO 7401's step steer to a steady lateral acceleration.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        A config with a ``[vehicle]`` (see `vdsim.load`); the test defines
        the driver.
    set : dict, optional
        Overrides applied first, ``{"vehicle.steering_ratio": 16}``.
    speed_kph : float, default 80.0
        The test speed, km/h.
    ay : float, default 4.0
        The steady lateral acceleration the steer is sized for, m/s^2.

    Returns
    -------
    dict
        The content of the CLI's test.json: response times (from the 50% point), peak
        response times, overshoots and gains of r and ay.

    Raises
    ------
    ConfigError
        The config or an override is not valid.
    SimulationError
        A target the vehicle cannot reach, with what it needed and the most
        it gave.
    """
    return _run("step-steer", config, set, speed_kph, ay=float(ay))


def frequency_response(
    config=None, set: Optional[Mapping[str, Any]] = None, speed_kph: float = 80.0, ay: float = 4.0
) -> Dict[str, Any]:
    """ISO 7401's frequency response from one swept sine.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        A config with a ``[vehicle]`` (see `vdsim.load`); the test defines
        the driver.
    set : dict, optional
        Overrides applied first, ``{"vehicle.steering_ratio": 16}``.
    speed_kph : float, default 80.0
        The test speed, km/h.
    ay : float, default 4.0
        The lateral acceleration the sine's amplitude is sized for, m/s^2.

    Returns
    -------
    dict
        The content of the CLI's test.json: gain and phase of r/delta and ay/delta from 0.1
        to 3.5 Hz, the steady gains, the yaw-rate resonance and the phase
        lags at 1 Hz.

    Raises
    ------
    ConfigError
        The config or an override is not valid.
    SimulationError
        A target the vehicle cannot reach, with what it needed and the most
        it gave.
    """
    return _run("frequency-response", config, set, speed_kph, ay=float(ay))


def constant_radius(
    config=None, set: Optional[Mapping[str, Any]] = None, speed_kph: float = 80.0, radius: float = 100.0
) -> Dict[str, Any]:
    """ISO 4138 on a circle, both directions.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        A config with a ``[vehicle]`` (see `vdsim.load`); the test defines
        the driver.
    set : dict, optional
        Overrides applied first, ``{"vehicle.steering_ratio": 16}``.
    speed_kph : float, default 80.0
        The test speed, km/h.
    radius : float, default 100.0
        The circle's radius, m.

    Returns
    -------
    dict
        The content of the CLI's test.json: the understeer gradient, beside `analyze
        handling`'s.

    Raises
    ------
    ConfigError
        The config or an override is not valid.
    SimulationError
        A target the vehicle cannot reach, with what it needed and the most
        it gave.
    """
    return _run("constant-radius", config, set, speed_kph, radius=float(radius))


def lane_change(
    config=None, set: Optional[Mapping[str, Any]] = None, speed_kph: float = 80.0, standard: str = "3888-1"
) -> Dict[str, Any]:
    """ISO 3888-1 or -2, driven on the least-curvature line.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        A config with a ``[vehicle]`` (see `vdsim.load`); the test defines
        the driver.
    set : dict, optional
        Overrides applied first, ``{"vehicle.steering_ratio": 16}``.
    speed_kph : float, default 80.0
        The test speed, km/h.
    standard : {"3888-1", "3888-2"}, default "3888-1"
        Which course.

    Returns
    -------
    dict
        The content of the CLI's test.json: the run at `speed_kph`, the fastest passing
        entry speed and the course's point-mass speed bound.

    Raises
    ------
    ConfigError
        The config or an override is not valid (it needs `vehicle.width`).
    SimulationError
        A target the vehicle cannot reach, with what it needed and the most
        it gave.
    """
    return _run("lane-change", config, set, speed_kph, standard=str(standard))


def j_turn(config=None, set: Optional[Mapping[str, Any]] = None, speed_kph: float = 80.0) -> Dict[str, Any]:
    """The J-turn with load transfer.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        A config with a ``[vehicle]`` (see `vdsim.load`); the test defines
        the driver.
    set : dict, optional
        Overrides applied first, ``{"vehicle.steering_ratio": 16}``.
    speed_kph : float, default 80.0
        The test speed, km/h.

    Returns
    -------
    dict
        The content of the CLI's test.json: the first wheel lift, the peak ay and sideslip.

    Raises
    ------
    ConfigError
        The config or an override is not valid (it needs
        `vehicle.steering_ratio`, `h` and `d`).
    SimulationError
        A target the vehicle cannot reach, with what it needed and the most
        it gave.
    """
    return _run("j-turn", config, set, speed_kph)
