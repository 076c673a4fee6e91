//! How a run tells its caller how far it has got. The library never prints: a command line
//! draws a bar from these calls, the Python package its own, a test nothing ([`Silent`]).

/// The receiver of a run's progress, in car-updates. Called from the worker threads.
pub trait Progress: Sync {
    /// The work of panel `id` begins: `total` car-updates (an open road's is a guess).
    fn start(&self, id: &str, total: u64) {
        let _ = (id, total);
    }

    /// `n` more car-updates are done.
    fn advance(&self, n: u64);

    /// The panel's work has ended: done, failed or stopped.
    fn finish(&self) {}
}

/// Progress nobody watches.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {
    fn advance(&self, _: u64) {}
}
