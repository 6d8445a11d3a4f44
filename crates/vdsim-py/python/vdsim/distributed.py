"""Sweeps and Monte Carlo studies on a Dask cluster, for studies too big for
one machine. Each task is a chunk of runs that runs in Rust, in parallel on
its worker; the results come back as the same DataFrame `vdsim.sweep` gives.
Needs the optional extra: `pip install ./crates/vdsim-py[distributed]`.

The config travels to the workers as its TOML text; files it names (data
tables, paths) are read on the worker, relative to the config's folder, so
they must be reachable there too (a shared file system)."""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

from . import ConfigError, _cases, _sweep_frame, _toml_value, _vdsim, load


def _chunk_csv(text: str, base_dir: str, overrides: List[str], keys: List[str], cases: List[List[str]], allow_unstable: bool) -> str:
    """Runs one chunk on a worker: `sweep.csv`'s text of these cases."""
    cfg = _vdsim.load(text, "text", overrides, base_dir)
    return _vdsim.sweep(cfg, keys, cases, None, allow_unstable)


def _run_cases(client, cfg, keys: List[str], cases: List[List[str]], chunk: int, allow_unstable: bool):
    import pandas as pd

    if chunk < 1:
        raise ConfigError("`chunk` must be at least 1")
    # Every case is checked here first: bad input is ConfigError before any task is sent.
    for i, case in enumerate(cases):
        try:
            _vdsim.load(cfg.text, "text", list(cfg.overrides) + case, cfg.base_dir)
        except ConfigError as e:
            raise ConfigError(f"run {i + 1} of the sweep ({', '.join(case)}): {e}") from None
    parts = [cases[i : i + chunk] for i in range(0, len(cases), chunk)]
    futures = [
        client.submit(_chunk_csv, cfg.text, cfg.base_dir, list(cfg.overrides), keys, part, allow_unstable, pure=False)
        for part in parts
    ]
    texts = client.gather(futures)
    frames = [_sweep_frame(t) for t in texts]
    return pd.concat(frames, ignore_index=True) if frames else _sweep_frame(",".join(keys) + "\n")


def sweep(client, config=None, vary: Optional[Mapping[str, Sequence[Any]]] = None, chunk: int = 64,
          set: Optional[Mapping[str, Any]] = None, allow_unstable: bool = False):
    """`vdsim.sweep` on a Dask cluster.

    Parameters
    ----------
    client : dask.distributed.Client
        The cluster's client.
    config : str, os.PathLike, dict, vdsim Config or None
        As for `vdsim.run`.
    vary : dict of str to sequence
        Keys and their values, ``{"simulation.speed": [10, 20, 30]}``.
    chunk : int, default 64
        Runs per task.
    set : dict, optional
        Overrides applied first.
    allow_unstable : bool, default False
        As for `vdsim.run`.

    Returns
    -------
    pandas.DataFrame
        The frame `vdsim.sweep` gives, rows in the same order.

    Raises
    ------
    ConfigError
        The config, an override or a value is not valid.
    """
    if not vary:
        raise ConfigError("`vary`: give at least one key and its values")
    cfg = load(config, set)
    return _run_cases(client, cfg, list(vary.keys()), _cases(vary), chunk, allow_unstable)


def _sample(rng: np.random.Generator, key: str, spec: Mapping[str, Any], n: int) -> np.ndarray:
    kind = spec.get("dist", spec.get("distribution"))
    if kind == "normal":
        return rng.normal(float(spec["mean"]), float(spec["std"]), n)
    if kind == "uniform":
        return rng.uniform(float(spec["low"]), float(spec["high"]), n)
    raise ConfigError(f"`{key}`: distribution {kind!r}; use {{'dist': 'normal', 'mean': .., 'std': ..}} or {{'dist': 'uniform', 'low': .., 'high': ..}}")


def monte_carlo(client, config=None, distributions: Optional[Mapping[str, Mapping[str, Any]]] = None, n: int = 100,
                seed: int = 0, chunk: int = 64, set: Optional[Mapping[str, Any]] = None, allow_unstable: bool = False):
    """Runs with parameters drawn at random, on a Dask cluster.

    Parameters
    ----------
    client : dask.distributed.Client
        The cluster's client.
    config : str, os.PathLike, dict, vdsim Config or None
        As for `vdsim.run`.
    distributions : dict of str to dict
        Each key's distribution, ``{"vehicle.m": {"dist": "normal", "mean":
        1737, "std": 50}}`` or ``{"dist": "uniform", "low": .., "high": ..}``.
    n : int, default 100
        Draws (runs).
    seed : int, default 0
        The seed of numpy's PCG64; keys are drawn in the order given, so the
        draws are reproducible.
    chunk : int, default 64
        Runs per task.
    set : dict, optional
        Overrides applied first.
    allow_unstable : bool, default False
        As for `vdsim.run`.

    Returns
    -------
    pandas.DataFrame
        The sweep frame, one row per draw, the drawn values under their keys.

    Raises
    ------
    ConfigError
        The config, an override or a distribution is not valid.
    """
    if not distributions:
        raise ConfigError("`distributions`: give at least one key and its distribution")
    if n < 1:
        raise ConfigError("`n` must be at least 1")
    cfg = load(config, set)
    rng = np.random.default_rng(seed)
    draws: Dict[str, np.ndarray] = {key: _sample(rng, key, spec, n) for key, spec in distributions.items()}
    cases = [[f"{key}={_toml_value(float(values[i]))}" for key, values in draws.items()] for i in range(n)]
    return _run_cases(client, cfg, list(distributions.keys()), cases, chunk, allow_unstable)
