//! The models a series can run, each described once: its config word, what titles call it,
//! which parameters it has, and the engine's model for them. Adding a model is its rule in
//! `nasch-core` and one entry here.

use serde::{Deserialize, Serialize};

config_words! {
    /// `model.kind` / `series.kind`.
    pub enum ModelKind {
        /// The Nagel–Schreckenberg model.
        Nasch = "nasch",
        /// The slow-to-start NaSch model (velocity-dependent randomisation, `p0` at rest).
        Vdr = "vdr",
        /// The asymmetric simple exclusion process (random-sequential update).
        Asep = "asep",
    }
}

/// One model.
pub struct ModelInfo {
    /// Its config word.
    pub kind: ModelKind,
    /// What a title or legend calls it.
    pub title: &'static str,
    /// Whether it has a largest speed `vmax` and a braking probability `p`.
    pub vmax_and_p: bool,
    /// Whether it has a braking probability at rest, `p0`.
    pub p0: bool,
    /// The engine's model with `vmax`, `p` and `p0` (each read only where the model has it).
    pub engine: fn(u32, f64, f64) -> nasch_core::Model,
}

static NASCH: ModelInfo = ModelInfo {
    kind: ModelKind::Nasch,
    title: "NS model",
    vmax_and_p: true,
    p0: false,
    engine: |vmax, p, _| nasch_core::Model::Nasch { vmax, p },
};

static VDR: ModelInfo = ModelInfo {
    kind: ModelKind::Vdr,
    title: "VDR model",
    vmax_and_p: true,
    p0: true,
    engine: |vmax, p, p0| nasch_core::Model::Vdr { vmax, p, p0 },
};

static ASEP: ModelInfo = ModelInfo {
    kind: ModelKind::Asep,
    title: "ASEP",
    vmax_and_p: false,
    p0: false,
    engine: |_, _, _| nasch_core::Model::Asep,
};

impl ModelKind {
    /// Everything known of this model.
    pub fn info(self) -> &'static ModelInfo {
        match self {
            ModelKind::Nasch => &NASCH,
            ModelKind::Vdr => &VDR,
            ModelKind::Asep => &ASEP,
        }
    }

    /// What a title or legend calls the model.
    pub fn title(self) -> &'static str {
        self.info().title
    }

    /// Whether the model has `vmax` and `p` (NaSch and its slow-to-start variant).
    pub fn has_vmax_and_p(self) -> bool {
        self.info().vmax_and_p
    }

    /// Whether the model has a braking probability at rest, `p0`.
    pub fn has_p0(self) -> bool {
        self.info().p0
    }
}

/// A model with every parameter it needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelSpec {
    kind: ModelKind,
    vmax: u32,
    p: f64,
    p0: f64,
}

impl ModelSpec {
    /// `kind` with `vmax`, `p` and `p0` (`p0` defaults to `p`); `None` if the model needs a
    /// `p` and has none.
    pub fn new(kind: ModelKind, vmax: u32, p: Option<f64>, p0: Option<f64>) -> Option<ModelSpec> {
        let info = kind.info();
        let p = match p {
            Some(p) => p,
            None if info.vmax_and_p => return None,
            None => 0.0,
        };
        Some(ModelSpec {
            kind,
            vmax: if info.vmax_and_p { vmax } else { 1 },
            p: if info.vmax_and_p { p } else { 0.0 },
            p0: if info.p0 { p0.unwrap_or(p) } else { 0.0 },
        })
    }

    /// The engine's model.
    pub fn engine(self) -> nasch_core::Model {
        (self.kind.info().engine)(self.vmax, self.p, self.p0)
    }

    /// The model's config word.
    pub fn kind(self) -> ModelKind {
        self.kind
    }

    /// Braking probability of a vehicle at rest, where the model has one.
    pub fn p0(self) -> Option<f64> {
        self.kind.has_p0().then_some(self.p0)
    }

    /// Largest speed (1 for the ASEP).
    pub fn vmax(self) -> u32 {
        self.engine().vmax()
    }

    /// Braking probability, where the model has one.
    pub fn p(self) -> Option<f64> {
        self.kind.has_vmax_and_p().then_some(self.p)
    }
}

// The panel JSON (its fingerprint) writes a model as `{"kind": …}` with the parameters it has.
impl Serialize for ModelSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let info = self.kind.info();
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("kind", self.kind.as_str())?;
        if info.vmax_and_p {
            m.serialize_entry("vmax", &self.vmax)?;
            m.serialize_entry("p", &self.p)?;
        }
        if info.p0 {
            m.serialize_entry("p0", &self.p0)?;
        }
        m.end()
    }
}
