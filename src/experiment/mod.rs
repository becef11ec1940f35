//! Experiments: manifests in, a plan of runs, runs executed and written as CSV.

pub mod manifest;
