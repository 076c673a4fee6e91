//! Validation of `[figure]` scalars, `[model]` and `[run]`: the panel-wide defaults every series
//! starts from.

use super::models::ModelKind;
use super::names::{BoundaryName, InitialName};
use super::raw::{RawConfig, RawRun};
use super::span::{ConfigError, ConfigText};
use super::{RunConfig, MAX_CONFIG_LENGTH};
use nasch_core::MAX_VMAX;
use toml::Spanned;

/// `[model]` and `[run]` values a series inherits unless it overrides them.
pub(super) struct Defaults {
    pub kind: ModelKind,
    pub vmax: Option<u32>,
    pub p: Option<f64>,
    /// `model.p0`, the braking probability at rest of the slow-to-start model.
    pub p0: Option<f64>,
    pub initial: InitialName,
    /// `model.boundary`, and an open road's `model.alpha`, `model.beta`.
    pub boundary: BoundaryName,
    pub alpha: Option<f64>,
    pub beta: Option<f64>,
    pub length: u64,
    pub warmup: u64,
    pub steps: u64,
    pub sample_every: u64,
}

/// `figure.id`, which names the output files.
pub(super) fn figure_id(src: &ConfigText, id: &Spanned<String>) -> Result<String, ConfigError> {
    let s = id.get_ref();
    let usable = !s.is_empty()
        && s.chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-');
    if usable {
        Ok(s.clone())
    } else {
        Err(src.at(
            id,
            "figure.id",
            format!("\"{s}\" is not a usable file name: use letters, digits, '_' and '-'"),
        ))
    }
}

/// `figure.y_min`.
pub(super) fn y_min(src: &ConfigText, v: Option<&Spanned<f64>>) -> Result<f64, ConfigError> {
    match v {
        None => Ok(1e-5),
        Some(v) if *v.get_ref() > 0.0 && *v.get_ref() < 1.0 => Ok(*v.get_ref()),
        Some(v) => Err(src.at(
            v,
            "figure.y_min",
            format!("y_min must be in (0, 1), got {}", v.get_ref()),
        )),
    }
}

pub(super) fn check_vmax(
    src: &ConfigText,
    v: &Spanned<u64>,
    field: &str,
) -> Result<u32, ConfigError> {
    let x = *v.get_ref();
    if x == 0 || x > MAX_VMAX as u64 {
        Err(src.at(
            v,
            field,
            format!("vmax must be between 1 and {MAX_VMAX}, got {x}"),
        ))
    } else {
        Ok(x as u32)
    }
}

pub(super) fn check_p(src: &ConfigText, v: &Spanned<f64>, field: &str) -> Result<f64, ConfigError> {
    let x = *v.get_ref();
    if (0.0..=1.0).contains(&x) {
        Ok(x)
    } else {
        Err(src.at(v, field, format!("p must be a number in [0, 1], got {x}")))
    }
}

pub(super) fn check_p0(
    src: &ConfigText,
    v: &Spanned<f64>,
    field: &str,
) -> Result<f64, ConfigError> {
    let x = *v.get_ref();
    if (0.0..=1.0).contains(&x) {
        Ok(x)
    } else {
        Err(src.at(
            v,
            field,
            format!("p0 (the braking probability of a vehicle at rest) must be in [0, 1], got {x}"),
        ))
    }
}

/// An open road's entry (`alpha`) or exit (`beta`) probability.
pub(super) fn check_probability(
    src: &ConfigText,
    v: &Spanned<f64>,
    field: &str,
) -> Result<f64, ConfigError> {
    let x = *v.get_ref();
    let key = field.rsplit('.').next().unwrap_or(field);
    let what = if key == "alpha" { "entry" } else { "exit" };
    if (0.0..=1.0).contains(&x) {
        Ok(x)
    } else {
        Err(src.at(
            v,
            field,
            format!("{key} (the {what} probability of the open road) must be in [0, 1], got {x}"),
        ))
    }
}

/// Why `p0` is refused outside the slow-to-start model.
pub(super) const P0_ONLY_VDR: &str = "p0 is the braking probability at rest of the slow-to-start \
     model: set kind = \"vdr\" (p0 = p is NaSch) or remove the key";

pub(super) fn check_length(
    src: &ConfigText,
    v: &Spanned<u64>,
    field: &str,
) -> Result<u64, ConfigError> {
    let x = *v.get_ref();
    if x == 0 || x > MAX_CONFIG_LENGTH {
        Err(src.at(
            v,
            field,
            format!(
                "ring length must be between 1 and {MAX_CONFIG_LENGTH} sites \
                 (5 bytes per vehicle, one ring per thread in memory), got {x}"
            ),
        ))
    } else {
        Ok(x)
    }
}

/// `[model]` and `[run]`, validated.
pub(super) fn model_and_run(
    src: &ConfigText,
    raw: &RawConfig,
) -> Result<(Defaults, RunConfig), ConfigError> {
    let empty = RawRun::default();
    let run = run_section(src, raw.run.as_ref().unwrap_or(&empty))?;
    let detectors = raw.run.as_ref().and_then(|r| r.detectors.as_ref());
    if let Some(d) =
        detectors.filter(|_| raw.figure.observable != super::ObservableName::TimeHeadway)
    {
        return Err(src.at(
            d,
            "run.detectors",
            "only a panel with figure.observable = \"time_headway\" has detectors; remove the key",
        ));
    }
    let model = raw.model.as_ref();
    let kind = model.and_then(|m| m.kind).unwrap_or(ModelKind::Nasch);
    let vmax = model.and_then(|m| m.vmax.as_ref());
    let p = model.and_then(|m| m.p.as_ref());
    let p0 = model.and_then(|m| m.p0.as_ref());
    if let Some(v) = p0.filter(|_| !kind.has_p0()) {
        return Err(src.at(v, "model.p0", P0_ONLY_VDR));
    }
    let boundary = model
        .and_then(|m| m.boundary.as_ref())
        .map_or(BoundaryName::Ring, |b| *b.get_ref());
    let entry_exit = |v: Option<&Spanned<f64>>, key: &str| match v {
        Some(v) if boundary == BoundaryName::Ring => Err(src.at(
            v,
            format!("model.{key}"),
            format!("{key} is an open road's; set model.boundary = \"open\" or remove the key"),
        )),
        Some(v) => check_probability(src, v, &format!("model.{key}")).map(Some),
        None => Ok(None),
    };
    let alpha = entry_exit(model.and_then(|m| m.alpha.as_ref()), "alpha")?;
    let beta = entry_exit(model.and_then(|m| m.beta.as_ref()), "beta")?;
    let defaults = Defaults {
        kind,
        vmax: vmax.map(|v| check_vmax(src, v, "model.vmax")).transpose()?,
        p: p.map(|v| check_p(src, v, "model.p")).transpose()?,
        p0: p0.map(|v| check_p0(src, v, "model.p0")).transpose()?,
        initial: raw
            .run
            .as_ref()
            .and_then(|r| r.initial.as_ref())
            .map_or(InitialName::Random, |v| *v.get_ref()),
        boundary,
        alpha,
        beta,
        length: run.length,
        warmup: run.warmup,
        steps: run.steps,
        sample_every: run.sample_every,
    };
    if kind == ModelKind::Asep {
        if let Some(v) = vmax {
            return Err(src.at(
                v,
                "model.vmax",
                "the ASEP has no vmax (its speeds are 0 or 1); remove the key",
            ));
        }
        if let Some(v) = p {
            return Err(src.at(
                v,
                "model.p",
                "the ASEP has no braking probability; remove the key",
            ));
        }
    }
    Ok((defaults, run))
}

fn run_section(src: &ConfigText, r: &RawRun) -> Result<RunConfig, ConfigError> {
    let positive = |v: &Option<Spanned<u64>>, name: &str, default: u64| match v {
        None => Ok(default),
        Some(s) if *s.get_ref() == 0 => Err(src.at(s, format!("run.{name}"), "must be at least 1")),
        Some(s) => Ok(*s.get_ref()),
    };
    let run = RunConfig {
        length: positive(&r.length, "length", 10_000)?,
        warmup: r.warmup.as_ref().map_or(10_000, |s| *s.get_ref()),
        steps: positive(&r.steps, "steps", 100_000)?,
        sample_every: positive(&r.sample_every, "sample_every", 10)?,
        replicas: positive(&r.replicas, "replicas", 8)?,
        seed: r.seed.unwrap_or(1997),
        detectors: r.detectors.as_ref().map(|d| *d.get_ref()),
    };
    if let Some(d) = r.detectors.as_ref().filter(|d| *d.get_ref() == 0) {
        return Err(src.at(
            d,
            "run.detectors",
            "the detector set is empty: give at least 1 detector (or leave the key out for one \
             on every bond)",
        ));
    }
    if let Some(l) = &r.length {
        check_length(src, l, "run.length")?;
    }
    if let Some(v) = r.replicas.as_ref().filter(|_| run.replicas < 2) {
        return Err(src.at(
            v,
            "run.replicas",
            "at least 2 replicas are needed: error bars are estimated from them",
        ));
    }
    if let Some(v) = r
        .replicas
        .as_ref()
        .filter(|_| run.replicas > u32::MAX as u64)
    {
        return Err(src.at(
            v,
            "run.replicas",
            format!("at most {} replicas (one random stream each)", u32::MAX),
        ));
    }
    if run.steps < run.sample_every {
        let at = r.steps.as_ref().or(r.sample_every.as_ref());
        return Err(src.error(
            at.map(|s| s.span().start),
            "run.steps",
            format!(
                "steps ({}) must be at least sample_every ({}) so that there is a sample",
                run.steps, run.sample_every
            ),
        ));
    }
    if run.warmup.checked_add(run.steps).is_none() {
        return Err(src.error(
            r.warmup.as_ref().map(|s| s.span().start),
            "run.warmup",
            "warmup + steps must fit in 64 bits",
        ));
    }
    Ok(run)
}
