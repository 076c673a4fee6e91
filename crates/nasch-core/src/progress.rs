//! How a run tells its caller the steps it has done, and learns whether to go on.

/// Tells a run's `progress` the steps done, about every 2^20 car-updates, and asks it whether to
/// go on.
pub(crate) struct Reporter {
    every: u64,
    unreported: u64,
}

impl Reporter {
    /// For a run of `work_per_step` car-updates per step.
    pub fn new(work_per_step: u64) -> Reporter {
        Reporter {
            every: (1u64 << 20).div_ceil(work_per_step.max(1)).max(1),
            unreported: 0,
        }
    }

    /// One step done; `false` if `progress` asks the run to stop.
    pub fn step(&mut self, progress: &mut dyn FnMut(u64) -> bool) -> bool {
        self.unreported += 1;
        if self.unreported < self.every {
            return true;
        }
        self.unreported = 0;
        progress(self.every)
    }

    /// The steps not reported yet, at the end of the run.
    pub fn finish(self, progress: &mut dyn FnMut(u64) -> bool) {
        if self.unreported > 0 {
            progress(self.unreported);
        }
    }
}
