"""The Python package against the CLI (bit for bit), the Rust theory values, its error table,
Ctrl-C, and the space-time array."""

import csv
import io
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import nasch

SMALL = dict(vmax=5, p=0.5, density=0.2, length=500, warmup=500, steps=2000, replicas=3, seed=11)


def cli_rows(xtask, tmp_path, config_text):
    cfg = tmp_path / "py.toml"
    cfg.write_text(config_text)
    out = tmp_path / "out"
    r = xtask("figures", "--config", str(cfg), "--out", str(out))
    assert r.returncode == 0, r.stderr
    return list(csv.DictReader(io.StringIO((out / "nasch-py.csv").read_text())))


@pytest.mark.parametrize("observable", ["gap", "jam_distance", "speed", "time_headway"])
def test_simulate_is_bit_identical_to_the_cli(xtask, tmp_path, observable):
    r = nasch.simulate(**SMALL, observables=("gap", "jam_distance", "speed", "time_headway"))
    d = getattr(r, observable)
    rows = cli_rows(xtask, tmp_path, r.configs[observable])
    assert len(rows) == len(d.x)
    for row, x, p, e in zip(rows, d.x, d.p, d.stderr):
        assert int(row["x"]) == x
        # Rust writes the shortest repr that round-trips, so equality is exact.
        assert float(row["probability"]) == p, (observable, x)
        assert float(row["stderr"]) == e, (observable, x)


def test_threads_and_observables_do_not_change_a_number():
    a = nasch.simulate(**SMALL, observables=["gap"], threads=1)
    b = nasch.simulate(**SMALL, threads=2)
    assert np.array_equal(a.gap.p, b.gap.p) and np.array_equal(a.gap.per_replica, b.gap.per_replica)
    assert a.flux == b.flux
    assert a.density == 0.2 and a.vehicles == 100 and a.replicas == 3
    assert a.gap.per_replica.shape == (3, len(a.gap.x))
    np.testing.assert_allclose(a.gap.p.sum(), 1.0)
    assert a.car_updates == (500 + 2000) * 100 * 3
    assert "seed 11" in a.stream


def test_zones_are_the_cli_run_and_a_zone_of_the_road_s_own_values_changes_nothing(xtask, tmp_path):
    slippery = [dict(first_site=100, sites=150, p=0.9)]
    r = nasch.simulate(**SMALL, observables=["gap"], zones=slippery)
    assert "[[zone]]" in r.configs["gap"]
    rows = cli_rows(xtask, tmp_path, r.configs["gap"])
    assert [float(row["probability"]) for row in rows] == list(r.gap.p)
    plain = nasch.simulate(**SMALL, observables=["gap"])
    same = nasch.simulate(**SMALL, observables=["gap"], zones=[dict(first_site=1, sites=50, p=0.5)])
    assert same.flux == plain.flux and np.array_equal(same.gap.p, plain.gap.p)
    # A slippery stretch caps the flux (a queue forms behind it).
    assert r.flux.mean < plain.flux.mean - 5 * (r.flux.stderr + plain.flux.stderr)
    sw = nasch.sweep(vmax=[5], p=[0.5], density=[0.2], length=500, warmup=500, steps=2000,
                     replicas=3, seed=11, zones=slippery)
    assert sw["flux"][0] == r.flux.mean


SLIPPERY = [dict(first_site=201, sites=100, p=0.9)]
WINDOWS = [dict(name="up", first_site=101, sites=80), dict(name="down", first_site=321, sites=80,
                                                          detector=330)]


def test_windows_are_the_cli_run_and_change_nothing_else(xtask, tmp_path):
    r = nasch.simulate(**SMALL, zones=SLIPPERY, windows=WINDOWS)
    for name in ("up", "down"):
        for observable in ("gap", "time_headway"):
            d = getattr(r.windows[name], observable)
            rows = cli_rows(xtask, tmp_path, r.windows[name].configs[observable])
            assert [float(row["probability"]) for row in rows] == list(d.p), (name, observable)
    plain = nasch.simulate(**SMALL, zones=SLIPPERY)
    assert plain.windows == {}
    assert r.flux == plain.flux and np.array_equal(r.gap.p, plain.gap.p)
    assert np.array_equal(r.time_headway.p, plain.time_headway.p)
    # A queue upstream of the slippery zone, free flow downstream.
    up, down = r.windows["up"], r.windows["down"]
    assert up.density.mean > down.density.mean + 5 * (up.density.stderr + down.density.stderr)
    assert up.jammed_fraction.mean > down.jammed_fraction.mean
    assert down.mean_speed.mean > up.mean_speed.mean


def test_a_sweep_over_the_zone_is_the_cli_run_and_names_each_point_s_zone(xtask, tmp_path):
    sw = nasch.sweep(vmax=[5], p=[0.5], density=[0.2], length=500, warmup=500, steps=2000,
                     replicas=3, seed=11, zones=SLIPPERY, zone_p=[0.6, 0.9], zone_sites=[20, 100])
    assert list(sw["zone_p"]) == [0.6, 0.9, 0.6, 0.9] and list(sw["zone_sites"]) == [20, 20, 100, 100]
    assert "zone_sites = [20, 100]" in sw.config
    rows = cli_rows(xtask, tmp_path, sw.config)
    assert [float(r["flux"]) for r in rows] == list(sw["flux"])
    # The slipperier and longer zone carries less.
    assert sw["flux"][3] < sw["flux"][0]
    with pytest.raises(ValueError, match="zone_p"):
        nasch.sweep(vmax=[5], p=[0.5], density=[0.2], length=500, steps=100, replicas=2,
                    zone_p=[0.5])


def test_a_window_of_the_whole_ring_is_the_ring_and_the_profile_adds_up():
    whole = [dict(name="all", first_site=1, sites=500)]
    r = nasch.simulate(**SMALL, windows=whole, profile=True, observables=["gap", "speed"])
    w = r.windows["all"]
    assert np.array_equal(w.gap.p, r.gap.p) and np.array_equal(w.speed.p, r.speed.p)
    assert w.density.mean == pytest.approx(0.2, abs=1e-12) and w.mean_speed == r.mean_speed
    assert len(r.density_profile.x) == 500 and r.density_profile.x[0] == 1
    # Per replica the occupations add up to the vehicles, and Σ ρ(x) v(x) to the flux times L.
    assert r.density_profile.per_replica.sum(axis=1) == pytest.approx([100.0] * 3, rel=1e-12)
    flux = (r.density_profile.per_replica * r.speed_profile.per_replica).sum(axis=1) / 500
    assert flux.mean() == pytest.approx(r.flux.mean, rel=1e-9)
    assert nasch.simulate(**SMALL, observables=["gap"]).density_profile is None


def test_theory_gives_the_rust_values():
    # Eq. (12) for vmax = 1, and its flux and jammed fraction; the exact open road.
    t = nasch.theory("two_cluster", "gap", vmax=1, p=0.5, density=0.2, x_max=10)
    assert len(t.x) == 11 and np.asarray(t).shape == (11,)
    c, p = 0.2, 0.5
    # The exact vmax = 1 flux, and the mean gap (1 - c)/c of any ring state at density c.
    assert t.flux == pytest.approx((1 - np.sqrt(1 - 4 * (1 - p) * c * (1 - c))) / 2, rel=1e-12)
    assert t.jammed_fraction is not None
    long = nasch.theory("two_cluster", "gap", vmax=1, p=0.5, density=0.2, x_max=400)
    assert long.p.sum() == pytest.approx(1.0, abs=1e-12)
    assert (long.x * long.p).sum() == pytest.approx((1 - c) / c, rel=1e-10)
    ring = nasch.theory("exact_ring", "gap", vmax=1, p=0.5, density=0.2, x_max=10, length=100)
    assert ring.density == 0.2 and abs(ring.p - t.p).max() < 0.01
    o = nasch.theory("exact_open", "density_profile", vmax=1, p=0.25, alpha=0.2, beta=0.8, length=50)
    assert len(o.p) == 50 and o.x[0] == 1
    assert o.flux == pytest.approx(0.15492957746478875, abs=1e-15)
    assert o.density == pytest.approx(0.16 / 0.71, abs=1e-15)


def test_theory_matches_a_config_run(xtask, tmp_path):
    t = nasch.theory("comf", "gap", vmax=2, p=0.5, density=0.15, x_max=12)
    text = textwrap.dedent(
        """
        [figure]
        id = "nasch-py"
        observable = "gap"
        x_max = 12
        [model]
        vmax = 2
        p = 0.5
        [[series]]
        density = 0.15
        source = "comf"
        """
    )
    rows = cli_rows(xtask, tmp_path, text)
    assert [float(r["probability"]) for r in rows] == list(t.p)


def test_space_time_is_a_uint8_window_of_speeds():
    a = nasch.space_time(vmax=5, p=0.5, density=0.2, length=300, warmup=100, sites=120, steps=80, seed=3)
    assert a.shape == (80, 120) and a.dtype == np.uint8
    occupied = a != nasch.EMPTY
    assert set(np.unique(a[occupied])) <= set(range(6))
    assert 0.1 < occupied.mean() < 0.3
    assert a.flags["C_CONTIGUOUS"]
    b = nasch.space_time(vmax=5, p=0.5, density=0.2, length=300, warmup=100, sites=120, steps=80, seed=3)
    assert np.array_equal(a, b)


def test_sweep_is_columnar_and_one_row_per_grid_point():
    s = nasch.sweep(vmax=[1, 2], p=[0.25], density=[0.1, 0.3], length=200, warmup=200, steps=500, replicas=2)
    assert len(s["flux"]) == 4
    assert list(s["vmax"]) == [1, 1, 2, 2] and list(s["density"]) == [0.1, 0.3, 0.1, 0.3]
    assert s["model"] == ["nasch"] * 4
    assert np.all(s["flux"] > 0)
    assert "[sweep]" in s.config
    assert len({len(v) for v in s.values()}) == 1, "every column has one entry per grid point"
    # The share of each point's gap distribution within x_max, which decides whether its peaks
    # name a regime.
    assert np.all((s["mass_in_range"] > 0) & (s["mass_in_range"] <= 1 + 1e-12))


def test_load_panel_and_run_config(tmp_path):
    root = pathlib.Path(__file__).resolve().parents[3]
    p = nasch.load_panel(root / "configs" / "fig4.toml")
    assert p["id"] == "fig4" and len(p["series"]) > 0
    cfg = tmp_path / "small.toml"
    cfg.write_text(
        textwrap.dedent(
            """
            [figure]
            id = "small"
            observable = "gap"
            x_max = 8
            [model]
            vmax = 1
            p = 0.5
            [run]
            length = 200
            warmup = 200
            steps = 1000
            replicas = 2
            [[series]]
            density = 0.2
            [[series]]
            density = 0.2
            source = "two_cluster"
            """
        )
    )
    d = nasch.run_config(cfg, quick=True)
    assert [s["source"] for s in d.series] == ["mc", "two_cluster"]
    assert len(d.columns["probability"]) == 2 * 9
    assert d.metadata["config"]["id"] == "small" and len(d.metadata["series"]) == 2
    assert not (tmp_path / "small.csv").exists()


BAD = [
    (dict(density=1.5), ValueError, "density: density must be in 0 < c <= 1, got 1.5"),
    (dict(vmax=0), ValueError, "vmax: vmax must be between 1 and 255, got 0"),
    (dict(p=2.0), ValueError, "p: p must be a number in [0, 1], got 2"),
    (dict(length=-5), ValueError, "length: must be a whole number >= 0, got -5"),
    (dict(replicas=1), ValueError, "replicas: at least 2 replicas are needed"),
    (dict(model="bus"), ValueError, "model:"),
    (dict(model="asep", vmax=3), ValueError, "vmax: the ASEP has no vmax"),
    (dict(model="vdr"), ValueError, "p0: the slow-to-start model needs p0"),
    (dict(observables=["headways"]), ValueError, "observables: unknown observable"),
    (dict(observables=["gap"], detectors=10), ValueError, "detectors: only time headways"),
    (dict(initial="jammed"), ValueError, "initial:"),
    (dict(threads=0), ValueError, "threads: at least 1"),
    (dict(steps=5, sample_every=10), ValueError, "steps: steps (5) must be at least sample_every"),
    (dict(vmax="5"), TypeError, "vmax: expected a whole number, got str '5'"),
    (dict(vmax=True), TypeError, "vmax: expected a whole number, got bool"),
    (dict(density="dense"), TypeError, "density: expected a number, got str"),
    (dict(observables=[3]), TypeError, "observables: expected a string"),
    (dict(length=2**70), ValueError, "length"),
    (dict(zones=[dict(first_site=450, sites=100, p=0.9)]), ValueError,
     "zones[0]: sites 450..=549 run off series[0]'s ring of 500 sites"),
    (dict(zones=[dict(first_site=10, sites=100, p=1.5)]), ValueError,
     "zones[0].p: braking probability p must be in [0, 1], got 1.5"),
    (dict(zones=[dict(first_site=10, sites=100, vmax=6)]), ValueError,
     "zones[0].vmax: vmax 6 is above series[0]'s vmax 5"),
    (dict(zones=[dict(first_site=10, sites=100, p=0.9), dict(first_site=50, sites=5, p=0.1)]),
     ValueError, "zones[1]: overlaps zone[0]"),
    (dict(zones=[dict(first_site=10, sites=100)]), ValueError, "zones[0]: a zone needs its own p"),
    (dict(zones=[dict(first_site=10, sites=100, speed=2)]), ValueError,
     "zones[0]: unknown key 'speed'"),
    (dict(zones=[dict(sites=100, p=0.5)]), ValueError, "zones[0]: first_site is required"),
    (dict(zones=[dict(first_site=-1, sites=100, p=0.5)]), ValueError,
     "zones[0].first_site: must be a whole number >= 0"),
    (dict(zones=[3]), TypeError, "zones[0]: expected a mapping"),
    (dict(windows=[dict(name="a", first_site=450, sites=100)]), ValueError,
     "windows[0]: sites 450..=549 run off series[0]'s ring of 500 sites"),
    (dict(windows=[dict(name="a", first_site=10, sites=0)]), ValueError,
     "windows[0].sites: a window has at least 1 site"),
    (dict(windows=[dict(name="a", first_site=10, sites=10, detector=30)]), ValueError,
     "windows[0].detector: the detector is a site of the window, 10..=19, got 30"),
    (dict(windows=[dict(name="a", first_site=1, sites=5), dict(name="a", first_site=9, sites=5)]),
     ValueError, "windows[1].name: window[0] is called \"a\" already"),
    (dict(windows=[dict(first_site=1, sites=5)]), ValueError, "windows[0]: name is required"),
    (dict(windows=[dict(name="a", first_site=1, sites=5, width=2)]), ValueError,
     "windows[0]: unknown key 'width'"),
    (dict(windows=["up"]), TypeError, "windows[0]: expected a mapping"),
    (dict(lanes=0), ValueError, "lanes: lanes must be between 1 and 8, got 0"),
    (dict(lanes=9), ValueError, "lanes: lanes must be between 1 and 8, got 9"),
    (dict(lanes=2, lane_change=dict(p_change=1.5)), ValueError,
     "lane_change.p_change: the lane-change probability p_change must be in [0, 1], got 1.5"),
    (dict(lanes=2, lane_change=dict(rule="overtake")), ValueError, "lane_change.rule:"),
    (dict(lanes=2, lane_change=dict(ahead="far")), ValueError, "lane_change.ahead:"),
    (dict(lanes=2, lane_change=dict(rules="symmetric")), ValueError,
     "lane_change: unknown key 'rules'"),
    (dict(lane_change=dict(p_change=0.5)), ValueError, "lane_change.p_change:"),
    (dict(lanes=2, model="asep", vmax=None, p=None), ValueError, "lanes:"),
    (dict(lanes=2, observables=["time_headway"], detectors=3), ValueError, "detectors"),
    (dict(lanes="2"), TypeError, "lanes: expected a whole number"),
    (dict(lanes=2, lane_change=dict(pass_on_right="no")), TypeError,
     "lane_change.pass_on_right: expected True or False"),
    (dict(lane_change=dict(pass_on_right=False)), ValueError, "lane_change.pass_on_right:"),
    (dict(slow_fraction=1.5, slow_vmax=2), ValueError,
     "slow_fraction: the fraction of slow vehicles slow_fraction must be in [0, 1], got 1.5"),
    (dict(slow_fraction=0.1, slow_vmax=7), ValueError,
     "slow_vmax: the slow vehicles' slow_vmax must be between 1 and the road's vmax = 5, got 7"),
    (dict(slow_fraction=0.1, slow_p=-0.5), ValueError, "slow_p:"),
    (dict(slow_vmax=2), ValueError, "slow_vmax: slow_vmax describes the slow vehicles"),
    (dict(slow_fraction=0.1, zones=[dict(first_site=1, sites=10, p=0.9)]), ValueError,
     "slow_fraction: zones are for one kind of vehicle"),
    (dict(slow_fraction="0.1"), TypeError, "slow_fraction:"),
]


def test_two_lanes_have_a_lane_axis_and_without_changes_are_one_lane_twice():
    two = nasch.simulate(**dict(SMALL, lanes=2, lane_change=dict(p_change=1.0)))
    lanes = two.lanes
    assert lanes is not None and lanes.count == 2 and two.time_headway is not None
    # Each lane's detectors: the lanes' time headways together are the road's.
    th = lanes.time_headway
    assert th.p.shape == (2, len(th.x)) and np.allclose(th.p.sum(axis=1), 1.0)
    assert lanes.gap.p.shape == (2, len(lanes.gap.x)) == lanes.gap.stderr.shape
    assert lanes.share.shape == (2,) and abs(lanes.share.sum() - 1.0) < 1e-12
    assert lanes.change_rate.mean > 0
    # Per lane the probabilities sum to one; the total is the vehicle-weighted mix.
    assert np.allclose(lanes.gap.p.sum(axis=1), 1.0)
    assert two.vehicles == round(SMALL["density"] * 2 * two.length)
    # No changes: the lanes are independent rings of N/K vehicles, lane 1 drawing from the
    # replica's own stream (lane k from word k * 2**64 of it): lane 1 is the one-lane ring of the
    # same density, to the last bit.
    still = nasch.simulate(**dict(SMALL, lanes=2, lane_change=dict(p_change=0.0)))
    assert still.lanes.change_rate.mean == 0.0
    one = nasch.simulate(**dict(SMALL, observables=["gap"]))
    assert one.lanes is None and still.vehicles == 2 * one.vehicles
    n = len(one.gap.p)
    assert np.array_equal(still.lanes.gap.p[0, :n], one.gap.p)
    assert not still.lanes.gap.p[0, n:].any()
    assert not np.array_equal(still.lanes.gap.p[1, :n], one.gap.p)
    # No passing on the right changes the road.
    strict = nasch.simulate(**dict(SMALL, lanes=2, observables=["gap"],
                                   lane_change=dict(rule="keep_right", pass_on_right=False)))
    loose = nasch.simulate(**dict(SMALL, lanes=2, observables=["gap"],
                                  lane_change=dict(rule="keep_right")))
    assert strict.flux.mean != loose.flux.mean


def test_slow_vehicles_have_a_kind_axis_and_hold_everyone_on_one_lane():
    slow = nasch.simulate(**dict(SMALL, slow_fraction=0.1, slow_vmax=2))
    kinds = slow.kinds
    assert kinds is not None and slow.time_headway is not None and slow.lanes is None
    assert kinds.gap.p.shape == (2, len(kinds.gap.x)) == kinds.gap.stderr.shape
    assert np.allclose(kinds.gap.p.sum(axis=1), 1.0)
    # The kinds' shares of the flux add up to the flux; on one lane nobody passes, so both
    # kinds drive at the slow ones' speed (within L/T of each other), at most 2 - p.
    assert abs(kinds.flux.sum() - slow.flux.mean) < 1e-12
    assert abs(kinds.mean_speed[0] - kinds.mean_speed[1]) < slow.length / SMALL["steps"]
    assert kinds.mean_speed[1] <= 2.0 - 0.5 + 1e-9
    # Every distribution has a kind axis; on one lane nobody changes lanes.
    for d in (kinds.jam_distance, kinds.speed, kinds.time_headway):
        assert d.p.shape == (2, len(d.x)) and np.allclose(d.p.sum(axis=1), 1.0)
    assert not kinds.change_rate.any() and kinds.lane_share.shape == (2, 1)
    assert np.allclose(kinds.lane_share, 1.0)
    # On two lanes each kind's lane usage adds up to one, and both kinds change lanes.
    two = nasch.simulate(**dict(SMALL, observables=["gap"], lanes=2, slow_fraction=0.2,
                                slow_vmax=2)).kinds
    assert two.lane_share.shape == (2, 2) and np.allclose(two.lane_share.sum(axis=1), 1.0)
    assert (two.change_rate > 0).all() and two.change_rate_stderr.shape == (2,)
    # Slow vehicles that drive as the others change nothing, to the last bit.
    same = nasch.simulate(**dict(SMALL, observables=["gap"], slow_fraction=0.3))
    plain = nasch.simulate(**dict(SMALL, observables=["gap"]))
    assert np.array_equal(same.gap.p, plain.gap.p) and same.flux == plain.flux


OPEN = dict(boundary="open", length=200, warmup=2000, steps=20000, replicas=4, seed=5)


@pytest.mark.parametrize("observable", ["gap", "speed", "time_headway"])
def test_an_open_road_is_the_cli_run_and_its_exact_bulk(xtask, tmp_path, observable):
    # NaSch vmax = 1 on an open road in its low-density phase: the bulk density and the current
    # of the exact solution (README, "Open roads"), within 5 standard errors and the O(1/L) of
    # a road of L sites, and every number the CLI's for the config it returns.
    r = nasch.simulate(**OPEN, vmax=1, p=0.25, alpha=0.2, beta=0.8,
                       observables=("gap", "speed", "time_headway"))
    assert r.boundary == "open" and (r.alpha, r.beta) == (0.2, 0.8)
    assert r.density is None and r.vehicles is None and "open road" in repr(r)
    exact = nasch.theory("exact_open", "density_profile", vmax=1, p=0.25, alpha=0.2, beta=0.8,
                         length=r.length)
    for got, want in ((r.bulk_density, exact.density), (r.flux, exact.flux)):
        assert abs(got.mean - want) < 5 * got.stderr + 1 / r.length, (got, want)
    d = getattr(r, observable)
    rows = cli_rows(xtask, tmp_path, r.configs[observable])
    assert [int(row["x"]) for row in rows] == list(d.x)
    assert [float(row["probability"]) for row in rows] == list(d.p)
    assert [float(row["stderr"]) for row in rows] == list(d.stderr)


def test_an_open_road_of_two_lanes_reads_per_lane_and_its_bulk_can_be_moved():
    two = nasch.simulate(**OPEN, alpha=1.0, beta=0.8, lanes=2, observables=["gap"])
    assert two.lanes.flux.shape == (2,)
    # The current per lane: the road's is the lanes' mean.
    assert abs(two.lanes.flux.mean() - two.flux.mean) < 1e-12
    assert np.allclose(two.lanes.gap.p.sum(axis=1), 1.0)
    # The bulk window moves the distributions, not the current (the same runs).
    half = nasch.simulate(**OPEN, alpha=1.0, beta=0.8, observables=["gap"])
    near_exit = nasch.simulate(**OPEN, alpha=1.0, beta=0.8, observables=["gap"],
                               bulk={"first_site": 151, "sites": 50})
    assert near_exit.flux == half.flux
    assert not np.array_equal(near_exit.gap.per_replica, half.gap.per_replica)
    assert near_exit.bulk_density != half.bulk_density


def test_an_open_road_sweep_is_its_phase_diagram_point_by_point():
    # Grid point k is series k of the config: the first point is simulate's road to the bit,
    # and the current grows with alpha in the low-density phase (beta = 0.8).
    grid = dict(length=200, warmup=2000, steps=10000, replicas=4, vmax=[1], p=[0.25])
    s = nasch.sweep(boundary="open", alpha=[0.2, 0.4], beta=[0.8], **grid)
    assert list(s["alpha"]) == [0.2, 0.4] and list(s["beta"]) == [0.8, 0.8]
    r = nasch.simulate(boundary="open", vmax=1, p=0.25, alpha=0.2, beta=0.8, length=200,
                       warmup=2000, steps=10000, replicas=4, observables=["gap"])
    assert s["flux"][0] == r.flux.mean and s["flux_stderr"][0] == r.flux.stderr
    assert s["density"][0] == r.bulk_density.mean
    assert s["flux"][1] > s["flux"][0] + 5 * (s["flux_stderr"][0] + s["flux_stderr"][1])
    assert 'plot = "phase_diagram"' in s.config
    with pytest.raises(ValueError, match="density: an open road"):
        nasch.sweep(boundary="open", alpha=[0.2], beta=[0.8], density=[0.1], **grid)
    with pytest.raises(ValueError, match="beta: an open road"):
        nasch.sweep(boundary="open", alpha=[0.2], **grid)
    with pytest.raises(ValueError, match="alpha: only an open road"):
        nasch.sweep(alpha=[0.2], **grid)


OPEN_BAD = [
    (dict(boundary="open", alpha=0.5, beta=0.5, density=0.1), ValueError, "density:"),
    (dict(alpha=0.5), ValueError, "alpha: only an open road"),
    (dict(bulk={"first_site": 1, "sites": 10}), ValueError, "bulk: only an open road"),
    (dict(boundary="open", alpha=0.5), ValueError, "beta:"),
    (dict(boundary="open", alpha=1.5, beta=0.5), ValueError, "alpha:"),
    (dict(boundary="opn"), ValueError, "boundary: unknown road"),
    (dict(boundary="open", alpha=0.5, beta=0.5, bulk={"first_site": 150, "sites": 100}),
     ValueError, "bulk.sites:"),
    (dict(boundary="open", alpha=0.5, beta=0.5, bulk={"first": 1}), ValueError, "bulk: unknown"),
    (dict(boundary="open", alpha=0.5, beta=0.5, bulk=(1, 2)), TypeError, "bulk:"),
    (dict(boundary="open", alpha=0.5, beta=0.5, slow_fraction=0.1), ValueError,
     "slow_fraction:"),
    (dict(boundary="open", alpha=0.5, beta=0.5, model="asep"), ValueError, "boundary:"),
]


@pytest.mark.parametrize("kwargs, kind, words", OPEN_BAD, ids=[str(b[0]) for b in OPEN_BAD])
def test_bad_open_road_arguments_name_the_parameter(kwargs, kind, words):
    with pytest.raises(kind) as e:
        nasch.simulate(length=200, warmup=0, steps=100, replicas=2, **kwargs)
    assert words in str(e.value), str(e.value)


@pytest.mark.parametrize("kwargs, kind, words", BAD, ids=[str(b[0]) for b in BAD])
def test_bad_arguments_raise_with_the_config_wording(kwargs, kind, words):
    args = dict(SMALL, **kwargs)
    with pytest.raises(kind) as e:
        nasch.simulate(**args)
    assert words in str(e.value), str(e.value)


def test_bad_theory_and_panel_arguments():
    with pytest.raises(ValueError, match="vmax = 1"):
        nasch.theory("two_cluster", "gap", vmax=5, p=0.5, density=0.2, x_max=10)
    with pytest.raises(ValueError, match="x_max"):
        nasch.theory("comf", "gap", vmax=2, p=0.5, density=0.2)
    with pytest.raises(ValueError, match="cannot read"):
        nasch.load_panel("/nonexistent/config.toml")


def test_ctrl_c_interrupts_a_long_run_within_a_second(tmp_path):
    script = tmp_path / "long.py"
    script.write_text(
        textwrap.dedent(
            """
            import sys, time, nasch
            print("start", flush=True)
            t = time.time()
            try:
                nasch.simulate(vmax=5, p=0.5, density=0.2, length=10**6, steps=10**6,
                               replicas=2, observables=["gap"])
            except KeyboardInterrupt:
                print("interrupted %.3f" % (time.time() - t), flush=True)
                sys.exit(7)
            """
        )
    )
    # A terminal's Ctrl-C: SIGINT handled by default in the child, even where this test itself
    # was started with SIGINT ignored (a background job of a non-interactive shell).
    restore = lambda: signal.signal(signal.SIGINT, signal.SIG_DFL)  # noqa: E731
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True,
                            preexec_fn=restore)
    assert proc.stdout.readline().strip() == "start"
    time.sleep(1.5)
    sent = time.time()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=20)
    waited = time.time() - sent
    assert proc.returncode == 7, out
    assert "interrupted" in out
    assert waited < 1.0 + 0.5, f"{waited:.2f} s from SIGINT to exit"


def test_a_long_theory_solve_releases_the_gil_and_stops_on_ctrl_c(tmp_path):
    # The pair COMF at vmax = 5, p = 0.9, c = 0.05 takes over 10 s. While it runs, a Python
    # thread keeps counting (the solve does not hold the GIL); Ctrl-C raises within a second and
    # stops the solve itself: no CPU is spent after it.
    script = tmp_path / "solve.py"
    script.write_text(
        textwrap.dedent(
            """
            import sys, threading, time, nasch
            count, running = [0], [True]
            def spin():
                while running[0]:
                    count[0] += 1
                    time.sleep(0.001)
            spinner = threading.Thread(target=spin)
            spinner.start()
            print("start", flush=True)
            t = time.time()
            try:
                nasch.theory("comf2", "gap", vmax=5, p=0.9, density=0.05, x_max=10)
            except KeyboardInterrupt:
                took = time.time() - t
                running[0] = False
                spinner.join()
                cpu = time.process_time()
                time.sleep(1.0)
                print("interrupted %.3f counted %d cpu %.3f"
                      % (took, count[0], time.process_time() - cpu), flush=True)
                sys.exit(7)
            running[0] = False
            """
        )
    )
    restore = lambda: signal.signal(signal.SIGINT, signal.SIG_DFL)  # noqa: E731
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True,
                            preexec_fn=restore)
    assert proc.stdout.readline().strip() == "start"
    time.sleep(1.5)
    sent = time.time()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    waited = time.time() - sent
    assert proc.returncode == 7, out
    _, took, _, counted, _, cpu = out.split()
    # 1.5 s of counting in 1 ms sleeps is about 1 000; a held GIL would leave it near 0.
    assert int(counted) > 300, out
    # A solve left running would spend about 1 s of CPU in that second.
    assert float(cpu) < 0.3, out
    assert waited < 1.0 + 1.5, f"{waited:.2f} s from SIGINT to exit"


def test_the_literal_types_list_the_words_the_configs_accept():
    import typing

    from nasch import _nasch

    assert list(typing.get_args(nasch.Model)) == _nasch.WORDS["model"]
    assert list(typing.get_args(nasch.Source)) == _nasch.WORDS["source"]
    assert list(typing.get_args(nasch.Initial)) == _nasch.WORDS["initial"]
    assert list(typing.get_args(nasch.Observable)) == _nasch.WORDS["observable"]
    assert list(typing.get_args(nasch.Boundary)) == _nasch.WORDS["boundary"]


def test_results_read_like_numpy_and_scipy_ones():
    import inspect

    r = nasch.simulate(**SMALL, observables=["gap", "speed"])
    assert r.gap.pmf is r.gap.p, "p stays the older name of pmf"
    for shown in (r, r.gap, r.flux, nasch.theory("two_cluster", vmax=1, p=0.5, density=0.2, x_max=5)):
        text = repr(shown)
        assert len(text) < 200 and "\n" not in text, text
    assert "flux" in repr(r) and "gap, speed" in repr(r)
    # Keyword-only arguments with their real defaults in the signature.
    sig = inspect.signature(nasch.simulate)
    assert all(p.kind is p.KEYWORD_ONLY for p in sig.parameters.values())
    assert sig.parameters["length"].default == 10_000 and sig.parameters["seed"].default == 1997
    with pytest.raises(TypeError):
        nasch.simulate(5, 0.5)
    assert nasch.theory("two_cluster", "gap", vmax=1, p=0.5, density=0.2, x_max=3).pmf.shape == (4,)


def test_typed_panels_keep_their_keys(tmp_path):
    root = pathlib.Path(__file__).resolve().parents[3]
    p = nasch.load_panel(root / "configs" / "fig4.toml")
    assert p.id == p["id"] == "fig4" and p.series == p["series"]
    assert "fig4" in repr(p) and len(repr(p)) < 200


def test_to_pandas_where_pandas_is_installed():
    pd = pytest.importorskip("pandas")
    r = nasch.simulate(**SMALL, observables=["gap", "speed"])
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == ["observable", "x", "pmf", "stderr"]
    assert len(df) == len(r.gap.x) + len(r.speed.x)
    assert np.array_equal(df[df.observable == "gap"].pmf.to_numpy(), r.gap.pmf)
    s = nasch.sweep(vmax=[1], p=[0.25], density=[0.1, 0.3], length=200, warmup=200, steps=500,
                    replicas=2)
    assert list(s.to_pandas()["density"]) == [0.1, 0.3]
