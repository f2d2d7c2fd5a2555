//! What a fast-loop run with the standard observers found, as the outputs report it.

pub mod dynamics_summary;
