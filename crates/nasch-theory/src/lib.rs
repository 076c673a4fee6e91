//! nasch-theory
