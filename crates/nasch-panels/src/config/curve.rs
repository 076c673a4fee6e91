//! What a series is: a Monte Carlo run of a fully specified model, or a theory curve whose
//! domain was checked when it was built. [`TheoryCurve::evaluate`] computes a theory curve
//! (`runner::Solves` shares the solves behind it among the panels and claims of a run).

use super::models::{ModelKind, ModelSpec};
use super::names::{InitialName, KindName, ObservableName};
use super::sources::{Context, Request, TheoryName};
use super::{LaneSpec, ModelColumns, SlowSpec, ZoneChange, ZoneSpec};
use crate::Error;
use nasch_theory::Theory;
use serde::Serialize;

/// A Monte Carlo series: one ring of `length` sites with `vehicles` vehicles per replica.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct McRun {
    /// The model with its parameters.
    pub model: ModelSpec,
    /// Sites of the ring (of the road).
    pub length: u64,
    /// Vehicles on the ring (0 on an open road).
    pub vehicles: u64,
    /// Steps discarded before measuring (`run.warmup` unless the series overrides it).
    pub warmup: u64,
    /// Steps measured (`run.steps` unless the series overrides it).
    pub steps: u64,
    /// Time-headway detectors on the ring (`figure.observable = "time_headway"` only).
    pub detectors: Option<u64>,
    /// The configuration each replica starts from (left out of the JSON when random, so a
    /// panel that does not name it keeps its fingerprint).
    #[serde(skip_serializing_if = "InitialName::is_random")]
    pub initial: InitialName,
    /// An open road's entry, exit and bulk window (`None`: a ring, and left out of the JSON).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open: Option<OpenRoad>,
    /// The index in [`super::Panel::windows`] of the `[[window]]` whose histograms the series
    /// shows (`None`: the whole ring; left out of the JSON then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window: Option<usize>,
    /// Whether the ring runs without the panel's zones (left out of the JSON when not).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub homogeneous: bool,
    /// What the run changes of the panel's first zone (left out of the JSON when nothing).
    #[serde(skip_serializing_if = "ZoneChange::is_none")]
    pub zone: ZoneChange,
    /// The road's lanes and lane changes (left out of the JSON for one lane).
    #[serde(skip_serializing_if = "LaneSpec::is_one")]
    pub lanes: LaneSpec,
    /// The lane whose histograms and scalars the series shows, 0-based (`None`: the whole
    /// road; left out of the JSON then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lane: Option<u32>,
    /// The road's slow vehicles (`None`: one kind; left out of the JSON then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slow: Option<SlowSpec>,
    /// The kind of vehicle the series shows (`series.vehicles`; `None`: all, and left out of
    /// the JSON then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind_shown: Option<KindName>,
}

/// The ends of an open road and the window its bulk observables are measured in.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OpenRoad {
    pub alpha: f64,
    pub beta: f64,
    pub first_site: u64,
    pub sites: u64,
}

impl McRun {
    /// The zones the run drives on: none for a homogeneous run, else `zones` (the panel's)
    /// with the run's change to the first.
    pub fn zones(&self, zones: &[ZoneSpec]) -> Vec<ZoneSpec> {
        if self.homogeneous {
            return Vec::new();
        }
        let mut out = zones.to_vec();
        if let Some(z) = out.first_mut() {
            let c = self.zone;
            z.p = c.p.or(z.p);
            z.sites = c.sites.unwrap_or(z.sites);
            z.vmax = c.vmax.or(z.vmax);
        }
        out
    }

    /// The exact bulk density of an open road, where it is known (NaSch, `vmax = 1`).
    pub fn exact_open_density(&self) -> Option<f64> {
        let m = self.model;
        let (o, (ModelKind::Nasch, 1, Some(p))) = (self.open?, (m.kind(), m.vmax(), m.p())) else {
            return None;
        };
        nasch_theory::open_road::bulk(o.alpha, o.beta, p)
            .ok()
            .map(|b| b.density)
    }

    /// The engine's boundary.
    pub fn boundary(&self) -> nasch_core::Boundary {
        match self.open {
            None => nasch_core::Boundary::Ring,
            Some(o) => nasch_core::Boundary::Open(nasch_core::open::OpenBoundary {
                alpha: o.alpha,
                beta: o.beta,
                first_site: o.first_site,
                sites: o.sites,
            }),
        }
    }

    /// The realised density `N/L` (`N/(K L)` on `K` lanes); on an open road the exact bulk density where it is known
    /// (NaSch `vmax = 1`), else 0 (unknown; the measured one is the run's window density).
    pub fn density(&self) -> f64 {
        if self.open.is_some() {
            return self.exact_open_density().unwrap_or(0.0);
        }
        // Per lane: N / (K L).
        self.vehicles as f64 / (self.length * self.lanes.count as u64) as f64
    }
}

/// A theory curve at one density, checked to be defined there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TheoryCurve {
    /// Which theory.
    pub theory: TheoryName,
    /// The density it is evaluated at.
    pub density: f64,
    /// The model the curve stands for in its panel (the CSV's `model`, `vmax`, `p`): for the
    /// 2-cluster results NaSch with `vmax = 1`; for the mean-field curve the panel's model.
    pub model: ModelKind,
    /// Largest speed.
    pub vmax: u32,
    /// Braking probability (`None`: the theory needs none).
    pub p: Option<f64>,
    /// Ring length and vehicles of an `exact_ring` curve (`None`: an infinite ring).
    pub length: Option<u64>,
    /// An exact ring's vehicles.
    pub vehicles: Option<u64>,
    /// Cluster size of an `n_cluster` curve.
    pub n: Option<u32>,
    /// Entry and exit of an `exact_open` curve's road.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open: Option<(f64, f64)>,
    #[serde(skip)]
    computed: Theory,
}

/// What a legend calls `theory` with cluster size `n` ("5-cluster"; "COMF" without `n`).
pub fn theory_label(theory: TheoryName, n: Option<u32>) -> String {
    match n {
        Some(n) => format!("{n}-cluster"),
        None => theory.label().to_string(),
    }
}

impl TheoryCurve {
    /// The curve of `theory` for a model at density `c` (for `exact_ring`: on a ring of
    /// `length` sites with `round(c·L)` vehicles), or why it is not defined there
    /// ([`Error::Run`], a sentence for the user naming the config keys). `n` is the cluster size
    /// of an `n_cluster` curve.
    pub fn new(
        theory: TheoryName,
        observable: ObservableName,
        ModelColumns {
            kind: model,
            vmax,
            p,
        }: ModelColumns,
        c: f64,
        length: u64,
        n: Option<u32>,
    ) -> Result<TheoryCurve, Error> {
        let vehicles = (c * length as f64).round() as u64;
        let request = Request {
            model,
            p,
            n,
            length,
            vehicles,
        };
        let computed = (theory.info().build)(&request)?;
        let ring = matches!(computed, Theory::ExactRing { .. });
        if ring && (vehicles == 0 || vehicles > length) {
            return Err(Error::Run(format!(
                "c = {c} puts N = round(c·L) = {vehicles} vehicles on a ring of L = {length} \
                 sites; exact_ring needs 1 <= N <= L"
            )));
        }
        let curve = TheoryCurve {
            theory,
            density: if ring {
                vehicles as f64 / length as f64
            } else {
                c
            },
            model,
            vmax,
            p,
            length: ring.then_some(length),
            vehicles: ring.then_some(vehicles),
            n: n.filter(|_| theory == TheoryName::NCluster),
            open: None,
            computed,
        };
        let Some(theory_observable) = observable.theory() else {
            return Err(Error::Run(format!(
                "no theory draws a {}: its series are Monte Carlo (remove the source)",
                observable.title().to_lowercase()
            )));
        };
        nasch_theory::check(curve.computed, theory_observable, vmax, curve.density).map_err(
            |e| {
                let context = Context {
                    observable,
                    vmax,
                    n,
                };
                Error::Run((theory.info().message)(&e, &context).unwrap_or_else(|| e.to_string()))
            },
        )?;
        Ok(curve)
    }

    /// The exact open road's curve (`exact_open`): NaSch `vmax = 1` with braking `p`, entry
    /// `alpha` and exit `beta`; its density is the bulk density.
    pub fn open(
        observable: ObservableName,
        ModelColumns {
            kind: model,
            vmax,
            p,
        }: ModelColumns,
        alpha: f64,
        beta: f64,
    ) -> Result<TheoryCurve, Error> {
        let (ModelKind::Nasch, 1, Some(p)) = (model, vmax, p) else {
            return Err(Error::Run(
                "exact_open is NaSch with vmax = 1 (no exact solution is known for \
                        vmax > 1 or the slow-to-start model): compare with the Monte Carlo"
                    .into(),
            ));
        };
        let computed = Theory::ExactOpen {
            p,
            alpha,
            beta,
            zones: Default::default(),
        };
        let refused = |e: nasch_theory::DomainError| Error::Run(e.to_string());
        let bulk = nasch_theory::open_road::bulk(alpha, beta, p).map_err(refused)?;
        if let Some(o) = observable.theory() {
            nasch_theory::check(computed, o, vmax, bulk.density).map_err(refused)?;
        }
        Ok(TheoryCurve {
            theory: TheoryName::ExactOpen,
            density: bulk.density,
            model,
            vmax,
            p: Some(p),
            length: None,
            vehicles: None,
            n: None,
            open: Some((alpha, beta)),
            computed,
        })
    }

    /// The curve for comparison with a Monte Carlo run at its realised density (an open
    /// road's `exact_open` at its entry and exit), on its road with the panel's `zones` (none
    /// for a homogeneous run).
    pub fn for_run(
        theory: TheoryName,
        observable: ObservableName,
        run: &McRun,
        zones: &[ZoneSpec],
    ) -> Result<TheoryCurve, Error> {
        let model = ModelColumns::of(run.model);
        let curve = match (theory, run.open) {
            (TheoryName::ExactOpen, Some(o)) => {
                TheoryCurve::open(observable, model, o.alpha, o.beta)?
            }
            _ => TheoryCurve::new(theory, observable, model, run.density(), run.length, None)?,
        };
        let zones = run.zones(zones);
        match zones.is_empty() {
            true => Ok(curve),
            false => curve.with_zones(observable, &zones, run.length),
        }
    }

    /// This exact curve (`exact_ring`, `exact_open`) on a road of `length` sites with `zones`
    /// (NaSch `vmax = 1` with a braking probability per site, at most 14 sites on a ring and 12
    /// on an open road); the other theories are of a road alike everywhere.
    pub fn with_zones(
        self,
        observable: ObservableName,
        zones: &[ZoneSpec],
        length: u64,
    ) -> Result<TheoryCurve, Error> {
        let stretches: Vec<(u64, u64, f64)> = zones
            .iter()
            .filter_map(|z| Some((z.first_site, z.sites, z.p?)))
            .collect();
        let refused = |e: nasch_theory::DomainError| Error::Run(e.to_string());
        let z = nasch_theory::zoned_ring::ZonedP::new(length, &stretches).map_err(refused)?;
        let computed = match self.computed {
            Theory::ExactRing {
                length,
                vehicles,
                p,
                ..
            } => Theory::ExactRing {
                length,
                vehicles,
                p,
                zones: z,
            },
            Theory::ExactOpen { p, alpha, beta, .. } => Theory::ExactOpen {
                p,
                alpha,
                beta,
                zones: z,
            },
            _ => {
                return Err(Error::Run(format!(
                    "{} is a theory of a road alike everywhere; with zones only the exact small \
                     roads are known (exact_ring, exact_open)",
                    self.theory.as_str()
                )))
            }
        };
        if let Some(o) = observable.theory() {
            nasch_theory::check(computed, o, self.vmax, self.density).map_err(refused)?;
        }
        Ok(TheoryCurve { computed, ..self })
    }

    /// The `vmax = 1` curve at a run's density and `p`, which `differs_more_at_lower_density`
    /// measures the run's distance to.
    pub fn at_vmax_1(
        theory: TheoryName,
        observable: ObservableName,
        run: &McRun,
    ) -> Result<TheoryCurve, Error> {
        let model = ModelColumns {
            kind: ModelKind::Nasch,
            vmax: 1,
            p: run.model.p(),
        };
        TheoryCurve::new(theory, observable, model, run.density(), run.length, None)
    }

    /// Whether the curve is of an infinite road, which a road of `L` sites differs from by
    /// `O(1/L)`: the infinite-ring theories and the bulk of `exact_open`, but not an exact
    /// small road with zones.
    pub fn infinite_road(&self) -> bool {
        self.theory.infinite_ring()
            && !matches!(self.computed, Theory::ExactOpen { zones, .. } if !zones.is_empty())
    }

    /// The theory computed, with its parameters.
    pub fn computed(&self) -> Theory {
        self.computed
    }

    /// What a legend calls the curve ("5-cluster" for an n-cluster curve of n = 5).
    pub fn label(&self) -> String {
        theory_label(self.theory, self.n)
    }

    /// `P(x)` for `x = 0..=x_max`, with the flux and jammed fraction where the theory has them.
    pub fn evaluate(
        &self,
        observable: ObservableName,
        x_max: u64,
    ) -> Result<nasch_theory::Curve, nasch_theory::DomainError> {
        let Some(theory_observable) = observable.theory() else {
            return Err(nasch_theory::DomainError::Outside {
                parameter: "observable",
                value: f64::NAN,
                allowed: "no theory draws a space-time diagram",
            });
        };
        nasch_theory::evaluate(
            self.computed,
            theory_observable,
            self.vmax,
            self.density,
            x_max,
        )
    }
}
