//! Writers only: the files a run leaves for people and other programs. Each writer is a sink
//! ([`crate::dynamics::observe::Sink`]) fed by the fast loop, or takes the outer loop's epoch
//! records; nothing here decides anything about the run, and nothing below this module
//! imports it.
//!
//! - [`frames`]: the per-sample messages (one type per channel) the writers share;
//! - [`mcap`]: `run.mcap`; [`rerun`]: `run.rrd` (its default layout in [`rerun_blueprint`]);
//!   [`plots`]: the PNG plots;
//! - [`recorder`]: the one sink that feeds all three; [`progress`]: the progress bars;
//! - [`sweep_plots`]: a sweep's plots (a metric against an axis, heat maps over two).

pub mod frames;
pub mod mcap;
pub mod plots;
pub mod progress;
pub mod recorder;
pub mod rerun;
pub mod rerun_blueprint;
pub mod sweep_plots;
