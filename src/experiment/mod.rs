//! Experiments: manifests in, a plan of runs, runs executed and written as CSV.

pub mod anytime;
pub mod atomic;
pub mod design;
pub mod external;
pub mod folder;
pub mod manifest;
pub mod merge;
pub mod plan;
pub mod provenance;
pub mod records;
mod repair;
pub mod report_settings;
pub mod runner;
pub mod solvers;
