//! What a series is: a Monte Carlo run of a fully specified model, or a theory curve whose
//! domain was checked when it was built. [`TheoryCurve::evaluate`] computes a theory curve
//! (`runner::Solves` shares the solves behind it among the panels and claims of a run).

use super::names::{InitialName, ModelKind, ObservableName, TheoryName};
use nasch_theory::Theory;
use serde::Serialize;

/// A model with every parameter it needs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ModelSpec {
    Nasch { vmax: u32, p: f64 },
    Vdr { vmax: u32, p: f64, p0: f64 },
    Asep,
}

impl ModelSpec {
    /// The engine's model.
    pub fn engine(self) -> nasch_core::Model {
        match self {
            ModelSpec::Nasch { vmax, p } => nasch_core::Model::Nasch { vmax, p },
            ModelSpec::Vdr { vmax, p, p0 } => nasch_core::Model::Vdr { vmax, p, p0 },
            ModelSpec::Asep => nasch_core::Model::Asep,
        }
    }

    pub fn kind(self) -> ModelKind {
        match self {
            ModelSpec::Nasch { .. } => ModelKind::Nasch,
            ModelSpec::Vdr { .. } => ModelKind::Vdr,
            ModelSpec::Asep => ModelKind::Asep,
        }
    }

    /// Braking probability of a vehicle at rest; only the slow-to-start model has one.
    pub fn p0(self) -> Option<f64> {
        match self {
            ModelSpec::Vdr { p0, .. } => Some(p0),
            _ => None,
        }
    }

    /// Largest speed (1 for the ASEP).
    pub fn vmax(self) -> u32 {
        self.engine().vmax()
    }

    /// Braking probability; the ASEP has none.
    pub fn p(self) -> Option<f64> {
        match self {
            ModelSpec::Nasch { p, .. } | ModelSpec::Vdr { p, .. } => Some(p),
            ModelSpec::Asep => None,
        }
    }
}

/// A Monte Carlo series: one ring of `length` sites with `vehicles` vehicles per replica.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct McRun {
    pub model: ModelSpec,
    pub length: u64,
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
    /// The exact bulk density of an open road, where it is known (NaSch, `vmax = 1`).
    pub fn exact_open_density(&self) -> Option<f64> {
        let (o, ModelSpec::Nasch { vmax: 1, p }) = (self.open?, self.model) else {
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

    /// The realised density `N/L`; on an open road the exact bulk density where it is known
    /// (NaSch `vmax = 1`), else 0 (unknown; the measured one is the run's window density).
    pub fn density(&self) -> f64 {
        if self.open.is_some() {
            return self.exact_open_density().unwrap_or(0.0);
        }
        self.vehicles as f64 / self.length as f64
    }
}

/// A theory curve at one density, checked to be defined there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TheoryCurve {
    pub theory: TheoryName,
    pub density: f64,
    /// The model the curve stands for in its panel (the CSV's `model`, `vmax`, `p`): for the
    /// 2-cluster results NaSch with `vmax = 1`; for the mean-field curve the panel's model.
    pub model: ModelKind,
    pub vmax: u32,
    pub p: Option<f64>,
    /// Ring length and vehicles of an `exact_ring` curve (`None`: an infinite ring).
    pub length: Option<u64>,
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
    /// The curve of `theory` for a model `(model, vmax, p)` at density `c` (for `exact_ring`: on
    /// a ring of `length` sites with `round(c·L)` vehicles), or why it is not defined there (a
    /// sentence for the user, naming the config keys). `n` is the cluster size of an
    /// `n_cluster` curve.
    pub fn new(
        theory: TheoryName,
        observable: ObservableName,
        (model, vmax, p): (ModelKind, u32, Option<f64>),
        c: f64,
        length: u64,
        n: Option<u32>,
    ) -> Result<TheoryCurve, String> {
        let vehicles = (c * length as f64).round() as u64;
        let computed = computed_theory(theory, model, p, n, length, vehicles)?;
        let ring = matches!(computed, Theory::ExactRing { .. });
        if ring && (vehicles == 0 || vehicles > length) {
            return Err(format!(
                "c = {c} puts N = round(c·L) = {vehicles} vehicles on a ring of L = {length} \
                 sites; exact_ring needs 1 <= N <= L"
            ));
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
            return Err(
                "no theory draws a space-time diagram: a space-time series is Monte \
                        Carlo (remove the source)"
                    .into(),
            );
        };
        nasch_theory::check(curve.computed, theory_observable, vmax, curve.density)
            .map_err(|e| domain_message(&e, theory, observable, vmax, n))?;
        Ok(curve)
    }

    /// The exact open road's curve (`exact_open`): NaSch `vmax = 1` with braking `p`, entry
    /// `alpha` and exit `beta`; its density is the bulk density.
    pub fn open(
        observable: ObservableName,
        (model, vmax, p): (ModelKind, u32, Option<f64>),
        alpha: f64,
        beta: f64,
    ) -> Result<TheoryCurve, String> {
        let (ModelKind::Nasch, 1, Some(p)) = (model, vmax, p) else {
            return Err(
                "exact_open is NaSch with vmax = 1 (no exact solution is known for \
                        vmax > 1 or the slow-to-start model): compare with the Monte Carlo"
                    .into(),
            );
        };
        let computed = Theory::ExactOpen { p, alpha, beta };
        let bulk = nasch_theory::open_road::bulk(alpha, beta, p).map_err(|e| e.to_string())?;
        if let Some(o) = observable.theory() {
            nasch_theory::check(computed, o, vmax, bulk.density).map_err(|e| e.to_string())?;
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
    /// road's `exact_open` at its entry and exit).
    pub fn for_run(
        theory: TheoryName,
        observable: ObservableName,
        run: &McRun,
    ) -> Result<TheoryCurve, String> {
        if let (TheoryName::ExactOpen, Some(o)) = (theory, run.open) {
            let m = run.model;
            return TheoryCurve::open(observable, (m.kind(), m.vmax(), m.p()), o.alpha, o.beta);
        }
        let m = run.model;
        let model = (m.kind(), m.vmax(), m.p());
        TheoryCurve::new(theory, observable, model, run.density(), run.length, None)
    }

    /// The `vmax = 1` curve at a run's density and `p`, which `differs_more_at_lower_density`
    /// measures the run's distance to.
    pub fn at_vmax_1(
        theory: TheoryName,
        observable: ObservableName,
        run: &McRun,
    ) -> Result<TheoryCurve, String> {
        let model = (ModelKind::Nasch, 1, run.model.p());
        TheoryCurve::new(theory, observable, model, run.density(), run.length, None)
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
            return Err(nasch_theory::DomainError {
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

/// The `nasch_theory` result `theory` names for a model `(model, p)`, or why the model has
/// none (`n`: the cluster size of an n-cluster curve; `length`, `vehicles`: an exact ring's).
fn computed_theory(
    theory: TheoryName,
    model: ModelKind,
    p: Option<f64>,
    n: Option<u32>,
    length: u64,
    vehicles: u64,
) -> Result<Theory, String> {
    Ok(match (theory, model, p) {
        (TheoryName::MeanField, _, _) => Theory::MeanField,
        (_, ModelKind::Vdr, _) => {
            return Err(format!(
                "no {} for the slow-to-start model (kind = \"vdr\"): nasch-theory has only \
                 Eq. (2), source = \"mean_field\", for it; its jammed branch's flux is checked \
                 by the claim flux_on_jam_branch",
                theory.label()
            ))
        }
        (TheoryName::TwoCluster, ModelKind::Nasch, Some(p)) => Theory::TwoCluster { p },
        (TheoryName::ExactRing, ModelKind::Nasch, Some(p)) => Theory::ExactRing {
            length,
            vehicles,
            p,
        },
        (TheoryName::TwoCluster, _, _) => {
            return Err(
                "the 2-cluster results are for the NaSch model (kind = \"nasch\") \
                        with vmax = 1"
                    .into(),
            )
        }
        (TheoryName::Comf, ModelKind::Nasch, Some(p)) => Theory::Comf { p },
        (TheoryName::Comf, _, _) => {
            return Err("COMF is for the NaSch model (kind = \"nasch\")".into())
        }
        (TheoryName::Comf2, ModelKind::Nasch, Some(p)) => Theory::Comf2 { p },
        (TheoryName::Comf2, _, _) => {
            return Err("the pair COMF is for the NaSch model (kind = \"nasch\")".into())
        }
        (TheoryName::NCluster, ModelKind::Nasch, Some(p)) => match n {
            Some(n) => Theory::NCluster { p, n },
            None => {
                return Err("source = \"n_cluster\" needs n, the cluster size \
                            (n <= 6 for vmax = 2, n <= 3 for vmax = 3)"
                    .into())
            }
        },
        (TheoryName::NCluster, _, _) => {
            return Err(
                "the n-cluster approximation is for the NaSch model (kind = \"nasch\")".into(),
            )
        }
        (TheoryName::ExactRing, _, _) => {
            return Err("the exact finite-ring results are for the NaSch model \
                        (kind = \"nasch\") with vmax = 1"
                .into())
        }
        (TheoryName::ExactOpen, _, _) => {
            return Err(
                "exact_open is the open road's: set boundary = \"open\" with alpha \
                        and beta (NaSch, vmax = 1)"
                    .into(),
            )
        }
    })
}

/// A theory's domain error for a series, in the config's words (which key, what is allowed).
fn domain_message(
    e: &nasch_theory::DomainError,
    theory: TheoryName,
    observable: ObservableName,
    vmax: u32,
    n: Option<u32>,
) -> String {
    match (theory, e.parameter) {
        (TheoryName::TwoCluster, "vmax") if observable == ObservableName::TimeHeadway => {
            format!(
                "the time-headway theory (source = \"two_cluster\") is for vmax = 1, \
                 but this series has vmax = {vmax}"
            )
        }
        (TheoryName::TwoCluster, "vmax") => format!(
            "source = \"two_cluster\" needs vmax = 1, but this series has vmax = {vmax}: \
             the 2-cluster results (Eqs. 12, 49-50) hold for vmax = 1 only"
        ),
        (TheoryName::ExactRing, "vmax") => format!(
            "source = \"exact_ring\" needs vmax = 1, but this series has vmax = {vmax}: \
             the finite-ring stationary state is known exactly for vmax = 1 only"
        ),
        (TheoryName::NCluster, "observable") => "source = \"n_cluster\" gives gap, \
             jam-distance and speed distributions; it needs figure.observable = \"gap\", \
             \"jam_distance\" or \"speed\""
            .to_string(),
        (TheoryName::NCluster, "n" | "vmax") => format!(
            "n = {} for vmax = {vmax} is out of reach: {}",
            n.unwrap_or(0),
            e.allowed
        ),
        (TheoryName::Comf, "observable") => "source = \"comf\": COMF gives gap and speed \
             distributions only; it needs figure.observable = \"gap\" or \"speed\""
            .to_string(),
        (TheoryName::Comf2, "observable") => "source = \"comf2\" gives gap, \
             jam-distance and speed distributions; it needs figure.observable = \"gap\", \
             \"jam_distance\" or \"speed\""
            .to_string(),
        (TheoryName::MeanField, "observable") => "source = \"mean_field\" is a gap \
             distribution (Eq. 2); it needs figure.observable = \"gap\""
            .to_string(),
        _ => e.to_string(),
    }
}
