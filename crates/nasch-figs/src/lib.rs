//! nasch-figs
