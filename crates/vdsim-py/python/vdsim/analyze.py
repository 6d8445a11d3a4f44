"""The analyses of `vdsim analyze`, returning the content of their JSON files as dicts."""

from __future__ import annotations

import json
from typing import Any, Dict, Mapping, Optional, Sequence

from . import _vdsim, load


def linear(config=None, speeds: Optional[Sequence[float]] = None, set: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """The linear bicycle's handling numbers at the config's speed (the
    content of linear.json): understeer gradient (rad/g, deg/g),
    characteristic or critical speed (m/s), steady-state gains, eigenvalues
    (1/s), natural frequency (Hz) and damping, the root locus and yaw-rate
    gain over `speeds` (m/s; default 1 to 40), the frequency response."""
    cfg = load(config, set)
    return json.loads(_vdsim.analyze_linear(cfg, None if speeds is None else [float(s) for s in speeds]))


def handling(config=None, steer_rate_deg: float = 1.0, set: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """The handling diagram from a slow steer ramp (deg/s) at constant speed
    (the content of handling.json): the understeer gradient fitted on the
    linear part, the peak lateral acceleration, the linear model's gradient."""
    cfg = load(config, set)
    return json.loads(_vdsim.analyze_handling(cfg, float(steer_rate_deg)))


def equilibria(config=None, delta_deg: float = 0.0, set: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """Every equilibrium of the nonlinear [Uy, r] model at the fixed steer
    `delta_deg` (the content of equilibria.json): each with its eigenvalues
    and type, and the lines of equilibria where both axles slide."""
    cfg = load(config, set)
    return json.loads(_vdsim.analyze_equilibria(cfg, float(delta_deg)))
