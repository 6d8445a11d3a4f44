"""The analyses of `vdsim analyze`, returning the content of their JSON files as dicts."""

from __future__ import annotations

import json
from typing import Any, Dict, Mapping, Optional, Sequence

from . import _vdsim, load


def linear(config=None, speeds: Optional[Sequence[float]] = None, set: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """The linear bicycle's handling numbers at the config's speed.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        The config (see `vdsim.load`); None is the built-in default.
    speeds : sequence of float, optional
        Speeds of the root locus and the yaw-rate gain, m/s (default 1 to 40).
    set : dict, optional
        Overrides applied first, ``{"vehicle.Ca": 150000}``.

    Returns
    -------
    dict
        The content of linear.json: the understeer gradient (rad/g and deg/g),
        the characteristic or critical speed (m/s), the steady-state gains,
        the eigenvalues (1/s), natural frequency (Hz) and damping ratio, the
        root locus with its breakaway speed, the yaw-rate gain over `speeds`
        and the frequency response.

    Raises
    ------
    ConfigError
        The config or an override is not valid (the key, the value, what is
        allowed).
    """
    cfg = load(config, set)
    return json.loads(_vdsim.analyze_linear(cfg, None if speeds is None else [float(s) for s in speeds]))


def handling(config=None, steer_rate_deg: float = 1.0, set: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """The handling diagram from a slow steer ramp at constant speed.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        The config (see `vdsim.load`); its tire model is used.
    steer_rate_deg : float, default 1.0
        The ramp's steer rate, deg/s.
    set : dict, optional
        Overrides applied first.

    Returns
    -------
    dict
        The content of handling.json: the understeer gradient fitted on the
        linear part (ay up to 40% of its peak), the peak lateral
        acceleration, and the linear model's gradient beside them.

    Raises
    ------
    ConfigError
        The config or an override is not valid.
    """
    cfg = load(config, set)
    return json.loads(_vdsim.analyze_handling(cfg, float(steer_rate_deg)))


def equilibria(config=None, delta_deg: float = 0.0, set: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """Every equilibrium of the nonlinear [Uy, r] model at a fixed steer.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        The config (see `vdsim.load`).
    delta_deg : float, default 0.0
        The front road-wheel steer, deg.
    set : dict, optional
        Overrides applied first.

    Returns
    -------
    dict
        The content of equilibria.json: each equilibrium with its
        eigenvalues and type, and the lines of equilibria where both axles
        slide.

    Raises
    ------
    ConfigError
        The config or an override is not valid.
    """
    cfg = load(config, set)
    return json.loads(_vdsim.analyze_equilibria(cfg, float(delta_deg)))
