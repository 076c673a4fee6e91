//! Titles and legend labels that follow the model: generated from the parameters a panel runs
//! with, so that a copied and edited config never states parameters it was not run with.
//!
//! A `figure.title` may use these placeholders:
//!
//! | placeholder | value |
//! |---|---|
//! | `{observable}` | `Distance-headway distribution`, `Distance between jams`, `Speed distribution`; for a sweep `Fundamental diagram` or `Coexistence of free flow and jams` |
//! | `{model}` | `NS model`, `VDR model` or `ASEP` (`model.kind`) |
//! | `{vmax}` | `model.vmax`; without it, the distinct `vmax` of the series (`2, 3`) |
//! | `{p}` | `model.p`; without it, the distinct `p` of the series |
//! | `{p0}` | `model.p0` (slow-to-start model only); without it, the distinct `p0` of the series |
//!
//! `{{` and `}}` stand for literal braces. A placeholder with no value (`{p}` for the ASEP) or an
//! unknown one is a config error. Without `figure.title` the title is
//! `{observable}, {model}, vmax = {vmax}, p = {p}, p0 = {p0}` (the parts that have a value).
//!
//! A series without `label` is labelled `c = <density>`, followed in brackets by what it sets
//! differently from `[model]`/`[run]` (kind, `vmax`, `p`, `p0`, its start, `L`) and its source
//! (`mean field`, `2-cluster`; `ASEP MC` for ASEP Monte Carlo beside theory curves).

use super::models::ModelKind;
use super::raw::RawSeries;
use super::run::Defaults;
use super::span::{ConfigError, ConfigText};
use super::ModelColumns;
use super::{Series, SeriesSource};
use toml::Spanned;

/// The placeholders a title may use.
pub const PLACEHOLDERS: [&str; 5] = ["observable", "model", "vmax", "p", "p0"];

/// The panel's title: `figure.title` with its placeholders filled in, or the generated one.
pub(super) fn panel_title(
    src: &ConfigText,
    given: Option<&Spanned<String>>,
    what: &'static str,
    defaults: &Defaults,
    series: &[Series],
) -> Result<String, ConfigError> {
    let values = Values::of(what, defaults, series);
    let Some(t) = given else {
        return Ok(values.default_title());
    };
    fill(t.get_ref(), &|name| values.get(name))
        .map_err(|why| src.at(t, "figure.title", why.to_string()))
}

/// What each placeholder stands for in one panel (`None`: no value).
struct Values {
    observable: &'static str,
    kind: ModelKind,
    vmax: Option<String>,
    p: Option<String>,
    p0: Option<String>,
}

impl Values {
    fn of(what: &'static str, d: &Defaults, series: &[Series]) -> Values {
        // Series whose vmax and p the numbers depend on: Monte Carlo NaSch runs and 2-cluster
        // curves (Eq. 2 depends on neither).
        let relevant: Vec<(u32, Option<f64>)> = series
            .iter()
            .filter(|s| match &s.source {
                SeriesSource::MonteCarlo(m) => m.model.kind().has_vmax_and_p(),
                SeriesSource::Theory(t) => t.theory != super::TheoryName::MeanField,
            })
            .map(|s| {
                let ModelColumns { vmax, p, .. } = s.model_columns();
                (vmax, p)
            })
            .collect();
        let distinct = |xs: Vec<String>| {
            let mut seen: Vec<String> = Vec::new();
            for x in xs {
                if !seen.contains(&x) {
                    seen.push(x);
                }
            }
            (!seen.is_empty()).then(|| seen.join(", "))
        };
        let nasch = d.kind.has_vmax_and_p();
        let p0 = d.p0.map(|p| p.to_string()).or_else(|| {
            distinct(
                series
                    .iter()
                    .filter_map(|s| s.mc()?.model.p0().map(|p| p.to_string()))
                    .collect(),
            )
        });
        let vmax = d
            .vmax
            .map(|v| v.to_string())
            .or_else(|| distinct(relevant.iter().map(|(v, _)| v.to_string()).collect()));
        let p = d.p.map(|p| p.to_string()).or_else(|| {
            distinct(
                relevant
                    .iter()
                    .filter_map(|(_, p)| p.map(|p| p.to_string()))
                    .collect(),
            )
        });
        Values {
            observable: what,
            kind: d.kind,
            vmax: vmax.filter(|_| nasch),
            p: p.filter(|_| nasch),
            p0: p0.filter(|_| d.kind.has_p0()),
        }
    }

    fn get(&self, name: &str) -> Result<String, BadTitle> {
        let missing = |what: &'static str| BadTitle::NoValue {
            name: name.to_string(),
            what,
            kind: self.kind,
        };
        match name {
            "observable" => Ok(self.observable.to_string()),
            "model" => Ok(self.kind.title().to_string()),
            "vmax" => self.vmax.clone().ok_or_else(|| missing("vmax")),
            "p" => self.p.clone().ok_or_else(|| missing("braking probability")),
            "p0" => self
                .p0
                .clone()
                .ok_or_else(|| missing("braking probability at rest")),
            _ => Err(BadTitle::Unknown(name.to_string())),
        }
    }

    fn default_title(&self) -> String {
        let mut t = format!("{}, {}", self.observable, self.kind.title());
        if let Some(v) = &self.vmax {
            t += &format!(", vmax = {v}");
        }
        if let Some(p) = &self.p {
            t += &format!(", p = {p}");
        }
        if let Some(p0) = &self.p0 {
            t += &format!(", p0 = {p0}");
        }
        t
    }
}

/// Why a `figure.title` cannot be filled in.
#[derive(Debug)]
pub enum BadTitle {
    /// A `}` that closes nothing.
    LoneClose,
    /// A `{` that is never closed.
    Unclosed,
    /// A placeholder that is not one of [`PLACEHOLDERS`].
    Unknown(String),
    /// A placeholder the panel's model has no value for.
    NoValue {
        /// The placeholder.
        name: String,
        /// What it stands for.
        what: &'static str,
        /// The panel's model.
        kind: ModelKind,
    },
}

impl std::fmt::Display for BadTitle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BadTitle::LoneClose => write!(f, "a lone `}}`: write `}}}}` for a literal brace"),
            BadTitle::Unclosed => write!(
                f,
                "a `{{` without its `}}`: write `{{{{` for a literal brace"
            ),
            BadTitle::Unknown(name) => write!(
                f,
                "unknown placeholder {{{name}}}: a title may use {}; write {{{{ and }}}} for \
                 literal braces",
                PLACEHOLDERS.map(|p| format!("{{{p}}}")).join(", ")
            ),
            BadTitle::NoValue { name, what, kind } if !kind.has_vmax_and_p() => write!(
                f,
                "{{{name}}} has no value: the {} has no {what}",
                kind.title()
            ),
            BadTitle::NoValue { name, what, kind } if name == "p0" && !kind.has_p0() => write!(
                f,
                "{{p0}} has no value: only the slow-to-start model (kind = \"vdr\") has {what}"
            ),
            BadTitle::NoValue { name, .. } => write!(
                f,
                "{{{name}}} has no value: set model.{name} (or {name} in every series)"
            ),
        }
    }
}

/// `template` with every `{name}` replaced by `value(name)`; `{{` and `}}` are literal braces.
pub fn fill(
    template: &str,
    value: &dyn Fn(&str) -> Result<String, BadTitle>,
) -> Result<String, BadTitle> {
    let mut out = String::new();
    let mut rest = template;
    while let Some(i) = rest.find(['{', '}']) {
        out += &rest[..i];
        let tail = &rest[i..];
        if tail.starts_with("{{") || tail.starts_with("}}") {
            out.push(tail.as_bytes()[0] as char);
            rest = &tail[2..];
        } else if tail.starts_with('}') {
            return Err(BadTitle::LoneClose);
        } else {
            let end = tail.find('}').ok_or(BadTitle::Unclosed)?;
            out += &value(&tail[1..end])?;
            rest = &tail[end + 1..];
        }
    }
    out += rest;
    Ok(out)
}

/// The label of a series without `label`; `panel_has_theory`, `beside_lanes`: whether some
/// series of its panel is a theory curve, and whether some sets several lanes.
pub(super) fn default_label(
    r: &RawSeries,
    source: &SeriesSource,
    kind: ModelKind,
    (panel_has_theory, beside_lanes): (bool, bool),
) -> String {
    let mut tags = Vec::new();
    let ModelColumns { vmax, p, .. } = source.model_columns();
    let source_tag = match source {
        SeriesSource::MonteCarlo(_) if kind == ModelKind::Asep && panel_has_theory => {
            Some("ASEP MC".to_string())
        }
        SeriesSource::MonteCarlo(_) => None,
        SeriesSource::Theory(t) => Some(t.label()),
    };
    if r.kind.is_some() && source_tag.as_deref() != Some("ASEP MC") {
        tags.push(kind.title().to_string());
    }
    if r.vmax.is_some() {
        tags.push(format!("vmax = {vmax}"));
    }
    if let (Some(_), Some(p)) = (&r.p, p) {
        tags.push(format!("p = {p}"));
    }
    let (p0, initial) = source.start_columns();
    if let (Some(_), Some(p0)) = (&r.p0, p0) {
        tags.push(format!("p0 = {p0}"));
    }
    if r.initial.is_some() {
        tags.push(format!("{} start", initial.as_str()));
    }
    if let Some(l) = &r.length {
        tags.push(format!("L = {}", l.get_ref()));
    }
    tags.extend(source_tag);
    if let Some(w) = &r.window {
        tags.push(w.get_ref().clone());
    }
    if r.homogeneous.as_ref().is_some_and(|h| *h.get_ref()) {
        tags.push("no zone".to_string());
    }
    if let SeriesSource::MonteCarlo(m) = source {
        if !m.zone.is_none() {
            tags.push(m.zone.tag());
        }
        // Lanes the series sets itself (the panel's own, from [model], go in the title).
        if (r.lanes.is_some() || r.p_change.is_some() || r.lane_rule.is_some()) && !m.lanes.is_one()
        {
            tags.push(m.lanes.tag());
        } else if beside_lanes && m.lanes.is_one() {
            tags.push("1 lane".to_string());
        }
        if let Some(k) = m.lane {
            tags.push(format!("lane {}", k + 1));
        }
        // Slow vehicles the series sets itself, and the kind it shows.
        if let Some(slow) = m.slow.filter(|_| r.slow_fraction.is_some()) {
            tags.push(slow.tag());
        }
        if let Some(k) = m.kind_shown {
            tags.push(format!("{} vehicles", k.as_str()));
        }
    }
    let head = match (&r.density, source.open()) {
        (_, Some((alpha, beta))) => format!("α = {alpha}, β = {beta}"),
        (Some(c), None) => format!("c = {}", c.get_ref()),
        (None, None) => "c = ?".to_string(),
    };
    if tags.is_empty() {
        head
    } else {
        format!("{head} ({})", tags.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::{fill, BadTitle};

    #[test]
    fn placeholders_fill_and_braces_escape() {
        let v = |n: &str| match n {
            "p" => Ok("0.25".to_string()),
            _ => Err(BadTitle::Unknown(n.to_string())),
        };
        assert_eq!(fill("p = {p}, {{set}}", &v).unwrap(), "p = 0.25, {set}");
        assert_eq!(fill("no placeholders", &v).unwrap(), "no placeholders");
        let unknown = fill("{q}", &v).unwrap_err().to_string();
        assert!(unknown.contains("unknown placeholder {q}"));
        assert!(fill("open {p", &v).is_err());
        assert!(fill("close }", &v).is_err());
    }
}
