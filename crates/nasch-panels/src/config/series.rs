//! Validation of `[[series]]`: each becomes a [`Series`] whose source is either a Monte Carlo
//! run of a fully specified model or a theory curve checked to be defined at its parameters.

use super::curve::{McRun, OpenRoad, TheoryCurve};
use super::models::{ModelKind, ModelSpec};
use super::names::{BoundaryName, InitialName, Marker};
use super::raw::{RawConfig, RawSeries};
use super::run::{
    check_length, check_p, check_p0, check_probability, check_vmax, Defaults, P0_ONLY_VDR,
};
use super::sources::{Source, TheoryName};
use super::span::{ConfigError, ConfigText};
use super::{ModelColumns, Series, SeriesSource};
use toml::Spanned;

/// Every series of the config, in order: the `[[series]]` tables, or a sweep's grid points.
pub(super) fn all(
    src: &ConfigText,
    raw: &RawConfig,
    defaults: &Defaults,
) -> Result<(Vec<Series>, Vec<super::sweep::Grid>), ConfigError> {
    if let Some(sweep) = &raw.sweep {
        if let Some(s) = raw.series.first() {
            return Err(src.at(
                s,
                "series",
                "a panel has either [[series]] or a [sweep], not both; move the curves \
                 into another config",
            ));
        }
        let (points, grids) = super::sweep::grid(src, sweep.as_slice(), defaults)?;
        let items: Vec<(String, &Spanned<RawSeries>)> =
            points.iter().map(|(n, s)| (n.clone(), s)).collect();
        return Ok((build(src, raw, defaults, &items)?, grids));
    }
    if raw.series.is_empty() {
        return Err(src.error(
            None,
            "series",
            "no [[series]]: a panel needs at least one curve (a [[series]] table with a density), \
             or a [sweep]",
        ));
    }
    let items: Vec<(String, &Spanned<RawSeries>)> = raw
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| (format!("series[{i}]"), s))
        .collect();
    Ok((build(src, raw, defaults, &items)?, Vec::new()))
}

/// Validates `items`, each named (`series[3]`, `sweep[0]`) for messages.
fn build(
    src: &ConfigText,
    raw: &RawConfig,
    defaults: &Defaults,
    items: &[(String, &Spanned<RawSeries>)],
) -> Result<Vec<Series>, ConfigError> {
    let any_theory = items
        .iter()
        .any(|(_, s)| s.get_ref().source.is_some_and(|x| x != Source::Mc));
    // A road of one lane says so beside series of several lanes, as a sweep's curves do.
    let several = |k: &Option<Spanned<u64>>| k.as_ref().is_some_and(|k| *k.get_ref() > 1);
    let beside_lanes = raw.model.as_ref().is_some_and(|m| several(&m.lanes))
        || items.iter().any(|(_, s)| several(&s.get_ref().lanes));
    let mut markers = MarkerCycle::default();
    let mut out: Vec<Series> = Vec::new();
    for (name, s) in items {
        let ctx = Ctx {
            src,
            raw,
            defaults,
            name,
            s,
        };
        let resolved = ctx.resolve()?;
        let source = ctx.source(&resolved)?;
        let r = s.get_ref();
        let marker = r
            .marker
            .unwrap_or_else(|| markers.next(matches!(source, SeriesSource::MonteCarlo(_))));
        let label = match &r.label {
            Some(l) => l.get_ref().clone(),
            None => {
                let context = (any_theory, beside_lanes);
                super::title::default_label(r, &source, resolved.kind, context)
            }
        };
        if let Some(j) = out.iter().position(|t| t.label == label) {
            let at = r.label.as_ref().map_or(s.span().start, |l| l.span().start);
            return Err(src.error(
                Some(at),
                ctx.field("label"),
                format!(
                    "two series have the label \"{label}\" ({} and {name}); \
                     give one a different `label`, or make the sweep grids not overlap",
                    items[j].0
                ),
            ));
        }
        out.push(Series {
            label,
            density_requested: resolved.c,
            source,
            marker,
            line: src.line(s.span().start),
        });
    }
    Ok(out)
}

/// Default markers: Monte Carlo and theory series cycle through the symbols separately.
#[derive(Default)]
struct MarkerCycle {
    mc: usize,
    theory: usize,
}

impl MarkerCycle {
    fn next(&mut self, mc: bool) -> Marker {
        let k = if mc { &mut self.mc } else { &mut self.theory };
        *k += 1;
        Marker::CYCLE[(*k - 1) % Marker::CYCLE.len()]
    }
}

/// One `[[series]]` table and what it inherits.
struct Ctx<'a> {
    src: &'a ConfigText<'a>,
    raw: &'a RawConfig,
    defaults: &'a Defaults,
    name: &'a str,
    s: &'a Spanned<RawSeries>,
}

/// The model parameters of a series, before its source is built.
struct Resolved {
    source: Source,
    kind: ModelKind,
    c: f64,
    vmax: u32,
    p: Option<f64>,
    /// An open road's `(alpha, beta)`; `None` on a ring.
    open: Option<(f64, f64)>,
}

impl Ctx<'_> {
    fn field(&self, key: &str) -> String {
        format!("{}.{key}", self.name)
    }

    fn resolve(&self) -> Result<Resolved, ConfigError> {
        let r = self.s.get_ref();
        let source = r.source.unwrap_or(Source::Mc);
        let kind = r.kind.unwrap_or(self.defaults.kind);
        let open = self.entry_exit(kind)?;
        let c = match (open, &r.density) {
            (None, Some(d)) => {
                let c = *d.get_ref();
                let (density_ok, allowed) = if source == Source::Mc {
                    (c > 0.0 && c <= 1.0, "0 < c <= 1")
                } else {
                    (c > 0.0 && c < 1.0, "0 < c < 1 for a theory curve")
                };
                if !density_ok {
                    return Err(self.src.at(
                        d,
                        self.field("density"),
                        format!("density must be in {allowed}, got {c}"),
                    ));
                }
                c
            }
            (None, None) => {
                return Err(self.src.at(
                    self.s,
                    self.field("density"),
                    "missing field `density`: a ring's series needs its density c \
                     (0 < c <= 1); an open road (boundary = \"open\") has alpha and beta \
                     instead",
                ))
            }
            (Some(_), Some(d)) => {
                return Err(self.src.at(
                    d,
                    self.field("density"),
                    "an open road has no density to set: vehicles enter with alpha and leave \
                     with beta, and the bulk density is measured (exact_open gives it for \
                     vmax = 1); remove the key",
                ))
            }
            // Filled in below from the exact bulk density, where it is known (0: unknown).
            (Some(_), None) => 0.0,
        };
        let steps = self.steps()?;
        if r.warmup
            .unwrap_or(self.defaults.warmup)
            .checked_add(steps)
            .is_none()
        {
            return Err(self.src.at(
                self.s,
                self.field("warmup"),
                "warmup + steps must fit in 64 bits",
            ));
        }
        self.p0(kind)?;
        let (vmax, p) = (self.vmax(source, kind)?, self.p(source, kind)?);
        let c = match (open, kind, vmax, p) {
            (Some((a, b)), ModelKind::Nasch, 1, Some(p)) => nasch_theory::open_road::bulk(a, b, p)
                .map(|x| x.density)
                .unwrap_or(0.0),
            _ => c,
        };
        Ok(Resolved {
            source,
            kind,
            c,
            vmax,
            p,
            open,
        })
    }

    /// `boundary`, `alpha` and `beta`: `Some((alpha, beta))` on an open road, each from the
    /// series or `[model]`; ring-only keys refused on an open road and open-road keys on a
    /// ring.
    fn entry_exit(&self, kind: ModelKind) -> Result<Option<(f64, f64)>, ConfigError> {
        let r = self.s.get_ref();
        let boundary = r
            .boundary
            .as_ref()
            .map_or(self.defaults.boundary, |b| *b.get_ref());
        if boundary == BoundaryName::Ring {
            if let Some((v, key)) = [(&r.alpha, "alpha"), (&r.beta, "beta")]
                .into_iter()
                .find_map(|(v, k)| v.as_ref().map(|v| (v, k)))
            {
                return Err(self.src.at(
                    v,
                    self.field(key),
                    format!(
                        "{key} is an open road's; set boundary = \"open\" (in [model] or the \
                         series) or remove the key"
                    ),
                ));
            }
            return Ok(None);
        }
        let at_boundary = |why: &str| {
            let field = match &r.boundary {
                Some(_) => self.field("boundary"),
                None => "model.boundary".to_string(),
            };
            match &r.boundary {
                Some(b) => self.src.at(b, field, why),
                None => self.src.at(self.s, field, why),
            }
        };
        if kind == ModelKind::Asep {
            return Err(at_boundary(
                "an open road runs NaSch or the slow-to-start model, not the ASEP",
            ));
        }
        if let Some(v) = &r.initial {
            return Err(self.src.at(
                v,
                self.field("initial"),
                "an open road starts empty: initial is a ring's; remove the key",
            ));
        }
        if self.defaults.initial != InitialName::Random {
            return Err(self.src.at(
                self.s,
                "run.initial",
                format!(
                    "{} is an open road, which starts empty: run.initial is a ring's; remove \
                     the key or give the rings their own initial",
                    self.name
                ),
            ));
        }
        let value = |v: &Option<Spanned<f64>>, default: Option<f64>, key: &str| match v {
            Some(v) => check_probability(self.src, v, &self.field(key)),
            None => default.ok_or_else(|| {
                let what = if key == "alpha" { "entry" } else { "exit" };
                self.src.at(
                    self.s,
                    self.field(key),
                    format!(
                        "an open road needs {key}, its {what} probability: set model.{key} or \
                         {}.{key} (0 to 1)",
                        self.name
                    ),
                )
            }),
        };
        Ok(Some((
            value(&r.alpha, self.defaults.alpha, "alpha")?,
            value(&r.beta, self.defaults.beta, "beta")?,
        )))
    }

    /// Measured steps: `series.steps` (a rare-event series may need more) or `run.steps`.
    fn steps(&self) -> Result<u64, ConfigError> {
        let Some(v) = &self.s.get_ref().steps else {
            return Ok(self.defaults.steps);
        };
        let every = self.defaults.sample_every;
        if *v.get_ref() < every {
            return Err(self.src.at(
                v,
                self.field("steps"),
                format!(
                    "steps ({}) must be at least run.sample_every ({every}) so that there is a sample",
                    v.get_ref()
                ),
            ));
        }
        Ok(*v.get_ref())
    }

    fn vmax(&self, source: Source, kind: ModelKind) -> Result<u32, ConfigError> {
        match (&self.s.get_ref().vmax, kind) {
            (Some(v), ModelKind::Asep) => Err(self.src.at(
                v,
                self.field("vmax"),
                "the ASEP has no vmax; remove the key",
            )),
            (Some(v), _) => check_vmax(self.src, v, &self.field("vmax")),
            (None, ModelKind::Asep) => Ok(1),
            (None, _) => match self.defaults.vmax {
                Some(v) => Ok(v),
                // Eq. (2) does not depend on vmax; the CSV records it as 1.
                None if source == Source::Theory(TheoryName::MeanField) => Ok(1),
                None => Err(self.src.at(
                    self.s,
                    self.field("vmax"),
                    "no vmax: set model.vmax or series.vmax (1 to 255)",
                )),
            },
        }
    }

    fn p(&self, source: Source, kind: ModelKind) -> Result<Option<f64>, ConfigError> {
        match (&self.s.get_ref().p, kind) {
            (Some(v), ModelKind::Asep) => Err(self.src.at(
                v,
                self.field("p"),
                "the ASEP has no braking probability; remove the key",
            )),
            (Some(v), _) => check_p(self.src, v, &self.field("p")).map(Some),
            (None, ModelKind::Asep) => Ok(None),
            (None, _) => match self.defaults.p {
                Some(p) => Ok(Some(p)),
                None if source == Source::Theory(TheoryName::MeanField) => Ok(None),
                None => Err(self.src.at(
                    self.s,
                    self.field("p"),
                    "no braking probability: set model.p or series.p (0 to 1)",
                )),
            },
        }
    }

    /// `series.p0` or `model.p0`: the slow-to-start model's braking at rest (required there,
    /// refused elsewhere).
    fn p0(&self, kind: ModelKind) -> Result<Option<f64>, ConfigError> {
        match (&self.s.get_ref().p0, kind) {
            (Some(v), k) if k.has_p0() => check_p0(self.src, v, &self.field("p0")).map(Some),
            (Some(v), _) => Err(self.src.at(v, self.field("p0"), P0_ONLY_VDR)),
            (None, k) if k.has_p0() => match self.defaults.p0 {
                Some(p0) => Ok(Some(p0)),
                None => Err(self.src.at(
                    self.s,
                    self.field("p0"),
                    "the slow-to-start model needs p0, the braking probability of a vehicle \
                     at rest: set model.p0 or series.p0 (0 to 1)",
                )),
            },
            (None, _) => Ok(None),
        }
    }

    fn source(&self, m: &Resolved) -> Result<SeriesSource, ConfigError> {
        let r = self.s.get_ref();
        let Some(theory) = m.source.theory() else {
            return self.mc_run(m).map(SeriesSource::MonteCarlo);
        };
        // No theory has lanes or slow vehicles: their keys on a theory series are refused.
        let road = super::lanes::Road {
            src: self.src,
            raw: self.raw,
            name: self.name,
            series: self.s,
            theory: true,
            parallel: m.kind != ModelKind::Asep,
            open: m.open.is_some(),
            length: self.defaults.length,
        };
        super::lanes::of_series(&road)?;
        super::kinds::of_series(&road, m.vmax)?;
        if let Some(v) = &r.initial {
            return Err(self.src.at(
                v,
                self.field("initial"),
                "a theory curve is a stationary state and has no initial state; remove the key",
            ));
        }
        // Only an exact finite-ring curve has a ring; no theory curve has measured steps.
        let extra = [
            (&r.steps, "steps", true),
            (&r.length, "length", theory.infinite_ring()),
        ];
        if let Some((Some(v), key, _)) = extra.into_iter().find(|(v, _, bad)| v.is_some() && *bad) {
            return Err(self.src.at(
                v,
                self.field(key),
                format!(
                    "a theory curve has no {key} (only exact_ring has a length); \
                     remove the key"
                ),
            ));
        }
        let length = match &r.length {
            Some(v) => check_length(self.src, v, &self.field("length"))?,
            None => self.defaults.length,
        };
        let n = self.cluster_size(m.source)?;
        let observable = self.raw.figure.observable;
        let model = ModelColumns {
            kind: m.kind,
            vmax: m.vmax,
            p: m.p,
        };
        if let Some((alpha, beta)) = m.open {
            if theory != TheoryName::ExactOpen {
                return Err(self.src.at(
                    self.s,
                    self.field("source"),
                    "an open road's theory is source = \"exact_open\" (NaSch, vmax = 1); for \
                     the ring at the bulk density, add a ring series (boundary = \"ring\" with \
                     its density)",
                ));
            }
            return TheoryCurve::open(observable, model, alpha, beta)
                .map(SeriesSource::Theory)
                .map_err(|why| self.src.at(self.s, self.field("source"), why.to_string()));
        }
        TheoryCurve::new(theory, observable, model, m.c, length, n)
            .map(SeriesSource::Theory)
            .map_err(|why| self.src.at(self.s, self.field("source"), why.to_string()))
    }

    /// `series.n`: the cluster size, for `source = "n_cluster"` only.
    fn cluster_size(&self, source: Source) -> Result<Option<u32>, ConfigError> {
        match (&self.s.get_ref().n, source) {
            (Some(v), Source::Theory(TheoryName::NCluster)) => match u32::try_from(*v.get_ref()) {
                Ok(n) if n >= 1 => Ok(Some(n)),
                _ => Err(self.src.at(
                    v,
                    self.field("n"),
                    format!(
                        "n must be a cluster size of at least 1 (how large depends on vmax: \
                         6 for vmax = 2, 4 for vmax = 3, 3 for vmax = 5), got {}",
                        v.get_ref()
                    ),
                )),
            },
            (Some(v), _) => Err(self.src.at(
                v,
                self.field("n"),
                "n is the cluster size of source = \"n_cluster\"; this series has another \
                 source: remove the key",
            )),
            (None, _) => Ok(None),
        }
    }

    /// `figure.x_max` fits on this series' ring of `l` sites (a density profile has none).
    fn check_x_max(&self, l: u64) -> Result<(), ConfigError> {
        if let Some(x_max) = self
            .raw
            .figure
            .x_max
            .as_ref()
            .filter(|x| *x.get_ref() > l - 1)
            .filter(|_| !self.raw.figure.observable.is_profile())
        {
            return Err(self.src.at(
                x_max,
                "figure.x_max",
                format!(
                    "x_max = {} is larger than any gap or distance on {}'s ring of \
                     L = {l} sites (at most L − 1 = {})",
                    x_max.get_ref(),
                    self.name,
                    l - 1
                ),
            ));
        }
        Ok(())
    }

    /// The Monte Carlo model of resolved series `m`.
    fn model_spec(&self, m: &Resolved) -> Result<ModelSpec, ConfigError> {
        let p0 = self.p0(m.kind)?;
        // `p` resolves to None for NaSch only for mean-field curves, never for Monte Carlo.
        ModelSpec::new(m.kind, m.vmax, m.p, p0).ok_or_else(|| {
            self.src.at(
                self.s,
                self.field("p"),
                "no braking probability: set model.p or series.p (0 to 1)",
            )
        })
    }

    fn mc_run(&self, m: &Resolved) -> Result<McRun, ConfigError> {
        let r = self.s.get_ref();
        let l = match &r.length {
            Some(v) => check_length(self.src, v, &self.field("length"))?,
            None => self.defaults.length,
        };
        let road = super::lanes::Road {
            src: self.src,
            raw: self.raw,
            name: self.name,
            series: self.s,
            theory: m.source != Source::Mc,
            parallel: m.kind != ModelKind::Asep,
            open: m.open.is_some(),
            length: l,
        };
        let (lanes, lane) = super::lanes::of_series(&road)?;
        let (slow, kind_shown) = super::kinds::of_series(&road, m.vmax)?;
        if let (Some(_), Some(v)) = (lane, &r.vehicles) {
            return Err(self.src.at(
                v,
                self.field("vehicles"),
                "vehicles shows one kind of vehicle over all lanes: remove lane or vehicles",
            ));
        }
        // Density reads per lane: c · K · L vehicles on K lanes of L sites.
        let room = l * lanes.count as u64;
        let n = if m.open.is_some() {
            self.check_open_length(l)?;
            0
        } else {
            ((m.c * room as f64).round() as u64).min(room)
        };
        if n == 0 && m.open.is_none() {
            let d = r.density.as_ref().expect("a ring series has a density");
            return Err(self.src.at(
                d,
                self.field("density"),
                format!(
                    "c = {} puts N = round(c·L) = 0 vehicles on a ring of L = {l} sites; \
                     the smallest density is 1/L = {}",
                    m.c,
                    1.0 / l as f64
                ),
            ));
        }
        self.check_x_max(l)?;
        let model = self.model_spec(m)?;
        let open = match m.open {
            Some((alpha, beta)) => {
                let (first_site, sites) = self.window(l)?;
                Some(OpenRoad {
                    alpha,
                    beta,
                    first_site,
                    sites,
                })
            }
            None => None,
        };
        // Time headways are counted on the ring, or on the bonds of an open road's window.
        let detector_span = open.map_or(l, |o| o.sites);
        Ok(McRun {
            model,
            length: l,
            vehicles: n,
            warmup: r.warmup.unwrap_or(self.defaults.warmup),
            steps: self.steps()?,
            detectors: self.detectors(detector_span)?,
            initial: r
                .initial
                .as_ref()
                .map_or(self.defaults.initial, |v| *v.get_ref()),
            open,
            // Filled in by `windows::all` once the windows are read.
            window: None,
            homogeneous: r.homogeneous.as_ref().is_some_and(|h| *h.get_ref()),
            zone: self.zone_change()?,
            lanes,
            lane,
            slow,
            kind_shown,
        })
    }

    /// `zone_p`, `zone_sites`, `zone_vmax`: the series' change to the panel's first zone.
    fn zone_change(&self) -> Result<super::ZoneChange, ConfigError> {
        let r = self.s.get_ref();
        let given = [
            (r.zone_p.as_ref().map(|v| v.span()), "zone_p"),
            (r.zone_sites.as_ref().map(|v| v.span()), "zone_sites"),
            (r.zone_vmax.as_ref().map(|v| v.span()), "zone_vmax"),
        ];
        let Some((Some(at), key)) = given.into_iter().find(|g| g.0.is_some()) else {
            return Ok(super::ZoneChange::default());
        };
        if self.raw.zone.is_empty() {
            return Err(self.src.error(
                Some(at.start),
                self.field(key),
                "zone_p, zone_sites and zone_vmax change the panel's first [[zone]]; this panel \
                 has none: add a [[zone]] table",
            ));
        }
        let p = match &r.zone_p {
            Some(v) if !(0.0..=1.0).contains(v.get_ref()) => {
                return Err(self.src.at(
                    v,
                    self.field("zone_p"),
                    format!(
                        "a zone's braking probability is in [0, 1], got {}",
                        v.get_ref()
                    ),
                ))
            }
            v => v.as_ref().map(|v| *v.get_ref()),
        };
        let positive = |v: &Option<Spanned<u64>>, key: &str| match v {
            Some(x) if *x.get_ref() == 0 => Err(self.src.at(
                x,
                self.field(key),
                format!("{key} must be at least 1, got 0"),
            )),
            x => Ok(x.as_ref().map(|x| *x.get_ref())),
        };
        Ok(super::ZoneChange {
            p,
            sites: positive(&r.zone_sites, "zone_sites")?,
            vmax: positive(&r.zone_vmax, "zone_vmax")?.map(|v| v.min(u32::MAX as u64) as u32),
        })
    }

    /// An open road's length: 2 to [`nasch_core::open::MAX_OPEN_LENGTH`] sites.
    fn check_open_length(&self, l: u64) -> Result<(), ConfigError> {
        let max = nasch_core::open::MAX_OPEN_LENGTH;
        if (2..=max).contains(&l) {
            return Ok(());
        }
        let why = format!(
            "{} is an open road of L = {l} sites; an open road has 2 to {max} sites (a counter \
             per site for its density profile)",
            self.name
        );
        Err(match &self.s.get_ref().length {
            Some(v) => self.src.at(v, self.field("length"), why),
            None => self.src.at(self.s, "run.length", why),
        })
    }

    /// `[observe]`: the bulk window of an open road of `l` sites (default: its middle half),
    /// checked to lie on the road.
    fn window(&self, l: u64) -> Result<(u64, u64), ConfigError> {
        let (first_default, sites_default) = nasch_core::open::OpenBoundary::middle_half(l);
        let Some(w) = &self.raw.observe else {
            return Ok((first_default, sites_default));
        };
        let w = w.get_ref();
        let first = w
            .first_site
            .as_ref()
            .map_or(first_default, |v| *v.get_ref());
        let sites = w.sites.as_ref().map_or(sites_default, |v| *v.get_ref());
        if first >= 1 && sites >= 1 && first.saturating_add(sites) <= l + 1 {
            return Ok((first, sites));
        }
        let why = format!(
            "the bulk window, sites {first} to {}, must lie on {}'s road of sites 1 to {l} \
             (first_site >= 1, sites >= 1, first_site + sites - 1 <= L)",
            first.saturating_add(sites).saturating_sub(1),
            self.name
        );
        Err(match (&w.first_site, &w.sites) {
            (Some(v), _) if first == 0 || w.sites.is_none() => {
                self.src.at(v, "observe.first_site", why)
            }
            (_, Some(v)) => self.src.at(v, "observe.sites", why),
            (Some(v), None) => self.src.at(v, "observe.first_site", why),
            (None, None) => self.src.error(None, "observe", why),
        })
    }

    /// Time-headway detectors on a ring of `l` sites (or an open road's window of `l` sites):
    /// `run.detectors`, or one on every bond.
    fn detectors(&self, l: u64) -> Result<Option<u64>, ConfigError> {
        if self.raw.figure.observable != super::ObservableName::TimeHeadway {
            return Ok(None);
        }
        let given = self.raw.run.as_ref().and_then(|r| r.detectors.as_ref());
        let n = given.map_or(l, |d| *d.get_ref());
        let max = l.min(nasch_core::MAX_DETECTORS);
        if n <= max && l.is_multiple_of(n) {
            return Ok(Some(n));
        }
        let why = format!(
            "{} has a ring of L = {l} sites; the detectors (equally spaced bonds) must divide L \
             and be at most {max} (8 bytes each), got {n}",
            self.name
        );
        Err(match given {
            Some(d) => self.src.at(d, "run.detectors", why),
            None => self.src.at(self.s, self.field("length"), why),
        })
    }
}
