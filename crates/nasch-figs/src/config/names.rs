//! The words a config may use for its enumerated keys, and what each one means downstream.

use serde::{Deserialize, Serialize};

/// `figure.observable`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObservableName {
    Gap,
    JamDistance,
    Speed,
    TimeHeadway,
    SpaceTime,
    /// The occupation of each site of an open road.
    DensityProfile,
}

impl ObservableName {
    /// The theory's name for the observable; `None` for space-time diagrams, which no theory
    /// draws.
    pub fn theory(self) -> Option<nasch_theory::Observable> {
        Some(match self {
            ObservableName::Gap => nasch_theory::Observable::Gap,
            ObservableName::JamDistance => nasch_theory::Observable::JamDistance,
            ObservableName::Speed => nasch_theory::Observable::Speed,
            ObservableName::TimeHeadway => nasch_theory::Observable::TimeHeadway,
            ObservableName::DensityProfile => nasch_theory::Observable::DensityProfile,
            ObservableName::SpaceTime => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            ObservableName::Gap => "gap",
            ObservableName::JamDistance => "jam_distance",
            ObservableName::Speed => "speed",
            ObservableName::TimeHeadway => "time_headway",
            ObservableName::SpaceTime => "space_time",
            ObservableName::DensityProfile => "density_profile",
        }
    }

    /// What a title calls the distribution.
    pub fn title(self) -> &'static str {
        match self {
            ObservableName::Gap => "Distance-headway distribution",
            ObservableName::JamDistance => "Distance between jams",
            ObservableName::Speed => "Speed distribution",
            ObservableName::TimeHeadway => "Time-headway distribution",
            ObservableName::SpaceTime => "Space-time diagram",
            ObservableName::DensityProfile => "Density profile",
        }
    }
}

/// `figure.y_scale`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum YScale {
    Linear,
    Log,
}

/// `figure.layout`: all series on one axis, or one facet per density (shared axes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    Single,
    Facets,
}

/// `figure.legend`: where the legend box goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LegendPosition {
    UpperLeft,
    UpperMiddle,
    UpperRight,
    MiddleLeft,
    MiddleRight,
    LowerLeft,
    LowerMiddle,
    LowerRight,
}

/// `model.kind` / `series.kind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    Nasch,
    /// The slow-to-start NaSch model (velocity-dependent randomisation, `p0` at rest).
    Vdr,
    Asep,
}

impl ModelKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ModelKind::Nasch => "nasch",
            ModelKind::Vdr => "vdr",
            ModelKind::Asep => "asep",
        }
    }

    /// What a title or legend calls the model.
    pub fn title(self) -> &'static str {
        match self {
            ModelKind::Nasch => "NS model",
            ModelKind::Vdr => "VDR model",
            ModelKind::Asep => "ASEP",
        }
    }

    /// Whether the model has `vmax` and `p` (NaSch and its slow-to-start variant).
    pub fn has_vmax_and_p(self) -> bool {
        self != ModelKind::Asep
    }
}

/// `run.initial` / `series.initial` / `sweep.initial`: the configuration a ring starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialName {
    #[default]
    Random,
    Homogeneous,
    Megajam,
}

impl InitialName {
    pub fn as_str(self) -> &'static str {
        match self {
            InitialName::Random => "random",
            InitialName::Homogeneous => "homogeneous",
            InitialName::Megajam => "megajam",
        }
    }

    pub fn is_random(&self) -> bool {
        *self == InitialName::Random
    }

    /// The engine's initial state.
    pub fn engine(self) -> nasch_core::Initial {
        match self {
            InitialName::Random => nasch_core::Initial::Random,
            InitialName::Homogeneous => nasch_core::Initial::Homogeneous,
            InitialName::Megajam => nasch_core::Initial::Megajam,
        }
    }
}

/// `series.source`, and the theory named by `agrees_with` and
/// `differs_more_at_lower_density`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SourceName {
    Mc,
    MeanField,
    TwoCluster,
    ExactRing,
    Comf,
    Comf2,
    NCluster,
    ExactOpen,
}

impl SourceName {
    pub fn as_str(self) -> &'static str {
        match self {
            SourceName::Mc => "mc",
            SourceName::MeanField => "mean_field",
            SourceName::TwoCluster => "two_cluster",
            SourceName::ExactRing => "exact_ring",
            SourceName::Comf => "comf",
            SourceName::Comf2 => "comf2",
            SourceName::NCluster => "n_cluster",
            SourceName::ExactOpen => "exact_open",
        }
    }

    /// The theory this source names; `None` for Monte Carlo.
    pub fn theory(self) -> Option<TheoryName> {
        match self {
            SourceName::Mc => None,
            SourceName::MeanField => Some(TheoryName::MeanField),
            SourceName::TwoCluster => Some(TheoryName::TwoCluster),
            SourceName::ExactRing => Some(TheoryName::ExactRing),
            SourceName::Comf => Some(TheoryName::Comf),
            SourceName::Comf2 => Some(TheoryName::Comf2),
            SourceName::NCluster => Some(TheoryName::NCluster),
            SourceName::ExactOpen => Some(TheoryName::ExactOpen),
        }
    }
}

/// A theory a series or a claim can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TheoryName {
    /// Eq. (2).
    MeanField,
    /// Eqs. (12) and (49)–(50), NaSch `vmax = 1`.
    TwoCluster,
    /// NaSch `vmax = 1` on the series' own finite ring, exactly.
    ExactRing,
    /// Car-oriented mean field, NaSch with any `vmax`; gaps and speeds.
    Comf,
    /// Pair car-oriented mean field, NaSch `vmax ≤ 10`: gaps, jam distances and speeds.
    Comf2,
    /// The n-cluster approximation, NaSch (the largest `n` depends on `vmax`): gaps, jam
    /// distances and speeds; the cluster size is the series' `n`.
    NCluster,
    /// NaSch `vmax = 1` on an open road, exactly in the bulk: current and bulk density.
    ExactOpen,
}

impl TheoryName {
    pub fn as_str(self) -> &'static str {
        match self {
            TheoryName::MeanField => "mean_field",
            TheoryName::TwoCluster => "two_cluster",
            TheoryName::ExactRing => "exact_ring",
            TheoryName::Comf => "comf",
            TheoryName::Comf2 => "comf2",
            TheoryName::NCluster => "n_cluster",
            TheoryName::ExactOpen => "exact_open",
        }
    }

    /// Whether the result is for an infinite system (a ring or a road of `L` sites differs by
    /// `O(1/L)`).
    pub fn infinite_ring(self) -> bool {
        self != TheoryName::ExactRing
    }

    /// What a legend calls it.
    pub fn label(self) -> &'static str {
        match self {
            TheoryName::MeanField => "mean field",
            TheoryName::TwoCluster => "2-cluster",
            TheoryName::ExactRing => "exact ring",
            TheoryName::Comf => "COMF",
            TheoryName::Comf2 => "pair COMF",
            TheoryName::NCluster => "n-cluster",
            TheoryName::ExactOpen => "exact open road",
        }
    }
}

/// `series.marker`: the symbols of the paper's captions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Marker {
    Plus,
    Square,
    Diamond,
    Cross,
    Triangle,
}

impl Marker {
    /// The default markers, in series order.
    pub const CYCLE: [Marker; 5] = [
        Marker::Plus,
        Marker::Square,
        Marker::Diamond,
        Marker::Cross,
        Marker::Triangle,
    ];
}

/// What the significant peaks of a gap distribution say (`regime = …` in a claim; the
/// categories of a coexistence map).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// At most one significant peak.
    OnePeak,
    /// A jammed peak at `j = 0` and a free-flow peak at some `j > 0`: free flow and jams
    /// coexist.
    JammedAndFree,
    /// Two or more significant peaks, none at `j = 0` (e.g. `j = 1` and `j = vmax` in dense,
    /// slow-moving platoons at small `p`).
    TwoPeaksOffZero,
}

impl Regime {
    pub const ALL: [Regime; 3] = [
        Regime::OnePeak,
        Regime::JammedAndFree,
        Regime::TwoPeaksOffZero,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Regime::OnePeak => "one_peak",
            Regime::JammedAndFree => "jammed_and_free",
            Regime::TwoPeaksOffZero => "two_peaks_off_zero",
        }
    }

    /// What a legend or a check line calls it.
    pub fn label(self) -> &'static str {
        match self {
            Regime::OnePeak => "one peak",
            Regime::JammedAndFree => "two peaks, one at j = 0",
            Regime::TwoPeaksOffZero => "two peaks, none at j = 0",
        }
    }
}

/// `figure.plot` of a sweep panel: what its grid points are drawn as.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepPlot {
    /// Flux against density, one curve per `(vmax, p)`, its maximum marked.
    FundamentalDiagram,
    /// The `(c, p)` plane: where the gap distribution has two peaks, per `vmax`, and `c_m(p)`.
    Coexistence,
    /// An open road's current over the `(α, β)` plane, one map per table.
    PhaseDiagram,
}

impl SweepPlot {
    pub fn as_str(self) -> &'static str {
        match self {
            SweepPlot::FundamentalDiagram => "fundamental_diagram",
            SweepPlot::Coexistence => "coexistence",
            SweepPlot::PhaseDiagram => "phase_diagram",
        }
    }

    /// What a title calls the panel.
    pub fn title(self) -> &'static str {
        match self {
            SweepPlot::FundamentalDiagram => "Fundamental diagram",
            SweepPlot::Coexistence => "Coexistence of free flow and jams",
            SweepPlot::PhaseDiagram => "Open road: current over entry and exit",
        }
    }
}

/// `model.boundary` / `series.boundary`: a ring, or an open road with an entry and an exit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryName {
    #[default]
    Ring,
    Open,
}
