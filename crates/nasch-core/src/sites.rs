//! A road observed site by site: windows with histograms of their own, time headways at named
//! detector sites, and on a ring the density and mean speed at every site ([`Observe`]; an
//! open road records its profile anyway). A road with zones is not alike everywhere, so what
//! happens upstream of a zone, inside it and downstream is measured at fixed sites of the road.
//! A ring stores gaps, not positions; its vehicles are placed from vehicle 0's site
//! ([`Ring::origin`]), which every step path keeps. An open road has its positions.

use crate::{Histogram, Ring};

/// Most windows one ring may have.
pub const MAX_WINDOWS: usize = 64;

/// Most named detector sites one ring may have.
pub const MAX_DETECTOR_SITES: usize = 4096;

/// Longest ring with a site profile (two counters per site).
pub const MAX_PROFILE_LENGTH: u64 = 1 << 26;

/// What of a ring is observed site by site ([`crate::RunParams::observe`]); the default
/// observes nothing and costs nothing.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Observe {
    /// Windows, each with its own gap, jam-distance and speed histograms and sums (rings and
    /// open roads).
    pub windows: Vec<Window>,
    /// Detector sites (`1..=L`): at each, the time headways of the vehicles leaving the site
    /// (moving from it, or from behind it, to beyond it), every measured step.
    pub detectors: Vec<u64>,
    /// The occupation and the sum of the speeds at every site, at every sample (rings; an open
    /// road records them anyway, in [`crate::open::OpenMeasure`]).
    pub profile: bool,
}

impl Observe {
    /// Whether anything is observed.
    pub fn is_empty(&self) -> bool {
        self.windows.is_empty() && self.detectors.is_empty() && !self.profile
    }
}

/// Sites `first_site ..= first_site + sites − 1` of a ring (numbered `1..=L`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// First site, `1..=L`.
    pub first_site: u64,
    /// Sites in the window, at least 1.
    pub sites: u64,
}

impl Window {
    /// Whether the 0-based site `x` lies in the window.
    fn holds(&self, x: u64) -> bool {
        x + 1 >= self.first_site && x < self.first_site - 1 + self.sites
    }
}

/// What one window measured: the vehicles standing in it at each sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WindowMeasure {
    /// Gaps ahead of its vehicles.
    pub gap: Histogram,
    /// Distances from its speed-0 vehicles to the next speed-0 vehicle ahead (wherever that
    /// one stands).
    pub jam: Histogram,
    /// Speeds of its vehicles (of their last move).
    pub speed: Histogram,
    /// Σ over samples of its vehicles.
    pub vehicles: u128,
    /// Σ over samples of its vehicles' speeds.
    pub displacement: u128,
    /// Σ over samples of its speed-0 vehicles.
    pub jammed: u128,
}

impl WindowMeasure {
    /// Mean number of vehicles per site of a window of `sites` sites, over `samples` samples.
    pub fn density(&self, sites: u64, samples: u64) -> f64 {
        self.vehicles as f64 / (sites as f64 * samples as f64)
    }

    /// Mean speed of its vehicles (0 if it never held one).
    pub fn mean_speed(&self) -> f64 {
        self.displacement as f64 / (self.vehicles as f64).max(1.0)
    }

    /// Σ v per site and sample: the flux through the window.
    pub fn flux(&self, sites: u64, samples: u64) -> f64 {
        self.displacement as f64 / (sites as f64 * samples as f64)
    }
}

/// What a ring's [`Observe`] measured, in exact integers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SiteMeasure {
    /// One per [`Observe::windows`], in order.
    pub windows: Vec<WindowMeasure>,
    /// Time headways at each of [`Observe::detectors`], in order.
    pub detectors: Vec<Histogram>,
    /// Per site `1..=L`, the samples at which it was occupied (empty without a profile).
    pub occupied: Vec<u64>,
    /// Per site `1..=L`, Σ over samples of the speed of the vehicle standing there.
    pub speed_sum: Vec<u64>,
}

/// Fills a [`SiteMeasure`] from a ring, sample by sample and step by step.
#[derive(Clone, Debug)]
pub(crate) struct SiteObserver {
    observe: Observe,
    /// `(bond, detector)` in the order of the bonds: site `s` (1-based) is left across bond
    /// `s − 1`, which joins the 0-based sites `s − 1` and `s`.
    bonds: Vec<(u64, usize)>,
    /// Step of the last crossing at each detector (`u64::MAX`: none yet).
    last: Vec<u64>,
    /// Site of every vehicle before the step (detectors only).
    before: Vec<u64>,
    /// Site of every vehicle, then of the speed-0 ones, at a sample.
    sites: Vec<u64>,
    stopped: Vec<u64>,
    pub measure: SiteMeasure,
}

impl SiteObserver {
    pub fn new(observe: &Observe, length: u64) -> SiteObserver {
        let per_site = if observe.profile { length as usize } else { 0 };
        SiteObserver {
            observe: observe.clone(),
            bonds: {
                let mut b: Vec<(u64, usize)> =
                    observe.detectors.iter().map(|&s| s - 1).zip(0..).collect();
                b.sort_unstable();
                b
            },
            last: vec![u64::MAX; observe.detectors.len()],
            before: Vec::new(),
            sites: Vec::new(),
            stopped: Vec::new(),
            measure: SiteMeasure {
                windows: vec![WindowMeasure::default(); observe.windows.len()],
                detectors: vec![Histogram::new(); observe.detectors.len()],
                occupied: vec![0; per_site],
                speed_sum: vec![0; per_site],
            },
        }
    }

    /// The site (`0..L`) of every vehicle of `ring`, in its order, into `out`.
    fn place(ring: &Ring, out: &mut Vec<u64>) {
        out.clear();
        let mut x = ring.origin;
        for &g in &ring.gaps {
            out.push(x);
            x += g as u64 + 1;
            if x >= ring.length {
                x -= ring.length;
            }
        }
    }

    pub fn before_step(&mut self, ring: &Ring) {
        if !self.bonds.is_empty() {
            Self::place(ring, &mut self.before);
        }
    }

    /// After measured step `t`: every vehicle that crossed a detector's bond in the step.
    pub fn after_step(&mut self, ring: &Ring, t: u64) {
        if self.bonds.is_empty() {
            return;
        }
        let length = ring.length;
        let (before, mut after) = (
            std::mem::take(&mut self.before),
            std::mem::take(&mut self.sites),
        );
        Self::place(ring, &mut after);
        for (&a, &b) in before.iter().zip(&after) {
            // Sites moved (no vehicle moves a whole ring in one step).
            let d = if b >= a { b - a } else { b + length - a };
            if d > 0 {
                self.cross(a, d, length, t);
            }
        }
        (self.before, self.sites) = (before, after);
    }

    /// Measured step `t` of an open road moved a vehicle from site `a` to site `b > a`
    /// (1-based, `L + 1` for one that left).
    pub fn crossed_open(&mut self, a: u64, b: u64, t: u64) {
        self.cross(a - 1, b - a, u64::MAX, t);
    }

    /// A vehicle moved `d > 0` sites from the 0-based site `a` on a road of `length` sites
    /// (around it if it is a ring): the detectors whose bonds it crossed.
    fn cross(&mut self, a: u64, d: u64, length: u64, t: u64) {
        // The bonds a .. a + d, in at most two runs of the sorted list.
        let end = a + d;
        let runs = [(a, end.min(length)), (0, end.saturating_sub(length))];
        for (lo, hi) in runs.into_iter().filter(|(lo, hi)| lo < hi) {
            let from = self.bonds.partition_point(|&(b, _)| b < lo);
            for &(b, i) in &self.bonds[from..] {
                if b >= hi {
                    break;
                }
                let prev = std::mem::replace(&mut self.last[i], t);
                if prev != u64::MAX {
                    self.measure.detectors[i].add(t - prev);
                }
            }
        }
    }

    /// One sample of an open road (`x`, `v` its sites and speeds, front first): the windows'
    /// histograms and sums, as the bulk window's (no gap for the front vehicle, no jam distance
    /// for a stopped vehicle with none stopped ahead).
    pub fn sample_open(&mut self, x: &[u32], v: &[u8]) {
        if self.observe.windows.is_empty() {
            return;
        }
        let mut stopped_ahead: Option<u32> = None;
        for i in 0..x.len() {
            let gap = (i > 0).then(|| (x[i - 1] - x[i] - 1) as u64);
            let jam = (v[i] == 0).then(|| {
                let d = stopped_ahead.map(|a| (a - x[i] - 1) as u64);
                stopped_ahead = Some(x[i]);
                d
            });
            self.add(x[i] as u64 - 1, gap, v[i], jam);
        }
    }

    /// Vehicle at 0-based site `x` with its gap, speed and (if stopped) distance to the next
    /// stopped vehicle ahead, into every window holding `x`.
    fn add(&mut self, x: u64, gap: Option<u64>, v: u8, jam: Option<Option<u64>>) {
        for (w, m) in self.observe.windows.iter().zip(&mut self.measure.windows) {
            if !w.holds(x) {
                continue;
            }
            if let Some(g) = gap {
                m.gap.add(g);
            }
            m.speed.add(v as u64);
            m.vehicles += 1;
            m.displacement += v as u128;
            if let Some(d) = jam {
                m.jammed += 1;
                if let Some(d) = d {
                    m.jam.add(d);
                }
            }
        }
    }

    /// One sample of `ring`: the windows' histograms and sums, the profile.
    pub fn sample(&mut self, ring: &Ring) {
        if self.observe.windows.is_empty() && !self.observe.profile {
            return;
        }
        let length = ring.length;
        Self::place(ring, &mut self.sites);
        let (gaps, speeds) = (&ring.gaps, &ring.speeds);
        if self.observe.profile {
            for (&x, &v) in self.sites.iter().zip(speeds) {
                self.measure.occupied[x as usize] += 1;
                self.measure.speed_sum[x as usize] += v as u64;
            }
        }
        if self.observe.windows.is_empty() {
            return;
        }
        // Distance to the next speed-0 vehicle ahead, for each speed-0 vehicle in ring order
        // (around the ring for the last; L − 1 for a lone one), as the ring's own histogram.
        self.stopped.clear();
        self.stopped.extend(
            self.sites
                .iter()
                .zip(speeds)
                .filter(|(_, &v)| v == 0)
                .map(|(&x, _)| x),
        );
        let (sites, stopped) = (
            std::mem::take(&mut self.sites),
            std::mem::take(&mut self.stopped),
        );
        let stopped_distance = |j: usize| {
            let (a, b) = (stopped[j], stopped[(j + 1) % stopped.len()]);
            (if b > a { b - a } else { b + length - a }) - 1
        };
        let mut j = 0;
        for (k, &x) in sites.iter().enumerate() {
            let jam = (speeds[k] == 0).then(|| {
                j += 1;
                Some(stopped_distance(j - 1))
            });
            self.add(x, Some(gaps[k] as u64), speeds[k], jam);
        }
        (self.sites, self.stopped) = (sites, stopped);
    }
}
