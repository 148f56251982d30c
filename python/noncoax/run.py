"""A run folder of the command line (``noncoax study``, ``prepare``,
``probe``, ``fit``) as pandas tables.

Numbers are read back exactly as written (pandas' round-trip parser), so
that a refit of a run's own probes gives its ``fits.json`` to the bit.
"""

import json
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .fitting import compare_models
from .fitting import fit as fit_probes
from .model import Material, Rule

# pandas 3 parses floats exactly by default and deprecates the option.
_CSV = {"float_precision": "round_trip"} if int(pd.__version__.split(".")[0]) < 3 else {}


def _json(path):
    return json.loads(path.read_text()) if path.exists() else None


@dataclass
class Run:
    """The tables of a run folder. A table the run has not written yet is
    ``None`` (or empty, for ``probes``)."""

    root: Path
    scene: dict
    """``scene.toml``: the scene as run, every default filled in."""
    states: pd.DataFrame
    """``states.json``, one row per state (index: its name), the stress
    ``sigma`` also as the columns ``sigma_xx``, ``sigma_yy``, ``sigma_xy``."""
    probes: pd.DataFrame
    """Every ``probes/<state>.csv``, one row per probe, with a ``state``
    column."""
    fits: pd.DataFrame
    """``fits.json``, one row per fitted state (index: its name)."""
    loading: pd.DataFrame
    """``loading.csv``: the loading curve."""
    elastic: dict
    """``elastic.json`` by state: the static elastic tensor of each."""
    baselines: pd.DataFrame
    """``baselines.json``: every model's error on each state's probes."""

    def probes_of(self, state):
        """The probe table of ``state``."""
        self._state(state)
        return self.probes[self.probes["state"] == state].reset_index(drop=True)

    def _state(self, state):
        if state not in self.states.index:
            raise KeyError(f"{self.root}: no state {state!r}; the states are {list(self.states.index)}")
        return self.states.loc[state]

    def fit_options(self, **options):
        """The run's ``[fit]`` options (its scene's, or the defaults), with
        ``options`` in their place."""
        opts = dict(self.scene.get("fit", {}))
        opts.update(options)
        return opts

    def fit(self, state, probes=None, **options):
        """Fits ``state`` again, on its probes or on ``probes`` (a subset of
        :meth:`probes_of`, say one ring), with the run's fit options and
        ``options`` in their place; the row of ``fits.json`` it gives."""
        return fit_probes(**self._probe_set(state, probes), **self.fit_options(**options))

    def compare(self, state, probes=None, **options):
        """Every model of the study fitted to the probes of ``state`` (or to
        ``probes``) and scored on them: its rows of ``baselines.json``."""
        return compare_models(**self._probe_set(state, probes), **self.fit_options(**options))

    def _probe_set(self, state, probes):
        """The arguments of a fit of ``state`` on ``probes`` (default: all its
        probes): its stress, ``k̄`` and name, and the probe columns."""
        s = self._state(state)
        table = self.probes_of(state) if probes is None else probes
        return dict(sigma=s["sigma"], kbar=s["kbar"], state=state, **columns(table))

    def rule(self, state):
        """The fitted rule of ``state`` (from ``fits.json``)."""
        if self.fits is None or state not in self.fits.index:
            raise KeyError(f"{self.root}: state {state!r} has no fit in fits.json")
        return Rule.from_fit(self.fits.loc[state], self._state(state)["kbar"])

    def material(self, state):
        """The fitted rule of ``state`` with its static elastic compliance,
        which turns with the stress (it is restated in the frame of the
        state's stress)."""
        s = self._state(state)
        if self.elastic is None or state not in self.elastic:
            raise KeyError(f"{self.root}: state {state!r} has no elastic tensor in elastic.json")
        compliance = self.elastic[state]["tensor"]["compliance"]["rows"]
        return Material(self.rule(state), compliance, measured_at=s["sigma"])


def columns(table):
    """The fit's columns of a probe table (ours, or any with the same column
    names): ``dsigma``, ``deps``, ``deps_e`` as ``(n, 3)`` arrays and
    ``converged`` (the probe and its elastic twin, where it has one)."""

    def cols(prefix):
        missing = [c for c in (f"{prefix}_xx", f"{prefix}_yy", f"{prefix}_xy") if c not in table]
        if missing:
            raise KeyError(f"the probe table has no column {missing[0]}")
        return table[[f"{prefix}_xx", f"{prefix}_yy", f"{prefix}_xy"]].to_numpy(dtype=float)

    deps_e = cols("deps_e")
    if np.isnan(deps_e).any():
        raise ValueError(
            "the probes have no elastic strains (deps_e_* empty: run without elastic twins), so their plastic strains are unknown"
        )
    converged = table["converged"].map(_flag).to_numpy(dtype=bool)
    if "converged_elastic" in table:
        # Empty where the elastic response came from the static solve.
        twin = table["converged_elastic"].map(lambda v: True if pd.isna(v) else _flag(v))
        converged = converged & twin.to_numpy(dtype=bool)
    return {"dsigma": cols("dsig"), "deps": cols("deps"), "deps_e": deps_e, "converged": converged}


def _flag(v):
    """A boolean cell, parsed or still text."""
    if isinstance(v, str):
        if v.strip().lower() not in ("true", "false"):
            raise ValueError(f"a convergence flag must be true or false, got {v!r}")
        return v.strip().lower() == "true"
    return bool(v)


def read_run(path):
    """The run folder at ``path`` as a :class:`Run`."""
    root = Path(path)
    scene_path = root / "scene.toml"
    if not scene_path.exists():
        raise FileNotFoundError(f"{root} is not a run folder (no scene.toml): run `noncoax prepare` or `noncoax study` first")
    scene = tomllib.loads(scene_path.read_text())

    records = _json(root / "states.json") or []
    states = pd.DataFrame(records)
    if len(states):
        sig = np.array(states["sigma"].tolist(), dtype=float)
        states["sigma_xx"], states["sigma_yy"], states["sigma_xy"] = sig.T
        states = states.set_index("name", drop=False)
        states.index.name = None

    tables = []
    for name in states.index if len(states) else []:
        csv = root / "probes" / f"{name}.csv"
        if csv.exists():
            t = pd.read_csv(csv, **_CSV)
            t.insert(0, "state", name)
            tables.append(t)
    probes = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame(columns=["state"])

    fits = _json(root / "fits.json")
    if fits is not None:
        fits = pd.DataFrame(fits)
        if len(fits):
            fits = fits.set_index("state", drop=False)
            fits.index.name = None

    loading = pd.read_csv(root / "loading.csv", **_CSV) if (root / "loading.csv").exists() else None
    elastic = _json(root / "elastic.json")
    if elastic is not None:
        elastic = {e["state"]: e for e in elastic}
    baselines = _json(root / "baselines.json")
    if baselines is not None:
        baselines = pd.DataFrame(baselines)
    return Run(root, scene, states, probes, fits, loading, elastic, baselines)
