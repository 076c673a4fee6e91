"""nasch: Nagel-Schreckenberg (NaSch) and ASEP traffic models from Python.

A fast, seeded, bit-reproducible engine; the theories of Chowdhury, Ghosh, Majumdar, Sinha &
Stinchcombe (1997) and more (2-cluster, exact finite ring, COMF, pair COMF, n-cluster, exact
open road); and the panels of the `nasch` repository, all through the same Rust code as
``cargo xtask figures``: the same parameters and seed give the same numbers, bit for bit.

Units: space in sites, time in steps (ASEP: time units of N random picks); a density ``c`` is
vehicles per site, a flux vehicles per site per step, a gap the number of empty sites in front
of a vehicle. The defaults in the signatures are those of a config file (README, "Explore your
own parameters"); every argument after the first is keyword-only.

Long runs release the GIL and stop on Ctrl-C (``KeyboardInterrupt`` within a second); threads
default to all cores and never change a number. Bad arguments raise ``ValueError`` (or
``TypeError`` for a wrong type) with the config's own message: which parameter, what is allowed.

    >>> import nasch
    >>> r = nasch.simulate(vmax=5, p=0.5, density=0.1, length=1000, steps=2000)
    >>> r.gap.pmf[:3], r.flux.mean
"""

from __future__ import annotations

import json as _json
import numbers as _numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Dict, List, Literal, NamedTuple, Optional, Sequence, Union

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
    "Window",
    "Lanes",
    "LaneDistribution",
    "Kinds",
    "KindDistribution",
    "TheoryCurve",
    "PanelData",
    "SweepColumns",
    "Series",
    "Panel",
    "Model",
    "Observable",
    "Source",
    "Initial",
    "Boundary",
    "EMPTY",
]

#: A model: NaSch, its slow-to-start variant (needs ``p0``), or the ASEP.
Model = Literal["nasch", "vdr", "asep"]
#: What a distribution is of (profiles are per site: ``theory`` draws an open road's density
#: profile, ``simulate(profile=True)`` measures both; no theory draws a space-time diagram or
#: a speed profile).
Observable = Literal["gap", "jam_distance", "speed", "time_headway", "space_time",
                     "density_profile", "speed_profile"]
#: A theory source.
Source = Literal["mean_field", "two_cluster", "exact_ring", "comf", "comf2", "n_cluster",
                 "exact_open"]
#: The configuration a ring starts from.
Initial = Literal["random", "homogeneous", "megajam"]
#: A ring, or an open road fed at its entry and emptied at its exit.
Boundary = Literal["ring", "open"]


def _pandas():
    """pandas, or an ImportError saying how to get it (it is an optional dependency)."""
    try:
        import pandas
    except ImportError as e:
        raise ImportError("to_pandas() needs pandas: pip install pandas "
                          "(or pip install 'nasch[pandas]')") from e
    return pandas

__version__ = "0.1.0"

#: The value of an empty site in a space-time diagram (``nasch.space_time``).
EMPTY: int = _nasch.EMPTY


class Estimate(NamedTuple):
    """A mean over independent replicas and its standard error."""

    mean: float
    stderr: float

    def __repr__(self) -> str:
        return f"{self.mean:.6g} ± {self.stderr:.2g}"


@dataclass(frozen=True)
class Distribution:
    """A distribution over ``x`` (gap, distance between jams, speed or time headway; for a
    density profile the site), with standard errors from the replicas.

    Attributes
    ----------
    x : numpy.ndarray
        The values, ``0..=x_max`` (a density profile: the sites ``1..=L``).
    pmf : numpy.ndarray
        ``P(x)``, the mean over replicas (also ``.p``, its older name).
    stderr : numpy.ndarray
        The standard error of each ``P(x)``.
    per_replica : numpy.ndarray
        ``per_replica[r, i]`` is replica ``r``'s own normalised histogram at ``x[i]``.
    """

    x: np.ndarray
    pmf: np.ndarray
    stderr: np.ndarray
    per_replica: np.ndarray

    @property
    def p(self) -> np.ndarray:
        """``pmf`` under its older name (``p`` is the braking probability everywhere else)."""
        return self.pmf

    def __repr__(self) -> str:
        if len(self.x) == 0:
            return "Distribution(empty)"
        mode = int(self.x[int(np.argmax(self.pmf))])
        return (f"Distribution(x = {int(self.x[0])}..{int(self.x[-1])}, mode at {mode}, "
                f"{self.per_replica.shape[0]} replicas)")

    def to_pandas(self):
        """The distribution as a ``pandas.DataFrame`` with columns ``x``, ``pmf``, ``stderr``."""
        return _pandas().DataFrame({"x": self.x, "pmf": self.pmf, "stderr": self.stderr})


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


def _floats(name: str, xs):
    """A sequence of numbers as floats, ``None`` kept; a non-number is a TypeError naming it."""
    return None if xs is None else [_float(name, x) for x in xs]


def _str(name: str, v):
    if v is None or isinstance(v, str):
        return v
    raise TypeError(f"{name}: expected a string, got {type(v).__name__} {v!r}")


def _bool(name: str, v):
    if v is None or isinstance(v, (bool, np.bool_)):
        return None if v is None else bool(v)
    raise TypeError(f"{name}: expected True or False, got {type(v).__name__} {v!r}")


_ZONE_KEYS = ("first_site", "sites", "p", "vmax")
_WINDOW_KEYS = ("name", "first_site", "sites", "detector")


def _windows(windows) -> list:
    """``windows`` (mappings with ``name``, ``first_site``, ``sites`` and optionally
    ``detector``) as the engine's tuples; a wrong key or type is an error naming
    ``windows[i]``."""
    if isinstance(windows, Mapping):
        windows = [windows]
    out = []
    for i, w in enumerate(windows):
        name = f"windows[{i}]"
        if not isinstance(w, Mapping):
            raise TypeError(f"{name}: expected a mapping with name, first_site, sites and "
                            f"optionally detector, got {type(w).__name__} {w!r}")
        unknown = [k for k in w if k not in _WINDOW_KEYS]
        if unknown:
            raise ValueError(f"{name}: unknown key {unknown[0]!r}, expected some of "
                             "name, first_site, sites, detector")
        for k in ("name", "first_site", "sites"):
            if k not in w:
                raise ValueError(f"{name}: {k} is required")
        out.append((
            _str(f"{name}.name", w["name"]),
            _int(f"{name}.first_site", w["first_site"]),
            _int(f"{name}.sites", w["sites"]),
            _int(f"{name}.detector", w.get("detector")),
        ))
    return out


def _zones(zones) -> list:
    """``zones`` (mappings with ``first_site``, ``sites`` and ``p`` and/or ``vmax``) as the
    engine's tuples; a wrong key or type is an error naming ``zones[i]``."""
    if isinstance(zones, Mapping):
        zones = [zones]
    out = []
    for i, z in enumerate(zones):
        name = f"zones[{i}]"
        if not isinstance(z, Mapping):
            raise TypeError(f"{name}: expected a mapping with first_site, sites, p and/or vmax, "
                            f"got {type(z).__name__} {z!r}")
        unknown = [k for k in z if k not in _ZONE_KEYS]
        if unknown:
            raise ValueError(f"{name}: unknown key {unknown[0]!r}, expected some of "
                             "first_site, sites, p, vmax")
        for k in ("first_site", "sites"):
            if k not in z:
                raise ValueError(f"{name}: {k} is required")
        out.append((
            _int(f"{name}.first_site", z["first_site"]),
            _int(f"{name}.sites", z["sites"]),
            _float(f"{name}.p", z.get("p")),
            _int(f"{name}.vmax", z.get("vmax")),
        ))
    return out


def _road(boundary, density, default, open_only: dict):
    """``boundary`` checked, as the config writes it (``None`` for a ring), and the density to
    use: a ring's (``default`` if not given) takes none of ``open_only``; an open road has no
    density and needs ``alpha`` and ``beta``. Errors name the parameter."""
    boundary = _str("boundary", boundary)
    if boundary not in ("ring", "open"):
        raise ValueError(f"boundary: unknown road {boundary!r}, expected \"ring\" or \"open\"")
    if boundary == "ring":
        for name, v in open_only.items():
            if v is not None:
                raise ValueError(f"{name}: only an open road has it; add boundary=\"open\"")
        return None, default if density is None else density
    if density is not None:
        raise ValueError("density: an open road has no density to set (it starts empty and is "
                         "fed at rate alpha); give alpha and beta, or boundary=\"ring\"")
    for name in ("alpha", "beta"):
        if open_only[name] is None:
            raise ValueError(f"{name}: an open road needs {name}, its "
                             f"{'entry' if name == 'alpha' else 'exit'} rate")
    return boundary, None


def _bulk(bulk):
    """An open road's bulk window (a mapping with ``first_site`` and ``sites``) as the engine's
    pair; a wrong key or type is an error naming ``bulk``."""
    if bulk is None:
        return None
    if not isinstance(bulk, Mapping):
        raise TypeError("bulk: expected a mapping with first_site and sites, got "
                        f"{type(bulk).__name__} {bulk!r}")
    unknown = [k for k in bulk if k not in ("first_site", "sites")]
    if unknown:
        raise ValueError(f"bulk: unknown key {unknown[0]!r}, expected first_site and sites")
    for k in ("first_site", "sites"):
        if k not in bulk:
            raise ValueError(f"bulk: {k} is required")
    return (_int("bulk.first_site", bulk["first_site"]), _int("bulk.sites", bulk["sites"]))


_LANE_KEYS = ("p_change", "rule", "ahead", "look_back", "pass_on_right")


def _lane_change(lane_change) -> tuple:
    """``lane_change`` (a mapping with some of ``p_change``, ``rule``, ``ahead``,
    ``look_back``, ``pass_on_right``) as the engine's tuple; a wrong key or type is an error
    naming it."""
    if lane_change is None:
        return (None, None, None, None, None)
    if not isinstance(lane_change, Mapping):
        raise TypeError("lane_change: expected a mapping with some of p_change, rule, ahead, "
                        f"look_back, pass_on_right, got {type(lane_change).__name__} "
                        f"{lane_change!r}")
    unknown = [k for k in lane_change if k not in _LANE_KEYS]
    if unknown:
        raise ValueError(f"lane_change: unknown key {unknown[0]!r}, expected some of "
                         "p_change, rule, ahead, look_back, pass_on_right")
    return (
        _float("lane_change.p_change", lane_change.get("p_change")),
        _str("lane_change.rule", lane_change.get("rule")),
        _str("lane_change.ahead", lane_change.get("ahead")),
        _int("lane_change.look_back", lane_change.get("look_back")),
        _bool("lane_change.pass_on_right", lane_change.get("pass_on_right")),
    )


def _estimate(d: dict) -> Estimate:
    return Estimate(d["mean"], d["stderr"])


def _distribution(d: dict) -> Distribution:
    return Distribution(d["x"], d["p"], d["stderr"], d["per_replica"])


@dataclass(frozen=True)
class LaneDistribution:
    """A distribution lane by lane: ``p[k]`` and ``stderr[k]`` of lane ``k + 1`` (lane 1 the
    right-hand one) at ``x``.

    Attributes
    ----------
    x : numpy.ndarray of int, shape (n,)
    p, stderr : numpy.ndarray of float, shape (lanes, n)
    """

    x: np.ndarray
    p: np.ndarray
    stderr: np.ndarray


@dataclass(frozen=True)
class Lanes:
    """What ``nasch.simulate`` measured lane by lane on a road of several lanes.

    Attributes
    ----------
    count : int
        Lanes ``K``.
    change_rate : Estimate
        Lane changes per vehicle per step.
    share, share_stderr : numpy.ndarray, shape (lanes,)
        Each lane's share of the vehicles (lane 1, the right-hand one, first), with errors.
    flux, flux_stderr : numpy.ndarray, shape (lanes,)
        Each lane's flux ``sum of v / L`` over its own ``L`` sites.
    gap, jam_distance, speed, time_headway : LaneDistribution or None
        The distributions asked for, with a lane axis.
    """

    count: int
    change_rate: Estimate
    share: np.ndarray
    share_stderr: np.ndarray
    flux: np.ndarray
    flux_stderr: np.ndarray
    gap: Optional[LaneDistribution] = None
    jam_distance: Optional[LaneDistribution] = None
    speed: Optional[LaneDistribution] = None
    time_headway: Optional[LaneDistribution] = None


def _lanes(d: Optional[dict]) -> Optional[Lanes]:
    if d is None:
        return None
    per = {k: LaneDistribution(d[k]["x"], d[k]["p"], d[k]["stderr"])
           for k in ("gap", "jam_distance", "speed", "time_headway") if k in d}
    return Lanes(
        count=d["count"],
        change_rate=_estimate(d["change_rate"]),
        share=d["share"]["mean"],
        share_stderr=d["share"]["stderr"],
        flux=d["flux"]["mean"],
        flux_stderr=d["flux"]["stderr"],
        **per,
    )


@dataclass(frozen=True)
class KindDistribution:
    """A distribution kind by kind: ``p[0]`` and ``stderr[0]`` of the road's own vehicles,
    ``p[1]`` and ``stderr[1]`` of the slow ones, at ``x``.

    Attributes
    ----------
    x : numpy.ndarray of int, shape (n,)
    p, stderr : numpy.ndarray of float, shape (2, n)
    """

    x: np.ndarray
    p: np.ndarray
    stderr: np.ndarray


@dataclass(frozen=True)
class Kinds:
    """What ``nasch.simulate`` measured kind by kind on a road with slow vehicles (index 0 the
    road's own vehicles, 1 the slow ones).

    Attributes
    ----------
    mean_speed, mean_speed_stderr : numpy.ndarray, shape (2,)
        Each kind's mean speed (0 for a kind with no vehicle), with errors.
    flux, flux_stderr : numpy.ndarray, shape (2,)
        Each kind's share of the flux ``sum of v / (K L)``: the two add up to ``flux``.
    change_rate, change_rate_stderr : numpy.ndarray, shape (2,)
        Each kind's lane changes per vehicle per step (0 on one lane).
    lane_share, lane_share_stderr : numpy.ndarray, shape (2, lanes)
        Lane usage kind by kind: the share of each kind's vehicles in each lane (lane 1, the
        right-hand one, first); each row adds up to 1.
    gap, jam_distance, speed, time_headway : KindDistribution or None
        The distributions asked for, with a kind axis: a kind's distances between jams are
        from its stopped vehicles to the next stopped vehicle ahead (of either kind), its time
        headways those its vehicles end at a detector (the time since the vehicle before, of
        either kind, crossed).
    """

    mean_speed: np.ndarray
    mean_speed_stderr: np.ndarray
    flux: np.ndarray
    flux_stderr: np.ndarray
    change_rate: np.ndarray
    change_rate_stderr: np.ndarray
    lane_share: np.ndarray
    lane_share_stderr: np.ndarray
    gap: Optional[KindDistribution] = None
    jam_distance: Optional[KindDistribution] = None
    speed: Optional[KindDistribution] = None
    time_headway: Optional[KindDistribution] = None


def _kinds(d: Optional[dict]) -> Optional[Kinds]:
    if d is None:
        return None
    per = {k: KindDistribution(d[k]["x"], d[k]["p"], d[k]["stderr"])
           for k in ("gap", "jam_distance", "speed", "time_headway") if k in d}
    return Kinds(
        mean_speed=d["mean_speed"]["mean"],
        mean_speed_stderr=d["mean_speed"]["stderr"],
        flux=d["flux"]["mean"],
        flux_stderr=d["flux"]["stderr"],
        change_rate=d["change_rate"]["mean"],
        change_rate_stderr=d["change_rate"]["stderr"],
        lane_share=d["lane_share"]["mean"],
        lane_share_stderr=d["lane_share"]["stderr"],
        **per,
    )


@dataclass(frozen=True)
class Window:
    """What ``nasch.simulate`` measured in one of its ``windows``: the vehicles standing on the
    window's sites at each sample.

    Attributes
    ----------
    gap, jam_distance, speed, time_headway : Distribution or None
        The distributions asked for (the time headways at the window's detector site).
    density : Estimate
        Vehicles per site of the window.
    mean_speed : Estimate
        Mean speed of its vehicles.
    jammed_fraction : Estimate
        Share of its vehicles at speed 0.
    configs : dict of str to str
        Per observable, the TOML config that ``cargo xtask figures --config`` runs to the same
        numbers (its series shows the window).
    """

    gap: Optional[Distribution]
    jam_distance: Optional[Distribution]
    speed: Optional[Distribution]
    time_headway: Optional[Distribution]
    density: Estimate
    mean_speed: Estimate
    jammed_fraction: Estimate
    configs: Dict[str, str]


@dataclass(frozen=True)
class Simulation:
    """What ``nasch.simulate`` measured.

    Attributes
    ----------
    gap, jam_distance, speed, time_headway : Distribution or None
        The distributions asked for (``None`` for the others).
    flux : Estimate
        Vehicles per site per step.
    jammed_fraction : Estimate
        Share of vehicles at speed 0.
    mean_speed : Estimate
        Sites per step.
    flux_drift : Estimate
        Second half of the run minus the first: consistent with 0 once the warm-up sufficed.
    density : float or None
        The realised density ``N/L`` of a ring (``None`` on an open road: see
        ``bulk_density``).
    vehicles : int or None
        ``N`` on a ring (``None`` on an open road, whose vehicles come and go).
    length : int
        ``L``.
    boundary : {"ring", "open"}
        The road.
    alpha, beta : float or None
        An open road's entry and exit rates.
    bulk_density : Estimate or None
        An open road's density in its bulk window (per lane), where its distributions and
        scalars are measured; ``flux`` is its current (per lane).
    replicas, samples_per_replica, car_updates : int
        The statistics behind the numbers.
    effective_p : float or None
        The braking probability simulated (``p`` to 64 binary digits).
    stream : str
        The random streams used.
    configs : dict of str to str
        Per observable, the TOML config that ``cargo xtask figures --config`` runs to the same
        numbers.
    windows : dict of str to Window
        Per window asked for (by name), its distributions and scalars.
    density_profile, speed_profile : Distribution or None
        With ``profile=True``: per site ``x = 1..=length`` the occupation and the mean speed of
        the vehicles there (in ``p``), with errors from the replicas.
    lanes : Lanes or None
        With ``lanes >= 2``: the lane-change rate, each lane's share of the vehicles and flux,
        and the distributions lane by lane (the others are of all lanes together).
    kinds : Kinds or None
        With ``slow_fraction``: each kind's mean speed and share of the flux, and the gap and
        speed distributions kind by kind (the others are of all vehicles together).
    """

    gap: Optional[Distribution]
    jam_distance: Optional[Distribution]
    speed: Optional[Distribution]
    time_headway: Optional[Distribution]
    flux: Estimate
    jammed_fraction: Estimate
    mean_speed: Estimate
    flux_drift: Estimate
    density: Optional[float]
    vehicles: Optional[int]
    length: int
    replicas: int
    samples_per_replica: int
    car_updates: int
    effective_p: Optional[float]
    stream: str
    configs: Dict[str, str]
    windows: Dict[str, Window] = field(default_factory=dict)
    density_profile: Optional[Distribution] = None
    speed_profile: Optional[Distribution] = None
    lanes: Optional[Lanes] = None
    kinds: Optional[Kinds] = None
    boundary: Boundary = "ring"
    alpha: Optional[float] = None
    beta: Optional[float] = None
    bulk_density: Optional[Estimate] = None

    def _distributions(self) -> Dict[str, Distribution]:
        names = ("gap", "jam_distance", "speed", "time_headway")
        return {n: getattr(self, n) for n in names if getattr(self, n) is not None}

    def __repr__(self) -> str:
        if self.boundary == "open":
            road = (f"open road, alpha = {self.alpha:.6g}, beta = {self.beta:.6g}, "
                    f"L = {self.length}, bulk density = {self.bulk_density!r}")
        else:
            road = f"c = {self.density:.6g}, L = {self.length}, N = {self.vehicles}"
        return (f"Simulation({road}, {self.replicas} replicas, flux = {self.flux!r}, "
                f"distributions: {', '.join(self._distributions())})")

    def to_pandas(self):
        """The distributions as one long ``pandas.DataFrame``: columns ``observable``, ``x``,
        ``pmf``, ``stderr``."""
        pd = _pandas()
        frames = [d.to_pandas().assign(observable=name)
                  for name, d in self._distributions().items()]
        out = pd.concat(frames, ignore_index=True)
        return out[["observable", "x", "pmf", "stderr"]]


def simulate(
    *,
    vmax: Optional[int] = None,
    p: Optional[float] = None,
    density: Optional[float] = None,
    length: int = 10_000,
    warmup: int = 10_000,
    steps: int = 100_000,
    sample_every: int = 10,
    replicas: int = 8,
    seed: int = 1997,
    model: Model = "nasch",
    observables: Optional[Sequence[Observable]] = None,
    detectors: Optional[int] = None,
    x_max: Optional[int] = None,
    p0: Optional[float] = None,
    initial: Optional[Initial] = None,
    threads: Optional[int] = None,
    progress: bool = False,
    zones: Sequence[Mapping] = (),
    windows: Sequence[Mapping] = (),
    profile: bool = False,
    lanes: int = 1,
    lane_change: Optional[Mapping] = None,
    slow_fraction: Optional[float] = None,
    slow_vmax: Optional[int] = None,
    slow_p: Optional[float] = None,
    boundary: Boundary = "ring",
    alpha: Optional[float] = None,
    beta: Optional[float] = None,
    bulk: Optional[Mapping] = None,
) -> Simulation:
    """Simulate a ring of ``length`` sites at density ``density``, or an open road fed at rate
    ``alpha`` and emptied at rate ``beta``, and measure its distributions.

    Parameters
    ----------
    vmax : int, optional
        Largest speed in sites per step: 5 for NaSch and VDR if not given; the ASEP has none.
    p : float, optional
        Braking probability: 0.5 for NaSch and VDR if not given; the ASEP has none.
    density : float, optional
        Vehicles per site ``c`` of a ring, ``0 < c <= 1`` (0.1 if not given); ``N = round(c K
        L)`` vehicles on ``K`` lanes. An open road has none (its density is measured).
    length : int
        Sites ``L`` of the ring or the open road (of each lane).
    warmup, steps : int
        Steps discarded, then measured.
    sample_every : int
        A sample after every this many measured steps.
    replicas : int
        Independent runs, each its own random stream; error bars come from them (at least 2).
    seed : int
        The run's seed.
    model : {"nasch", "vdr", "asep"}
        The update rule; ``"vdr"`` (slow to start) needs ``p0``.
    observables : sequence of {"gap", "jam_distance", "speed", "time_headway"}, optional
        What to measure; all come from the same runs (all four if not given). On several
        lanes (or with slow vehicles) each lane's time-headway detectors stand at the road's
        sites ``k L / n``.
    detectors : int, optional
        Time-headway detectors, equally spaced bonds (every bond if not given; must divide
        ``length``).
    x_max : int, optional
        Largest x returned for every distribution (the largest seen if not given).
    p0 : float, optional
        The slow-to-start model's braking probability at rest.
    initial : {"random", "homogeneous", "megajam"}, optional
        The configuration a ring starts from (``"random"`` if not given; an open road starts
        empty).
    threads : int, optional
        Worker threads (all cores if not given; the numbers do not depend on it).
    progress : bool
        A progress bar on the terminal (stderr).
    zones : sequence of mappings
        Stretches of the ring with their own braking probability and/or speed limit, each
        ``{"first_site": s, "sites": n, "p": q, "vmax": v}`` (sites numbered ``1..=length``;
        ``p`` and/or ``vmax``); a vehicle uses the zone of the site it stands on at the start
        of the step. NaSch and VDR only; zones may not overlap.
    windows : sequence of mappings
        Stretches of the ring observed on their own, each ``{"name": n, "first_site": s,
        "sites": k, "detector": d}`` (``detector``, the site whose leaving vehicles give the
        window's time headways, defaults to the window's middle): their distributions and
        scalars are in ``Simulation.windows[n]``, from the same runs.
    profile : bool
        Also measure the density and the mean speed at every site (``density_profile``,
        ``speed_profile``).
    lanes : int
        Lanes ``K`` of ``length`` sites each, ``1..=8`` (NaSch and VDR on a ring); density and
        flux read per lane (``N/(K L)``, ``sum of v/(K L)``), per-lane numbers in
        ``Simulation.lanes``.
    lane_change : mapping, optional
        The lane change before every step's forward update (Rickert et al. 1996), with some of
        ``p_change`` (probability that a vehicle with a target changes, default 1),
        ``rule`` (``"symmetric"``, default, or ``"keep_right"``), ``ahead`` (``"gap_ge_l"``,
        default: the gap ahead in the target lane at least ``l = min(v + 1, vmax)``, or
        ``"gap_gt_l"``), ``look_back`` (empty sites needed behind the target site, default
        ``vmax``), ``pass_on_right`` (``False``: a vehicle never draws level with the vehicle
        ahead of it in the lane to its left; default ``True``). docs/config.md, "Several
        lanes", pins the rules.
    slow_fraction : float, optional
        Makes ``round(slow_fraction N)`` of the vehicles slow, ``0 <= slow_fraction <= 1``,
        chosen at random at the start (NaSch and VDR on a ring, one lane or several);
        per-kind numbers in ``Simulation.kinds``.
    slow_vmax : int, optional
        The slow vehicles' vmax, ``1..=vmax`` (the road's if not given).
    slow_p : float, optional
        Their braking probability (the road's ``p`` if not given). docs/config.md, "Two kinds
        of vehicles", pins the rules.
    boundary : {"ring", "open"}
        ``"open"``: an open road of ``length`` sites (NaSch and the slow-to-start model, one
        lane or several), starting empty; README, "Open roads", pins its entry and exit. Its
        distributions and scalars are those of its bulk window, ``flux`` is its current.
    alpha, beta : float
        An open road's entry and exit rates, ``0 < alpha, beta <= 1`` (both required there).
    bulk : mapping, optional
        An open road's bulk window, ``{"first_site": s, "sites": n}`` (sites ``1..=length``;
        the middle half if not given).

    Returns
    -------
    Simulation
    """
    boundary, density = _road(boundary, density, 0.1, dict(alpha=alpha, beta=beta, bulk=bulk))
    if observables is None:
        names = ("gap", "jam_distance", "speed", "time_headway")
        observables = names
    if isinstance(observables, str):
        observables = [observables]
    d = _nasch.simulate(
        _str("model", model),
        _int("vmax", vmax),
        _float("p", p),
        _float("p0", p0),
        (boundary, _float("density", density), (_float("alpha", alpha), _float("beta", beta)),
         _bulk(bulk)),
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
        _zones(zones),
        _windows(windows),
        bool(profile),
        None if lanes == 1 else _int("lanes", lanes),
        _lane_change(lane_change),
        (_float("slow_fraction", slow_fraction), _int("slow_vmax", slow_vmax),
         _float("slow_p", slow_p)),
    )
    names = ("gap", "jam_distance", "speed", "time_headway")
    dist = {k: _distribution(d[k]) if k in d else None for k in names}
    in_windows = {
        name: Window(
            **{k: _distribution(w[k]) if k in w else None for k in names},
            density=_estimate(w["density"]),
            mean_speed=_estimate(w["mean_speed"]),
            jammed_fraction=_estimate(w["jammed_fraction"]),
            configs=dict(w["configs"]),
        )
        for name, w in d["windows"].items()
    }
    profiles = {k: _distribution(d[k]) for k in ("density_profile", "speed_profile") if k in d}
    return Simulation(
        **dist,
        flux=_estimate(d["flux"]),
        jammed_fraction=_estimate(d["jammed_fraction"]),
        mean_speed=_estimate(d["mean_speed"]),
        flux_drift=_estimate(d["flux_drift"]),
        density=d.get("density"),
        vehicles=d.get("vehicles"),
        length=d["length"],
        replicas=d["replicas"],
        samples_per_replica=d["samples_per_replica"],
        car_updates=d["car_updates"],
        effective_p=d["effective_p"],
        stream=d["stream"],
        configs=dict(d["configs"]),
        windows=in_windows,
        lanes=_lanes(d.get("lanes")),
        kinds=_kinds(d.get("kinds")),
        boundary="ring" if boundary is None else boundary,
        alpha=d.get("alpha"),
        beta=d.get("beta"),
        bulk_density=_estimate(d["bulk_density"]) if "bulk_density" in d else None,
        **profiles,
    )


@dataclass(frozen=True)
class TheoryCurve:
    """A theory's distribution.

    Attributes
    ----------
    x : numpy.ndarray
        The values.
    pmf : numpy.ndarray
        ``P(x)`` (also ``.p``, its older name); ``numpy.asarray(curve)`` is this array.
    flux, jammed_fraction : float or None
        Where the theory gives them.
    density : float
        The density it is at (an exact ring's realised ``N/L``; an open road's exact bulk
        density).
    """

    x: np.ndarray
    pmf: np.ndarray
    flux: Optional[float]
    jammed_fraction: Optional[float]
    density: float

    @property
    def p(self) -> np.ndarray:
        """``pmf`` under its older name."""
        return self.pmf

    def __array__(self, dtype=None, copy=None):
        return np.asarray(self.pmf, dtype=dtype)

    def __repr__(self) -> str:
        flux = "no flux" if self.flux is None else f"flux = {self.flux:.6g}"
        return (f"TheoryCurve(c = {self.density:.6g}, x = {int(self.x[0])}..{int(self.x[-1])}, "
                f"{flux})" if len(self.x) else f"TheoryCurve(c = {self.density:.6g}, empty)")

    def to_pandas(self):
        """The curve as a ``pandas.DataFrame`` with columns ``x`` and ``pmf``."""
        return _pandas().DataFrame({"x": self.x, "pmf": self.pmf})


def theory(
    source: Source,
    observable: Observable = "gap",
    *,
    vmax: Optional[int] = None,
    p: Optional[float] = None,
    density: Optional[float] = None,
    x_max: Optional[int] = None,
    n: Optional[int] = None,
    length: int = 10_000,
    alpha: Optional[float] = None,
    beta: Optional[float] = None,
) -> TheoryCurve:
    """A theory curve, as a config's theory series computes it.

    Parameters
    ----------
    source : {"mean_field", "two_cluster", "exact_ring", "comf", "comf2", "n_cluster", \
"exact_open"}
        ``"mean_field"`` (Eq. 2), ``"two_cluster"`` (Eqs. 12, 49-50; vmax = 1),
        ``"exact_ring"`` (NaSch vmax = 1 on a ring of ``length`` sites), ``"comf"``,
        ``"comf2"``, ``"n_cluster"`` (with ``n``) or ``"exact_open"`` (an open road with
        ``alpha`` and ``beta``, vmax = 1: observable ``"density_profile"``).
    observable : {"gap", "jam_distance", "speed", "time_headway", "density_profile"}
        What the curve is of.
    vmax, p : int, float, optional
        The NaSch model's largest speed and braking probability.
    density : float, optional
        Vehicles per site ``c``, ``0 < c < 1`` (none for ``exact_open``).
    x_max : int, optional
        The largest x (not for a density profile, which has one point per site).
    n : int, optional
        The cluster size of ``"n_cluster"``.
    length : int
        The ring of ``"exact_ring"`` or the road of ``"exact_open"``.
    alpha, beta : float, optional
        An open road's entry and exit probabilities.

    Returns
    -------
    TheoryCurve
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
    *,
    vmax: Optional[int] = None,
    p: Optional[float] = None,
    density: float = 0.1,
    length: int = 10_000,
    warmup: int = 10_000,
    sites: int = 500,
    steps: int = 500,
    first_site: int = 0,
    seed: int = 1997,
    model: Model = "nasch",
    p0: Optional[float] = None,
    initial: Initial = "random",
) -> np.ndarray:
    """A space-time diagram of ``sites`` sites over ``steps`` steps after the warm-up.

    Parameters
    ----------
    sites, steps : int
        The window: sites ``first_site ..`` over the steps after ``warmup``.
    first_site : int
        The window's first site.
    vmax, p, density, length, warmup, seed, model, p0, initial
        As for ``simulate`` (replica 0 of its streams).

    Returns
    -------
    numpy.ndarray
        A ``(steps, sites)`` ``uint8`` array, row ``t`` the ring after measured step ``t + 1``,
        each cell the speed of the vehicle on that site (its move in that step) or
        ``nasch.EMPTY`` (255). The array is the engine's own buffer, not a copy.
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


class SweepColumns(dict):
    """The columns of a sweep CSV, name -> NumPy array (numbers) or list (text), one entry per
    grid point; ``config`` is the equivalent config's TOML text."""

    config: str

    def __repr__(self) -> str:
        rows = len(next(iter(self.values()))) if self else 0
        return f"SweepColumns({rows} grid points; columns {', '.join(self)})"

    def to_pandas(self):
        """The columns as a ``pandas.DataFrame``, one row per grid point."""
        return _pandas().DataFrame(dict(self))


def sweep(
    *,
    vmax: Optional[Sequence[int]] = None,
    p: Optional[Sequence[float]] = None,
    density: Optional[Sequence[float]] = None,
    length: int = 10_000,
    warmup: int = 10_000,
    steps: int = 100_000,
    sample_every: int = 10,
    replicas: int = 8,
    seed: int = 1997,
    model: Model = "nasch",
    x_max: int = 40,
    p0: Optional[float] = None,
    initial: Optional[Initial] = None,
    threads: Optional[int] = None,
    progress: bool = False,
    zones: Sequence[Mapping] = (),
    zone_p: Optional[Sequence[float]] = None,
    zone_sites: Optional[Sequence[int]] = None,
    zone_vmax: Optional[Sequence[int]] = None,
    boundary: Boundary = "ring",
    alpha: Optional[Sequence[float]] = None,
    beta: Optional[Sequence[float]] = None,
) -> SweepColumns:
    """Monte Carlo over the grid ``vmax x p x density``, or ``vmax x p x alpha x beta`` on an
    open road.

    Parameters
    ----------
    vmax, p : sequence, optional
        The grid's axes (``[5]`` and ``[0.5]`` if not given; the ASEP has neither).
    density : sequence of float, optional
        The density axis of a ring (``[0.1]`` if not given).
    boundary : {"ring", "open"}
        ``"open"``: every grid point an open road of ``length`` sites (as in ``simulate``).
    alpha, beta : sequence of float
        An open road's axes of entry and exit rates (both required there; the phase diagram
        ``J(alpha, beta)`` of ``configs/open-phase-diagram.toml``); the columns ``alpha``,
        ``beta`` name each point (``first_site``, ``sites`` its bulk window), ``flux`` is its
        current and ``density`` the density measured in the bulk window.
    x_max : int
        The gap distribution's peaks are sought in ``0..=x_max``.
    length, warmup, steps, sample_every, replicas, seed, model, p0, initial, threads, progress, zones
        As for ``simulate`` (the zones are those of every grid point's ring).
    zone_p, zone_sites, zone_vmax : sequence, optional
        Axes of the first zone's braking probability, length and speed limit (the config's
        ``[[sweep]]`` keys of the same names): each grid point's ring has its first zone changed
        so, and the columns ``zone_p``, ``zone_sites``, ``zone_vmax`` name it.

    Returns
    -------
    SweepColumns
        The columns of a sweep CSV (flux and its error, jammed fraction, the peaks of the gap
        distribution, ``mass_in_range``: the share of that distribution within ``x_max``,
        below 0.99 of which one peak decides no regime, ...), one row per grid point, so that
        ``pandas.DataFrame(result)`` and ``result.to_pandas()`` work. Grid point ``k`` is series ``k`` of the equivalent config
        (its random streams), whose text is the result's ``config`` attribute.
    """
    vs = None if vmax is None else [_int("vmax", v) for v in vmax]
    ps = None if p is None else [_float("p", x) for x in p]
    boundary, density = _road(boundary, density, (0.1,), dict(alpha=alpha, beta=beta))
    if model != "asep":
        vs = vs if vs is not None else [5]
        ps = ps if ps is not None else [0.5]
    columns, config = _nasch.sweep(
        _str("model", model),
        vs,
        ps,
        _float("p0", p0),
        (boundary, _floats("density", density), (_floats("alpha", alpha), _floats("beta", beta))),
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
        _zones(zones),
        (None if zone_p is None else [_float("zone_p", x) for x in zone_p],
         None if zone_sites is None else [_int("zone_sites", x) for x in zone_sites],
         None if zone_vmax is None else [_int("zone_vmax", x) for x in zone_vmax]),
    )
    out = SweepColumns(columns)
    out.config = config
    return out


def _key(name: str, doc: str) -> property:
    """A read-only attribute that is the dict's ``name`` entry."""
    return property(lambda self: self[name], doc=doc)


class Panel(dict):
    """A validated config, as the dict the CLI records in its JSON (every parameter of every
    series resolved), its main keys also as attributes."""

    id: str = _key("id", "``figure.id``: the name of its files.")
    title: str = _key("title", "The title drawn over the panel.")
    observable: str = _key("observable", "What the panel measures.")
    x_max: int = _key("x_max", "The largest x written and drawn.")
    run: Dict[str, Any] = _key("run", "The run lengths, replicas and seed.")
    series: List[Dict[str, Any]] = _key("series", "Every series, resolved.")

    def __repr__(self) -> str:
        return f"Panel({self.id!r}, {len(self.series)} series: {self.title!r})"


def load_panel(path: str) -> Panel:
    """A config file, validated.

    Parameters
    ----------
    path : str or path-like
        The config file.

    Returns
    -------
    Panel
        A bad file raises ``ValueError`` naming file, line and field.
    """
    return Panel(_json.loads(_nasch.load_panel(str(path))))


@dataclass(frozen=True)
class Series:
    """One series of a panel's data: its ``label``, ``source`` (``"mc"`` or a theory) and
    ``distribution``; ``series["label"]`` works as well as ``series.label``."""

    label: str
    source: str
    distribution: Distribution

    def __getitem__(self, key: str):
        return getattr(self, key)

    def __repr__(self) -> str:
        return f"Series({self.label!r}, {self.source})"


@dataclass(frozen=True)
class PanelData:
    """The data a config produces.

    Attributes
    ----------
    series : list of Series
        Per series its label, source and distribution.
    columns : dict
        The CSV's columns (NumPy arrays for numbers, lists for text).
    csv : str
        The CSV text ``cargo xtask figures`` writes.
    metadata : dict
        Its JSON.
    diagrams : list of numpy.ndarray
        A space-time panel's diagrams, ``uint8``.
    """

    series: List[Series]
    columns: Dict[str, Union[np.ndarray, List[str]]]
    csv: str
    metadata: dict
    diagrams: List[np.ndarray]

    def __repr__(self) -> str:
        rows = len(next(iter(self.columns.values()))) if self.columns else 0
        return (f"PanelData({self.metadata.get('config', {}).get('id', '?')!r}, "
                f"{len(self.series)} series, {rows} CSV rows, {len(self.diagrams)} diagrams)")

    def to_pandas(self):
        """The CSV's columns as a ``pandas.DataFrame``."""
        return _pandas().DataFrame(self.columns)


def run_config(
    path: str,
    *,
    quick: bool = False,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    progress: bool = False,
) -> PanelData:
    """Run a config file as ``cargo xtask figures --config path`` does, without writing files.

    Parameters
    ----------
    path : str or path-like
        The config file.
    quick : bool
        ``steps / 10``, as ``--quick``.
    seed : int, optional
        A seed instead of the config's.
    threads : int, optional
        Worker threads (all cores if not given).
    progress : bool
        A progress bar on the terminal (stderr).

    Returns
    -------
    PanelData
    """
    d = _nasch.run_config(str(path), bool(quick), _int("seed", seed), _int("threads", threads),
                          bool(progress))
    series = [Series(s["label"], s["source"], _distribution(s)) for s in d["series"]]
    return PanelData(
        series=series,
        columns=dict(d["columns"]),
        csv=d["csv"],
        metadata=_json.loads(d["json"]),
        diagrams=list(d["diagrams"]),
    )
