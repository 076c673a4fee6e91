//! The sources a series can name: the Monte Carlo, or one of the theories, each described
//! once here with everything the configs, the claims and the sweeps need to know of it: its
//! config word and legend label, the `nasch_theory::Theory` it computes for a model (or why
//! the model has none), the config's words for its domain errors, and where it may not be
//! used. Adding a theory source is its module in `nasch-theory`, its arm of
//! `nasch_theory::Theory`, and one entry here.

use super::models::ModelKind;
use super::names::ObservableName;
use crate::Error;
use nasch_theory::{DomainError, Theory};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

config_words! {
    /// A theory a series or a claim can name.
    pub enum TheoryName {
        /// Eq. (2).
        MeanField = "mean_field",
        /// Eqs. (12) and (49)–(50), NaSch `vmax = 1`.
        TwoCluster = "two_cluster",
        /// NaSch `vmax = 1` on the series' own finite ring, exactly.
        ExactRing = "exact_ring",
        /// Car-oriented mean field, NaSch with any `vmax`; gaps and speeds.
        Comf = "comf",
        /// Pair car-oriented mean field, NaSch `vmax ≤ 10`: gaps, jam distances and speeds.
        Comf2 = "comf2",
        /// The n-cluster approximation, NaSch (the largest `n` depends on `vmax`): gaps, jam
        /// distances and speeds; the cluster size is the series' `n`.
        NCluster = "n_cluster",
        /// NaSch `vmax = 1` on an open road, exactly in the bulk: current and bulk density.
        ExactOpen = "exact_open",
    }
}

/// What a series asks of a theory: the model it stands for, its cluster size, its ring.
#[derive(Clone, Copy, Debug)]
pub struct Request {
    /// The series' model.
    pub model: ModelKind,
    /// Its braking probability (`None` where the model has none).
    pub p: Option<f64>,
    /// An n-cluster curve's cluster size.
    pub n: Option<u32>,
    /// Sites of the ring (an exact ring's).
    pub length: u64,
    /// Vehicles on it.
    pub vehicles: u64,
}

/// Where a domain error arose, for the config's words.
#[derive(Clone, Copy, Debug)]
pub struct Context {
    /// The panel's observable.
    pub observable: ObservableName,
    /// The series' vmax.
    pub vmax: u32,
    /// Its cluster size.
    pub n: Option<u32>,
}

/// One theory source.
pub struct SourceInfo {
    /// Its config word.
    pub name: TheoryName,
    /// What a legend calls it.
    pub label: &'static str,
    /// Whether its result is for an infinite system (a ring or road of `L` sites differs by
    /// `O(1/L)`).
    pub infinite: bool,
    /// The theory computed for a request, or why the request's model has none
    /// ([`Error::Run`], in the config's words).
    pub build: fn(&Request) -> Result<Theory, Error>,
    /// The config's words for one of its domain errors (`None`: the theory's own message).
    pub message: fn(&DomainError, &Context) -> Option<String>,
    /// Why a sweep's theory line may not draw it (`None`: it may).
    pub not_in_sweeps: Option<&'static str>,
    /// Why a claim may not name it (`None`: it may).
    pub not_in_claims: Option<&'static str>,
    /// Why `flux_agrees_with` may not name it (`None`: it may).
    pub no_flux: Option<&'static str>,
}

impl TheoryName {
    /// Everything known of this source.
    pub fn info(self) -> &'static SourceInfo {
        match self {
            TheoryName::MeanField => &MEAN_FIELD,
            TheoryName::TwoCluster => &TWO_CLUSTER,
            TheoryName::ExactRing => &EXACT_RING,
            TheoryName::Comf => &COMF,
            TheoryName::Comf2 => &COMF2,
            TheoryName::NCluster => &N_CLUSTER,
            TheoryName::ExactOpen => &EXACT_OPEN,
        }
    }

    /// Whether the result is for an infinite system (a ring or a road of `L` sites differs by
    /// `O(1/L)`).
    pub fn infinite_ring(self) -> bool {
        self.info().infinite
    }

    /// What a legend calls it.
    pub fn label(self) -> &'static str {
        self.info().label
    }
}

/// The braking probability of a NaSch request, or why the model is not NaSch (`other`: the
/// words for a model other than the slow-to-start one).
fn nasch_p(r: &Request, name: TheoryName, other: &str) -> Result<f64, Error> {
    match (r.model, r.p) {
        (ModelKind::Vdr, _) => Err(Error::Run(format!(
            "no {} for the slow-to-start model (kind = \"vdr\"): nasch-theory has only \
             Eq. (2), source = \"mean_field\", for it; its jammed branch's flux is checked \
             by the claim flux_on_jam_branch",
            name.label()
        ))),
        (ModelKind::Nasch, Some(p)) => Ok(p),
        _ => Err(Error::Run(other.to_string())),
    }
}

fn no_message(_: &DomainError, _: &Context) -> Option<String> {
    None
}

/// The message of a theory that gives gap, jam-distance and speed distributions.
fn three_observables(source: &str) -> String {
    format!(
        "source = \"{source}\" gives gap, jam-distance and speed distributions; it needs \
         figure.observable = \"gap\", \"jam_distance\" or \"speed\""
    )
}

const THE_FLUX_IS_EXACT: &str = "every vmax = 1 curve already has the exact flux: the \
     infinite ring's as a line, each point's own ring in the CSV column exact_ring_flux";

static MEAN_FIELD: SourceInfo = SourceInfo {
    name: TheoryName::MeanField,
    label: "mean field",
    infinite: true,
    build: |_| Ok(Theory::MeanField),
    message: |e, _| {
        (e.parameter() == "observable").then(|| {
            "source = \"mean_field\" is a gap distribution (Eq. 2); it needs \
             figure.observable = \"gap\""
                .to_string()
        })
    },
    not_in_sweeps: Some("the mean-field result (Eq. 2) has no flux to draw"),
    not_in_claims: None,
    no_flux: Some(
        "the mean-field result (Eq. 2) is a gap distribution with no flux; name \
         \"exact_ring\", \"two_cluster\" or \"comf\"",
    ),
};

static TWO_CLUSTER: SourceInfo = SourceInfo {
    name: TheoryName::TwoCluster,
    label: "2-cluster",
    infinite: true,
    build: |r| {
        let other =
            "the 2-cluster results are for the NaSch model (kind = \"nasch\") with vmax = 1";
        let p = nasch_p(r, TheoryName::TwoCluster, other)?;
        Ok(Theory::TwoCluster { p })
    },
    message: |e, c| match e.parameter() {
        "vmax" if c.observable == ObservableName::TimeHeadway => Some(format!(
            "the time-headway theory (source = \"two_cluster\") is for vmax = 1, but this \
             series has vmax = {}",
            c.vmax
        )),
        "vmax" => Some(format!(
            "source = \"two_cluster\" needs vmax = 1, but this series has vmax = {}: the \
             2-cluster results (Eqs. 12, 49-50) hold for vmax = 1 only",
            c.vmax
        )),
        _ => None,
    },
    not_in_sweeps: Some(THE_FLUX_IS_EXACT),
    not_in_claims: None,
    no_flux: None,
};

static EXACT_RING: SourceInfo = SourceInfo {
    name: TheoryName::ExactRing,
    label: "exact ring",
    infinite: false,
    build: |r| {
        let other = "the exact finite-ring results are for the NaSch model (kind = \"nasch\") \
                     with vmax = 1";
        let p = nasch_p(r, TheoryName::ExactRing, other)?;
        Ok(Theory::ExactRing {
            length: r.length,
            vehicles: r.vehicles,
            p,
            zones: Default::default(),
        })
    },
    message: |e, c| {
        (e.parameter() == "vmax").then(|| {
            format!(
                "source = \"exact_ring\" needs vmax = 1, but this series has vmax = {}: the \
                 finite-ring stationary state is known exactly for vmax = 1 only",
                c.vmax
            )
        })
    },
    not_in_sweeps: Some(THE_FLUX_IS_EXACT),
    not_in_claims: None,
    no_flux: None,
};

static COMF: SourceInfo = SourceInfo {
    name: TheoryName::Comf,
    label: "COMF",
    infinite: true,
    build: |r| {
        let p = nasch_p(
            r,
            TheoryName::Comf,
            "COMF is for the NaSch model (kind = \"nasch\")",
        )?;
        Ok(Theory::Comf { p })
    },
    message: |e, _| {
        (e.parameter() == "observable").then(|| {
            "source = \"comf\": COMF gives gap and speed distributions only; it needs \
             figure.observable = \"gap\" or \"speed\""
                .to_string()
        })
    },
    not_in_sweeps: None,
    not_in_claims: None,
    no_flux: None,
};

static COMF2: SourceInfo = SourceInfo {
    name: TheoryName::Comf2,
    label: "pair COMF",
    infinite: true,
    build: |r| {
        let other = "the pair COMF is for the NaSch model (kind = \"nasch\")";
        let p = nasch_p(r, TheoryName::Comf2, other)?;
        Ok(Theory::Comf2 { p })
    },
    message: |e, _| (e.parameter() == "observable").then(|| three_observables("comf2")),
    not_in_sweeps: None,
    not_in_claims: None,
    no_flux: None,
};

static N_CLUSTER: SourceInfo = SourceInfo {
    name: TheoryName::NCluster,
    label: "n-cluster",
    infinite: true,
    build: |r| {
        let other = "the n-cluster approximation is for the NaSch model (kind = \"nasch\")";
        let p = nasch_p(r, TheoryName::NCluster, other)?;
        match r.n {
            Some(n) => Ok(Theory::NCluster { p, n }),
            None => Err(Error::Run(
                "source = \"n_cluster\" needs n, the cluster size \
                 (n <= 6 for vmax = 2, n <= 3 for vmax = 3)"
                    .into(),
            )),
        }
    },
    message: |e, c| match e.parameter() {
        "observable" => Some(three_observables("n_cluster")),
        "n" | "vmax" => Some(format!(
            "n = {} for vmax = {} is out of reach: {}",
            c.n.unwrap_or(0),
            c.vmax,
            e.allowed()
        )),
        _ => None,
    },
    not_in_sweeps: None,
    not_in_claims: Some(
        "a claim cannot name \"n_cluster\" (it needs a cluster size n); draw the curve as a \
         [[series]] with source = \"n_cluster\" and n, and make claims about that series",
    ),
    no_flux: None,
};

static EXACT_OPEN: SourceInfo = SourceInfo {
    name: TheoryName::ExactOpen,
    label: "exact open road",
    infinite: true,
    // A ring series: the open road's curve is made from its entry and exit instead
    // (`TheoryCurve::open`).
    build: |r| {
        let other = "exact_open is the open road's: set boundary = \"open\" with alpha and beta \
                     (NaSch, vmax = 1)";
        nasch_p(r, TheoryName::ExactOpen, other)?;
        Err(Error::Run(other.into()))
    },
    message: no_message,
    not_in_sweeps: Some(
        "an open road's phase diagram draws the exact phase boundaries by itself (vmax = 1); \
         check the current with flux_agrees_with = \"exact_open\"",
    ),
    not_in_claims: None,
    no_flux: None,
};

/// Where a series' numbers come from (`series.source`, and the theory named by a claim).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// Monte Carlo: a run of the engine.
    Mc,
    /// A theory curve.
    Theory(TheoryName),
}

impl Source {
    /// The word a config writes.
    pub fn as_str(self) -> &'static str {
        match self {
            Source::Mc => "mc",
            Source::Theory(t) => t.as_str(),
        }
    }

    /// The theory this source names; `None` for Monte Carlo.
    pub fn theory(self) -> Option<TheoryName> {
        match self {
            Source::Mc => None,
            Source::Theory(t) => Some(t),
        }
    }

    /// Every word a config may write: `mc`, then the theories'.
    pub fn words() -> &'static [&'static str] {
        static WORDS: OnceLock<Vec<&'static str>> = OnceLock::new();
        WORDS.get_or_init(|| {
            std::iter::once("mc")
                .chain(TheoryName::ALL.iter().map(|t| t.as_str()))
                .collect()
        })
    }
}

impl Serialize for Source {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for Source {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Source, D::Error> {
        let word = String::deserialize(d)?;
        if word == "mc" {
            return Ok(Source::Mc);
        }
        TheoryName::ALL
            .iter()
            .find(|t| t.as_str() == word)
            .map(|&t| Source::Theory(t))
            .ok_or_else(|| serde::de::Error::unknown_variant(&word, Source::words()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_theory_has_its_entry_under_its_own_name() {
        for &t in TheoryName::ALL {
            assert_eq!(t.info().name, t);
        }
        assert_eq!(Source::words().len(), 1 + TheoryName::ALL.len());
    }

    #[test]
    fn an_unknown_source_is_refused_with_every_word_allowed() {
        #[derive(Deserialize)]
        struct S {
            source: Source,
        }
        let e = toml::from_str::<S>("source = \"comf3\"")
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("unknown variant `comf3`, expected one of `mc`, `mean_field`"),
            "{e}"
        );
        let s: S = toml::from_str("source = \"comf2\"").unwrap();
        assert_eq!(s.source, Source::Theory(TheoryName::Comf2));
    }
}
