"""nasch: Nagel-Schreckenberg (NaSch) and ASEP traffic models from Python.

A fast, seeded, bit-reproducible engine; the theories of Chowdhury, Ghosh, Majumdar, Sinha &
Stinchcombe (1997) and more (2-cluster, exact finite ring, COMF, pair COMF, n-cluster, exact
open road); and the panels of the `nasch` repository, all through the same Rust code as
``cargo xtask figures``: the same parameters and seed give the same numbers, bit for bit.

Units: space in sites, time in steps (ASEP: time units of N random picks); a density ``c`` is
vehicles per site, a flux vehicles per site per step, a gap the number of empty sites in front
of a vehicle. Defaults marked "config default" are those of a config file (README, "Explore your
own parameters"): length 10 000 sites, warmup 10 000 steps, steps 100 000, a sample every 10
steps, 8 replicas, seed 1997.

Long runs release the GIL and stop on Ctrl-C (``KeyboardInterrupt`` within a second); threads
default to all cores and never change a number. Bad arguments raise ``ValueError`` (or
``TypeError`` for a wrong type) with the config's own message: which parameter, what is allowed.

    >>> import nasch
    >>> r = nasch.simulate(vmax=5, p=0.5, density=0.1, length=1000, steps=2000)
    >>> r.gap.p[:3], r.flux.mean
"""

from __future__ import annotations

import csv as _csv
import io as _io
import json as _json
import numbers as _numbers
from dataclasses import dataclass
from typing import Dict, List, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _nasch

__all__ = [
    "simulate",
    "theory",
    "space_time",
    "sweep",
    "load_panel",
    "run_config",
    "Estimate",
    "Distribution",
    "Simulation",
    "TheoryCurve",
    "PanelData",
    "SweepColumns",
    "EMPTY",
]

__version__ = "0.1.0"

#: The value of an empty site in a space-time diagram (``nasch.space_time``).
EMPTY: int = _nasch.EMPTY


class Estimate(NamedTuple):
    """A mean over independent replicas and its standard error."""

    mean: float
    stderr: float


@dataclass(frozen=True)
class Distribution:
    """A distribution over ``x`` (gap, distance between jams, speed or time headway; for a
    density profile the site), with standard errors from the replicas.

    ``per_replica[r, i]`` is replica ``r``'s own normalised histogram at ``x[i]``.
    """

    x: np.ndarray
    p: np.ndarray
    stderr: np.ndarray
    per_replica: np.ndarray


def _int(name: str, v):
    """``v`` as an int for the engine, ``None`` kept; a bool or a non-integer is a TypeError
    naming the parameter (NumPy integers are fine)."""
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, _numbers.Integral):
        raise TypeError(f"{name}: expected a whole number, got {type(v).__name__} {v!r}")
    if not -(2**63) <= int(v) < 2**63:
        raise ValueError(f"{name}: {int(v)} is out of range (a 64-bit whole number)")
    return int(v)


def _float(name: str, v):
    """``v`` as a float, ``None`` kept; a non-number is a TypeError naming the parameter."""
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, _numbers.Real):
        raise TypeError(f"{name}: expected a number, got {type(v).__name__} {v!r}")
    return float(v)


def _str(name: str, v):
    if v is None or isinstance(v, str):
        return v
    raise TypeError(f"{name}: expected a string, got {type(v).__name__} {v!r}")


def _estimate(d: dict) -> Estimate:
    return Estimate(d["mean"], d["stderr"])


def _distribution(d: dict) -> Distribution:
    return Distribution(d["x"], d["p"], d["stderr"], d["per_replica"])


@dataclass(frozen=True)
class Simulation:
    """What ``nasch.simulate`` measured.

    Attributes: ``gap``, ``jam_distance``, ``speed``, ``time_headway`` (a ``Distribution``,
    or ``None`` if not asked for); ``flux`` (vehicles per site per step), ``jammed_fraction``
    (share of vehicles at speed 0), ``mean_speed`` (sites per step) and ``flux_drift`` (second
    half of the run minus the first: consistent with 0 once the warm-up sufficed), each an
    ``Estimate``; ``density`` (realised, ``N/L``), ``vehicles`` ``N``, ``length`` ``L``,
    ``replicas``, ``samples_per_replica``, ``car_updates``, ``effective_p`` (the braking
    probability simulated, ``p`` to 64 binary digits); ``stream`` (the random streams used);
    ``configs``: per observable, the TOML config that ``cargo xtask figures --config`` runs to
    the same numbers.
    """

    gap: Optional[Distribution]
    jam_distance: Optional[Distribution]
    speed: Optional[Distribution]
    time_headway: Optional[Distribution]
    flux: Estimate
    jammed_fraction: Estimate
    mean_speed: Estimate
    flux_drift: Estimate
    density: float
    vehicles: int
    length: int
    replicas: int
    samples_per_replica: int
    car_updates: int
    effective_p: Optional[float]
    stream: str
    configs: Dict[str, str]


def simulate(
    vmax: Optional[int] = None,
    p: Optional[float] = None,
    density: float = 0.1,
    length: Optional[int] = None,
    warmup: Optional[int] = None,
    steps: Optional[int] = None,
    sample_every: Optional[int] = None,
    replicas: Optional[int] = None,
    seed: Optional[int] = None,
    model: str = "nasch",
    observables: Sequence[str] = ("gap", "jam_distance", "speed", "time_headway"),
    detectors: Optional[int] = None,
    x_max: Optional[int] = None,
    p0: Optional[float] = None,
    initial: Optional[str] = None,
    threads: Optional[int] = None,
    progress: bool = False,
) -> Simulation:
    """Simulate a ring of ``length`` sites at density ``density`` and measure its distributions.

    Parameters
    ----------
    vmax : largest speed in sites per step (default 5; none for the ASEP).
    p : braking probability (default 0.5; none for the ASEP).
    density : vehicles per site ``c``, ``0 < c <= 1``; ``N = round(c L)`` vehicles (default 0.1).
    length : ring sites ``L`` (config default 10 000).
    warmup, steps : steps discarded, then measured (config defaults 10 000 and 100 000).
    sample_every : a sample after every this many measured steps (config default 10).
    replicas : independent runs, each its own random stream; error bars come from them
        (config default 8, at least 2).
    seed : the run's seed (config default 1997).
    model : ``"nasch"``, ``"vdr"`` (slow to start, needs ``p0``) or ``"asep"``.
    observables : any of ``"gap"``, ``"jam_distance"``, ``"speed"``, ``"time_headway"``; all
        come from the same runs.
    detectors : time-headway detectors, equally spaced bonds (default: every bond; must divide
        ``length``).
    x_max : largest x returned for every distribution (default: the largest seen).
    p0 : the slow-to-start model's braking probability at rest.
    initial : ``"random"`` (config default), ``"homogeneous"`` or ``"megajam"``.
    threads : worker threads (default all cores; the numbers do not depend on it).
    progress : a progress bar on the terminal (stderr).
    """
    if isinstance(observables, str):
        observables = [observables]
    d = _nasch.simulate(
        _str("model", model),
        _int("vmax", vmax),
        _float("p", p),
        _float("p0", p0),
        _float("density", density),
        _int("length", length),
        _int("warmup", warmup),
        _int("steps", steps),
        _int("sample_every", sample_every),
        _int("replicas", replicas),
        _int("seed", seed),
        _str("initial", initial),
        [_str("observables", o) for o in observables],
        _int("detectors", detectors),
        _int("x_max", x_max),
        _int("threads", threads),
        bool(progress),
    )
    dist = {k: _distribution(d[k]) if k in d else None for k in
            ("gap", "jam_distance", "speed", "time_headway")}
    return Simulation(
        **dist,
        flux=_estimate(d["flux"]),
        jammed_fraction=_estimate(d["jammed_fraction"]),
        mean_speed=_estimate(d["mean_speed"]),
        flux_drift=_estimate(d["flux_drift"]),
        density=d["density"],
        vehicles=d["vehicles"],
        length=d["length"],
        replicas=d["replicas"],
        samples_per_replica=d["samples_per_replica"],
        car_updates=d["car_updates"],
        effective_p=d["effective_p"],
        stream=d["stream"],
        configs=dict(d["configs"]),
    )


@dataclass(frozen=True)
class TheoryCurve:
    """A theory's distribution ``p`` over ``x``, with its flux and jammed fraction where the
    theory has them (else ``None``), at ``density`` (an exact ring's realised ``N/L``; an open
    road's exact bulk density). ``numpy.asarray(curve)`` is ``curve.p``."""

    x: np.ndarray
    p: np.ndarray
    flux: Optional[float]
    jammed_fraction: Optional[float]
    density: float

    def __array__(self, dtype=None, copy=None):
        return np.asarray(self.p, dtype=dtype)


def theory(
    source: str,
    observable: str = "gap",
    vmax: Optional[int] = None,
    p: Optional[float] = None,
    density: Optional[float] = None,
    x_max: Optional[int] = None,
    n: Optional[int] = None,
    length: Optional[int] = None,
    alpha: Optional[float] = None,
    beta: Optional[float] = None,
) -> TheoryCurve:
    """A theory curve, as a config's theory series computes it.

    Parameters
    ----------
    source : ``"mean_field"`` (Eq. 2), ``"two_cluster"`` (Eqs. 12, 49-50; vmax = 1),
        ``"exact_ring"`` (NaSch vmax = 1 on a ring of ``length`` sites), ``"comf"``,
        ``"comf2"``, ``"n_cluster"`` (with ``n``) or ``"exact_open"`` (an open road with
        ``alpha`` and ``beta``, vmax = 1: observable ``"density_profile"``).
    observable : ``"gap"``, ``"jam_distance"``, ``"speed"``, ``"time_headway"`` or
        ``"density_profile"``.
    vmax, p : the NaSch model's largest speed and braking probability.
    density : vehicles per site ``c``, ``0 < c < 1`` (none for ``exact_open``).
    x_max : the largest x (not for a density profile, which has one point per site).
    n : the cluster size of ``"n_cluster"``.
    length : the ring of ``"exact_ring"`` or the road of ``"exact_open"`` (config default
        10 000).
    alpha, beta : an open road's entry and exit probabilities.
    """
    d = _nasch.theory(
        _str("source", source),
        _str("observable", observable),
        _int("vmax", vmax),
        _float("p", p),
        _float("density", density),
        _int("x_max", x_max),
        _int("n", n),
        _int("length", length),
        _float("alpha", alpha),
        _float("beta", beta),
    )
    return TheoryCurve(d["x"], d["p"], d["flux"], d["jammed_fraction"], d["density"])


def space_time(
    vmax: Optional[int] = None,
    p: Optional[float] = None,
    density: float = 0.1,
    length: Optional[int] = None,
    warmup: Optional[int] = None,
    sites: int = 500,
    steps: int = 500,
    first_site: Optional[int] = None,
    seed: Optional[int] = None,
    model: str = "nasch",
    p0: Optional[float] = None,
    initial: Optional[str] = None,
) -> np.ndarray:
    """A space-time diagram: a ``(steps, sites)`` ``uint8`` array, row ``t`` the ring after
    measured step ``t + 1``, each cell the speed of the vehicle on that site (its move in that
    step) or ``nasch.EMPTY`` (255). The window starts at ``first_site`` (default 0) after
    ``warmup`` steps; the other parameters are those of ``simulate`` (replica 0 of its
    streams). The array is the engine's own buffer, not a copy.
    """
    return _nasch.space_time(
        _str("model", model),
        _int("vmax", vmax),
        _float("p", p),
        _float("p0", p0),
        _float("density", density),
        _int("length", length),
        _int("warmup", warmup),
        _int("seed", seed),
        _str("initial", initial),
        _int("sites", sites),
        _int("steps", steps),
        _int("first_site", first_site),
    )


def _columns(text: str) -> Dict[str, Union[np.ndarray, List[str]]]:
    """A CSV's columns: numbers as float arrays (an empty cell is NaN), text as lists."""
    rows = list(_csv.reader(_io.StringIO(text)))
    header, body = rows[0], rows[1:]
    out: Dict[str, Union[np.ndarray, List[str]]] = {}
    for j, name in enumerate(header):
        cells = [r[j] if j < len(r) else "" for r in body]
        try:
            out[name] = np.array([float(c) if c != "" else np.nan for c in cells])
        except ValueError:
            out[name] = cells
    return out


class SweepColumns(dict):
    """The columns of a sweep CSV, name -> NumPy array (numbers) or list (text), one entry per
    grid point; ``config`` is the equivalent config's TOML text."""

    config: str


def sweep(
    vmax: Optional[Sequence[int]] = None,
    p: Optional[Sequence[float]] = None,
    density: Sequence[float] = (0.1,),
    length: Optional[int] = None,
    warmup: Optional[int] = None,
    steps: Optional[int] = None,
    sample_every: Optional[int] = None,
    replicas: Optional[int] = None,
    seed: Optional[int] = None,
    model: str = "nasch",
    x_max: int = 40,
    p0: Optional[float] = None,
    initial: Optional[str] = None,
    threads: Optional[int] = None,
    progress: bool = False,
) -> SweepColumns:
    """Monte Carlo over the grid ``vmax x p x density``: a dict of columns (NumPy arrays for
    numbers, lists for text), the columns of a sweep CSV (flux and its error, jammed fraction,
    the peaks of the gap distribution in ``0..=x_max``, ...), one row per grid point, so
    ``pandas.DataFrame(nasch.sweep(...))`` works. ``vmax`` and ``p`` default to 5 and 0.5.
    Parameters otherwise as for ``simulate``; the grid point ``k`` is series ``k`` of the
    equivalent config (its random streams), whose text is the result's ``config`` attribute.
    """
    vs = None if vmax is None else [_int("vmax", v) for v in vmax]
    ps = None if p is None else [_float("p", x) for x in p]
    if model != "asep":
        vs = vs if vs is not None else [5]
        ps = ps if ps is not None else [0.5]
    csv_text, config = _nasch.sweep(
        _str("model", model),
        vs,
        ps,
        _float("p0", p0),
        [_float("density", c) for c in density],
        _int("length", length),
        _int("warmup", warmup),
        _int("steps", steps),
        _int("sample_every", sample_every),
        _int("replicas", replicas),
        _int("seed", seed),
        _str("initial", initial),
        _int("x_max", x_max),
        _int("threads", threads),
        bool(progress),
    )
    out = SweepColumns(_columns(csv_text))
    out.config = config
    return out


def load_panel(path: str) -> dict:
    """A config file, validated, as the dict the CLI records in its JSON: every parameter of
    every series resolved. A bad file raises ``ValueError`` naming file, line and field."""
    return _json.loads(_nasch.load_panel(str(path)))


@dataclass(frozen=True)
class PanelData:
    """The data a config produces: ``series`` (per series its ``label``, ``source`` and a
    ``Distribution``), ``columns`` (the CSV's columns), ``csv`` (the CSV text
    ``cargo xtask figures`` writes), ``metadata`` (its JSON), and for a space-time panel the
    ``diagrams`` as ``uint8`` arrays."""

    series: List[dict]
    columns: Dict[str, Union[np.ndarray, List[str]]]
    csv: str
    metadata: dict
    diagrams: List[np.ndarray]


def run_config(
    path: str,
    quick: bool = False,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    progress: bool = False,
) -> PanelData:
    """Run a config file as ``cargo xtask figures --config path`` does (``quick``: steps / 10,
    as ``--quick``; ``seed`` instead of the config's), without writing files."""
    d = _nasch.run_config(str(path), bool(quick), _int("seed", seed), _int("threads", threads),
                          bool(progress))
    series = [
        {
            "label": s["label"],
            "source": s["source"],
            "distribution": _distribution(s),
        }
        for s in d["series"]
    ]
    return PanelData(
        series=series,
        columns=_columns(d["csv"]),
        csv=d["csv"],
        metadata=_json.loads(d["json"]),
        diagrams=list(d["diagrams"]),
    )
