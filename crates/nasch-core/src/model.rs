//! Which dynamics a run uses.

/// The update rule of a run (§2.1 and §2.2 of the paper).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Model {
    /// Nagel–Schreckenberg: parallel update, speeds `0..=vmax`, random braking probability `p`.
    Nasch { vmax: u32, p: f64 },
    /// Asymmetric simple exclusion process, random-sequential update; effective `vmax = 1`.
    Asep,
}

impl Model {
    /// The largest speed a vehicle can have (1 for the ASEP).
    pub fn vmax(&self) -> u32 {
        match *self {
            Model::Nasch { vmax, .. } => vmax,
            Model::Asep => 1,
        }
    }
}
