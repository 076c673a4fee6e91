//! The words a config may use for its enumerated keys, and what each one means downstream.
//!
//! Each enum is written once, with the word a config uses for each variant
//! ([`config_words!`]): serde reads and writes those words, `as_str` gives them back and `ALL`
//! lists them, so that no table of names is typed twice.

use serde::{Deserialize, Serialize};

/// An enum of config words: `Variant = "word"` per line, each documented. Derives serde with
/// those words and adds `ALL` (every variant, in order) and `as_str` (the word).
macro_rules! config_words {
    (
        $(#[$meta:meta])*
        pub enum $name:ident {
            $($(#[$vmeta:meta])* $variant:ident = $word:literal,)+
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
        pub enum $name {
            $($(#[$vmeta])* #[serde(rename = $word)] $variant,)+
        }

        impl $name {
            /// Every word, in the order the config reference lists them.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The word a config writes.
            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $word,)+
                }
            }
        }
    };
}

config_words! {
    /// `figure.observable`.
    pub enum ObservableName {
        /// Gaps: empty sites in front of a vehicle (the distance headway).
        Gap = "gap",
        /// Distances between successive jams.
        JamDistance = "jam_distance",
        /// Speeds: sites moved in the last step.
        Speed = "speed",
        /// Steps between two vehicles crossing a detector.
        TimeHeadway = "time_headway",
        /// A window of sites over steps.
        SpaceTime = "space_time",
        /// The occupation of each site of the road.
        DensityProfile = "density_profile",
        /// The mean speed of the vehicles at each site of a ring.
        SpeedProfile = "speed_profile",
    }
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
            ObservableName::SpaceTime | ObservableName::SpeedProfile => return None,
        })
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
            ObservableName::SpeedProfile => "Speed profile",
        }
    }

    /// Whether it is a value per site of the road (x = site, from 1).
    pub fn is_profile(self) -> bool {
        matches!(
            self,
            ObservableName::DensityProfile | ObservableName::SpeedProfile
        )
    }
}

config_words! {
    /// `figure.y_scale`.
    pub enum YScale {
        /// A linear y axis.
        Linear = "linear",
        /// A logarithmic y axis (down to `figure.y_min`).
        Log = "log",
    }
}

config_words! {
    /// `figure.layout`: all series on one axis, or one facet per density (shared axes).
    pub enum Layout {
        /// Every series on one chart.
        Single = "single",
        /// One chart per density, on shared axes.
        Facets = "facets",
    }
}

config_words! {
    /// `figure.legend`: where the legend box goes.
    pub enum LegendPosition {
        /// Top left.
        UpperLeft = "upper_left",
        /// Top centre.
        UpperMiddle = "upper_middle",
        /// Top right.
        UpperRight = "upper_right",
        /// Middle left.
        MiddleLeft = "middle_left",
        /// Middle right.
        MiddleRight = "middle_right",
        /// Bottom left.
        LowerLeft = "lower_left",
        /// Bottom centre.
        LowerMiddle = "lower_middle",
        /// Bottom right.
        LowerRight = "lower_right",
    }
}

config_words! {
    /// `run.initial` / `series.initial` / `sweep.initial`: the configuration a ring starts from.
    #[derive(Default)]
    pub enum InitialName {
        /// Vehicles on distinct random sites, at speed 0.
        #[default]
        Random = "random",
        /// Vehicles equally spaced, at speed 0.
        Homogeneous = "homogeneous",
        /// All vehicles in one jam, at speed 0.
        Megajam = "megajam",
    }
}

impl InitialName {
    /// Whether the start is a random configuration.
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

config_words! {
    /// `series.marker`: the symbols of the paper's captions.
    pub enum Marker {
        /// +
        Plus = "plus",
        /// □
        Square = "square",
        /// ◇
        Diamond = "diamond",
        /// ×
        Cross = "cross",
        /// △
        Triangle = "triangle",
    }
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

config_words! {
    /// What the significant peaks of a gap distribution say (`regime = …` in a claim; the
    /// categories of a coexistence map).
    pub enum Regime {
        /// At most one significant peak.
        OnePeak = "one_peak",
        /// A jammed peak at `j = 0` and a free-flow peak at some `j > 0`: free flow and jams
        /// coexist.
        JammedAndFree = "jammed_and_free",
        /// Two or more significant peaks, none at `j = 0` (e.g. `j = 1` and `j = vmax` in dense,
        /// slow-moving platoons at small `p`).
        TwoPeaksOffZero = "two_peaks_off_zero",
    }
}

impl Regime {
    /// What a legend or a check line calls it.
    pub fn label(self) -> &'static str {
        match self {
            Regime::OnePeak => "one peak",
            Regime::JammedAndFree => "two peaks, one at j = 0",
            Regime::TwoPeaksOffZero => "two peaks, none at j = 0",
        }
    }
}

config_words! {
    /// `figure.plot` of a sweep panel: what its grid points are drawn as.
    pub enum SweepPlot {
        /// Flux against density, one curve per `(vmax, p)`, its maximum marked.
        FundamentalDiagram = "fundamental_diagram",
        /// The `(c, p)` plane: where the gap distribution has two peaks, per `vmax`, and `c_m(p)`.
        Coexistence = "coexistence",
        /// An open road's current over the `(α, β)` plane, one map per table.
        PhaseDiagram = "phase_diagram",
        /// Lane changes per vehicle per step against density, one curve per road.
        LaneChangeRate = "lane_change_rate",
        /// Each lane's share of the vehicles against density, one line per lane and road.
        LaneUsage = "lane_usage",
        /// Flux against the fraction of slow vehicles, one curve per road and density.
        SlowFraction = "slow_fraction",
    }
}

impl SweepPlot {
    /// What a title calls the panel.
    pub fn title(self) -> &'static str {
        match self {
            SweepPlot::FundamentalDiagram => "Fundamental diagram",
            SweepPlot::Coexistence => "Coexistence of free flow and jams",
            SweepPlot::PhaseDiagram => "Open road: current over entry and exit",
            SweepPlot::LaneChangeRate => "Lane changes per vehicle per step",
            SweepPlot::LaneUsage => "Lane usage: share of the vehicles in each lane",
            SweepPlot::SlowFraction => "Flux against the fraction of slow vehicles",
        }
    }
}

config_words! {
    /// `model.boundary` / `series.boundary`: a ring, or an open road with an entry and an exit.
    #[derive(Default)]
    pub enum BoundaryName {
        /// A ring.
        #[default]
        Ring = "ring",
        /// An open road.
        Open = "open",
    }
}

config_words! {
    /// `series.vehicles`: the kind of vehicle a series shows on a road with slow vehicles.
    pub enum KindName {
        /// The road's own vehicles.
        Fast = "fast",
        /// The slow vehicles.
        Slow = "slow",
    }
}

impl KindName {
    /// The engine's index of the kind ([`nasch_core::kinds`]: 0 the road's, 1 the slow ones).
    pub fn index(self) -> usize {
        match self {
            KindName::Fast => 0,
            KindName::Slow => nasch_core::kinds::SLOW as usize,
        }
    }
}

config_words! {
    /// Which lanes a vehicle targets ([`nasch_core::LaneRule`]).
    pub enum LaneRuleName {
        /// Either neighbouring lane, to overtake.
        Symmetric = "symmetric",
        /// Left to overtake, right whenever safe.
        KeepRight = "keep_right",
    }
}

impl LaneRuleName {
    /// The engine's rule.
    pub fn engine(self) -> nasch_core::LaneRule {
        match self {
            LaneRuleName::Symmetric => nasch_core::LaneRule::Symmetric,
            LaneRuleName::KeepRight => nasch_core::LaneRule::KeepRight,
        }
    }
}

config_words! {
    /// The lane change's condition on the gap ahead in the target lane ([`nasch_core::AheadRule`]).
    pub enum AheadName {
        /// `gap ≥ l`.
        GapGeL = "gap_ge_l",
        /// `gap > l`, Rickert et al.'s strict form.
        GapGtL = "gap_gt_l",
    }
}

impl AheadName {
    /// The engine's rule.
    pub fn engine(self) -> nasch_core::AheadRule {
        match self {
            AheadName::GapGeL => nasch_core::AheadRule::GapAtLeast,
            AheadName::GapGtL => nasch_core::AheadRule::GapAbove,
        }
    }
}
