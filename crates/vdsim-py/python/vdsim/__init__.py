"""vdsim: a vehicle-dynamics simulator (the course handout's loop of blocks
steering -> torques -> slips -> loads -> tireforces -> derivs -> integrate),
with the Rust core's speed and error messages, from Python.

    import vdsim
    run = vdsim.run("examples/hw1-fiala.toml", set={"driver.deltaf_deg": 4})
    run.history["r"]        # numpy float64, the same values as history.csv
    run.to_pandas()         # a DataFrame (pandas imported when called)
    run.summary             # the content of summary.json

Configs are a path to a TOML file, a TOML string, a dict of sections, or
None (the built-in default, the handout's Simulation #1). Units are SI and
radians throughout; `vdsim.explain(name)` is the handout's `help`.
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _vdsim
from ._vdsim import ConfigError, SimulationError

__all__ = [
    "ConfigError",
    "SimulationError",
    "Column",
    "Run",
    "Simulator",
    "load",
    "run",
    "sweep",
    "fit",
    "check",
    "explain",
    "analyze",
    "test",
    "distributed",
]
__version__ = _vdsim.__version__


def __dir__() -> List[str]:
    """The public names only (PEP 562), not the modules and types used inside."""
    return sorted(__all__ + ["__version__"])


def _pandas():
    """pandas, or an ImportError that says how to get it (it is optional)."""
    try:
        import pandas
    except ModuleNotFoundError as e:
        raise ModuleNotFoundError(
            "this needs pandas, which vdsim does not install by itself: pip install pandas "
            "(or pip install 'vdsim[pandas]')"
        ) from e
    return pandas

ConfigLike = Union[str, "os.PathLike[str]", Mapping[str, Any], None, "_vdsim.Config"]


@dataclass(frozen=True)
class Column:
    """A history column: its name, unit (SI, rad) and what it is."""

    name: str
    unit: str
    description: str


def _set_texts(set: Optional[Mapping[str, Any]]) -> List[str]:
    """`{"driver.deltaf_deg": 4}` as `["driver.deltaf_deg=4"]` (TOML values)."""
    if not set:
        return []
    return [f"{key}={_toml_value(value)}" for key, value in set.items()]


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, np.integer, np.floating)):
        return repr(float(value)) if isinstance(value, (float, np.floating)) else str(int(value))
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise ConfigError(f"cannot write {value!r} as a config value")


def load(
    config: ConfigLike = None, set: Optional[Mapping[str, Any]] = None, base_dir: str = ".", vehicle_only: bool = False
) -> "_vdsim.Config":
    """The checked config.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        A path to a TOML file, TOML text, a dict of sections, or None for the
        built-in default (the handout's Simulation #1).
    set : dict, optional
        Overrides applied first, ``{"simulation.tmodel": "fiala"}`` (as the
        CLI's ``--set``).
    base_dir : str, default "."
        Where files a TOML text or dict names are looked up.
    vehicle_only : bool, default False
        A config without ``[driver]`` is complete (the standard tests define
        their own).

    Returns
    -------
    vdsim Config
        The config, checked, with its resolved text.

    Raises
    ------
    ConfigError
        The config or an override is not valid: the message names the key,
        the value and what is allowed, as the CLI's does.
    """
    sets = _set_texts(set)
    if isinstance(config, _vdsim.Config):
        if not sets:
            return config
        return _vdsim.load(config.text, "text", list(config.overrides) + sets, config.base_dir, vehicle_only)
    if config is None:
        return _vdsim.load("", "builtin", sets, ".", vehicle_only)
    if isinstance(config, Mapping):
        return _vdsim.load(json.dumps(config), "json", sets, base_dir, vehicle_only)
    text = os.fspath(config)
    if "\n" in text or text.lstrip().startswith("["):
        return _vdsim.load(text, "text", sets, base_dir, vehicle_only)
    return _vdsim.load(text, "path", sets, ".", vehicle_only)


def _history(columns, flat, capacity, length) -> Dict[str, np.ndarray]:
    """The column block as one read-only numpy view per column (no copy)."""
    block = np.asarray(flat).reshape(len(columns), capacity)[:, :length] if columns else np.zeros((0, 0))
    block.flags.writeable = False
    return {name: block[i] for i, (name, _, _) in enumerate(columns)}


class Run:
    """A finished run.

    Attributes
    ----------
    history : dict of str to numpy.ndarray
        Each history column by name (read-only float64, the values of
        history.csv).
    columns : list of Column
        The columns' names, units (SI, rad) and descriptions, in order.
    summary : dict
        The content of summary.json.
    config : vdsim Config
        The config that made it.
    """

    def __init__(self, config, columns, flat, capacity, length, summary):
        self.config = config
        self.columns: List[Column] = [Column(*c) for c in columns]
        self.history: Dict[str, np.ndarray] = _history(columns, flat, capacity, length)
        self.summary: Dict[str, Any] = json.loads(summary)

    def __len__(self) -> int:
        return len(next(iter(self.history.values()))) if self.history else 0

    def __repr__(self) -> str:
        return f"<vdsim.Run {self.config.name}: {len(self)} points, {len(self.columns)} columns, {self.summary.get('status')}>"

    def to_pandas(self):
        """The history as a pandas DataFrame.

        Returns
        -------
        pandas.DataFrame
            One column per history column, in order.

        Raises
        ------
        ModuleNotFoundError
            pandas is not installed (``pip install pandas``).
        """
        pd = _pandas()

        return pd.DataFrame({c.name: self.history[c.name] for c in self.columns})


def run(config: ConfigLike = None, set: Optional[Mapping[str, Any]] = None, allow_unstable: bool = False) -> Run:
    """Runs the config to the end, in Rust with the GIL released.

    The handout's loop steering -> torques -> slips -> loads -> tireforces ->
    derivs -> integrate at every step, every intermediate value kept, behind
    the stability guard.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        A path to a TOML file, TOML text, a dict of sections, or None for the
        built-in default (the handout's Simulation #1).
    set : dict, optional
        Overrides applied first, ``{"simulation.tmodel": "fiala"}`` (as the
        CLI's ``--set``).
    allow_unstable : bool, default False
        Run even where the step lies outside the method's stability region.

    Returns
    -------
    Run
        ``history`` (numpy arrays by column, the values of history.csv),
        ``columns`` and ``summary`` (the content of summary.json).

    Raises
    ------
    ConfigError
        The config or an override is not valid: the message names the key,
        the value and what is allowed, as the CLI's does.
    SimulationError
        The run went wrong (or, without `allow_unstable`, its step is
        unstable): ``t``, ``block``, ``quantity``, ``wheel`` say where, and
        ``run`` holds the history up to there.
    """
    cfg = load(config, set)
    columns, flat, capacity, length, summary, failure = _vdsim.run(cfg, allow_unstable)
    result = Run(cfg, columns, flat, capacity, length, summary)
    if failure is not None:
        message, t, kind, block, quantity, wheel = failure
        error = SimulationError(message)
        error.t, error.kind, error.block, error.quantity, error.wheel = t, kind, block, quantity, wheel
        error.run = result
        raise error
    return result


def _cases(vary: Mapping[str, Sequence[Any]]) -> List[List[str]]:
    """Every combination of the values, the last key varying fastest (as the CLI)."""
    cases: List[List[str]] = [[]]
    for key, values in vary.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
            raise ConfigError(f"`{key}`: give a list of values")
        texts = [f"{key}={_toml_value(v)}" for v in values]
        if not texts:
            raise ConfigError(f"`{key}`: give at least one value")
        cases = [case + [t] for case in cases for t in texts]
    return cases


def _read_csv(source, **options):
    """A CSV of shortest round-trip numbers read back bit for bit, empty cells as NaN."""
    pd = _pandas()

    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    return pd.read_csv(source, keep_default_na=False, na_values=[""], **exact, **options)


# sweep.csv's text columns: text even where every cell of a chunk is empty,
# so chunks concatenate to the frame of one sweep.
_SWEEP_TEXT_COLUMNS = {name: str for name in ("status", "error", "warnings")}


def _sweep_frame(text: str):
    """sweep.csv's text as a DataFrame."""
    return _read_csv(io.StringIO(text), dtype=_SWEEP_TEXT_COLUMNS)


def sweep(
    config: ConfigLike = None,
    vary: Optional[Mapping[str, Sequence[Any]]] = None,
    set: Optional[Mapping[str, Any]] = None,
    threads: Optional[int] = None,
    allow_unstable: bool = False,
):
    """Runs the config once for every combination of the `vary` values.

    In parallel in Rust with the GIL released; the last key varies fastest,
    as in the CLI.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        A path to a TOML file, TOML text, a dict of sections, or None for the
        built-in default (the handout's Simulation #1).
    vary : dict of str to sequence
        Keys and their values, ``{"simulation.speed": [10, 20, 30]}``.
    set : dict, optional
        Overrides applied first, ``{"simulation.tmodel": "fiala"}`` (as the
        CLI's ``--set``).
    threads : int, optional
        Worker threads (default: every core).
    allow_unstable : bool, default False
        As for `run`.

    Returns
    -------
    pandas.DataFrame
        The rows of sweep.csv: the varied values, status, error, warnings,
        the key figures and the step-response metrics (empty where a run has
        not settled).

    Raises
    ------
    ConfigError
        The config, an override or a value of any run is not valid: every
        run's config is checked before any runs.
    ModuleNotFoundError
        pandas is not installed (``pip install pandas``).
    """
    if not vary:
        raise ConfigError("`vary`: give at least one key and its values")
    cfg = load(config, set)
    text = _vdsim.sweep(cfg, list(vary.keys()), _cases(vary), threads, allow_unstable)
    return _sweep_frame(text)


def fit(
    config: Union[str, "os.PathLike[str]"],
    params: Sequence[str],
    targets: Sequence[str],
    logs: Optional[Sequence[Union[str, "os.PathLike[str]"]]] = None,
    holdout: Optional[Sequence[Union[str, "os.PathLike[str]"]]] = None,
    set: Optional[Mapping[str, Any]] = None,
) -> Dict[str, Any]:
    """Fits parameters of a config to its logged drive, as `vdsim fit` does.

    Parameters
    ----------
    config : str or os.PathLike
        A config file with a ``[log]``.
    params : sequence of str
        The parameters, ``"vehicle.Ca.front"`` or with bounds
        ``"vehicle.mu_peak=0.5:1.5"``.
    targets : sequence of str
        The channels compared, ``["r", "ay"]``.
    logs : sequence of path, optional
        CSV logs with the same columns, fitted together (default: the
        config's own).
    holdout : sequence of path, optional
        Logs only scored, not fitted.
    set : dict, optional
        Overrides applied first, ``{"simulation.tmodel": "fiala"}`` (as the
        CLI's ``--set``).

    Returns
    -------
    dict
        The content of fit.json: each parameter's start, value, std_error
        and whether it is determined; the correlation; the rms per log before
        and after; runs and seconds.

    Raises
    ------
    ConfigError
        The config or an override is not valid: the message names the key,
        the value and what is allowed, as the CLI's does.
    SimulationError
        A run of the fit went wrong.
    """
    text = _vdsim.fit(
        os.fspath(config),
        list(params),
        list(targets),
        [os.fspath(p) for p in (logs or [])],
        [os.fspath(p) for p in (holdout or [])],
        _set_texts(set),
    )
    return json.loads(text)


def check(config: ConfigLike = None, set: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """The resolved config, as `vdsim check` prints it.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        A path to a TOML file, TOML text, a dict of sections, or None for the
        built-in default (the handout's Simulation #1).
    set : dict, optional
        Overrides applied first, ``{"simulation.tmodel": "fiala"}`` (as the
        CLI's ``--set``).

    Returns
    -------
    dict
        Every section and key, defaults filled in, angles in rad.

    Raises
    ------
    ConfigError
        The config or an override is not valid: the message names the key,
        the value and what is allowed, as the CLI's does.
    """
    return json.loads(load(config, set).resolved_json())


def explain(topic: Optional[str] = None) -> str:
    """The handout's `help`: what `vdsim explain TOPIC --markdown` prints.

    Parameters
    ----------
    topic : str, optional
        A block, model, tire, steer mode, integrator, analysis or test
        (``"tireforces"``; other names lead to their topic, ``"ode45"`` to
        ``"dopri5"``). None lists them all.

    Returns
    -------
    str
        Markdown: the call, its equations, parameters, units, an example and
        related topics.

    Raises
    ------
    ConfigError
        Nothing is called `topic` (the message names the closest topics).
    """
    return _vdsim.explain(topic)


class Simulator:
    """A simulation advanced one step at a time, for controllers written in
    Python (gym style); usable from any thread.

    Parameters
    ----------
    config : str, os.PathLike, dict, vdsim Config or None
        As for `run`; its integrator must be fixed-step (euler, heun, rk4).
    set : dict, optional
        Overrides applied first.

    Raises
    ------
    ConfigError
        The config is not valid, or its integrator is adaptive.

    Examples
    --------
    >>> sim = vdsim.Simulator("examples/hw1-fiala.toml")
    >>> obs = sim.reset()
    >>> while sim.t < 3.0:
    ...     obs = sim.step(steer=0.03)  # front road-wheel angle, rad, held for one dt
    """

    def __init__(self, config: ConfigLike = None, set: Optional[Mapping[str, Any]] = None):
        self.config = load(config, set)
        self._stepper = _vdsim.Stepper(self.config)
        self._names = self._stepper.names()

    @property
    def t(self) -> float:
        """Time of the current point, s."""
        return self._stepper.t

    @property
    def dt(self) -> float:
        """The step, s."""
        return self._stepper.dt

    @property
    def names(self) -> List[str]:
        """The observation's keys: t, then the history columns."""
        return list(self._names)

    def _observation(self) -> Dict[str, float]:
        return dict(zip(self._names, self._stepper.observation().tolist()))

    def reset(self) -> Dict[str, float]:
        """Back to the initial state at t = 0.

        Returns
        -------
        dict of str to float
            The first observation: t and every history column.
        """
        self._stepper.reset()
        return self._observation()

    def step(self, steer: Optional[float] = None, torque: Optional[Sequence[float]] = None) -> Dict[str, float]:
        """Advances one dt with the inputs held.

        Parameters
        ----------
        steer : float, optional
            The front road-wheel angle, rad (default: the config's steering).
        torque : sequence of 4 float, optional
            Wheel torques [lf, rf, lr, rr], N m (default: the config's).

        Returns
        -------
        dict of str to float
            The observation at the new time: t and every history column.

        Raises
        ------
        SimulationError
            The step went wrong (non-finite, or beyond the envelope), with
            where.
        """
        self._stepper.step(steer, None if torque is None else [float(v) for v in torque])
        return self._observation()

    def state(self) -> np.ndarray:
        """The state vector.

        Returns
        -------
        numpy.ndarray
            The model's states in order (SI, rad), a copy.
        """
        return self._stepper.state()

    def history(self) -> Run:
        """What the stepping has recorded.

        Returns
        -------
        Run
            The points stepped from, then the current one: what `run`
            records for the same inputs.
        """
        columns, flat, capacity, length = self._stepper.history()
        return Run(self.config, columns, flat, capacity, length, "{}")


from . import analyze, distributed, test  # noqa: E402  (they use the names above)
