//! steerbench: a benchmarking harness for the optimal synthesis of steering linkages in natural
//! coordinates — the central-bellcrank six-bar of Romero-Núñez & Tuiran-Villalba (DYNA 85(207),
//! 2018, doi:10.15446/dyna.v85n207.71619), the Ackermann four-bar and the rack and pinion.
//!
//! Data flows one way: manifest -> plan of runs -> solver runs -> CSV -> statistics -> tables and
//! figures. Each layer knows only the one before it:
//!
//! - [`model`]: the mechanisms behind one abstraction ([`model::Mechanism`],
//!   [`model::Linkage`]), the objective of eqs. 12–17 with exact derivatives, the metrics of
//!   eq. 31; knows nothing of solvers or files.
//! - [`solve`]: the solvers and chains behind one interface ([`solve::Solver`]), every
//!   evaluation counted by one [`solve::Evaluator`]; know nothing of files.
//! - [`experiment`]: manifests, the plan and its seeds, the runner (crash-safe, resumable,
//!   shardable), the CSV records, provenance, and the runs of solvers outside the crate
//!   ([`experiment::external`], which the Python package in `python/` wraps).
//! - [`report`]: reads only a results folder's files: statistics, tables, figures, `compare`
//!   and the IOHprofiler export.
//!
//! - [`cli`]: the `steerbench` command over all of them, callable from a program that registers
//!   mechanisms of its own.
//!
//! The conventions, the manifest reference and the CSV contract are in the repository's `docs/`.

pub mod certify;
pub mod cli;
pub mod experiment;
pub mod model;
pub mod report;
pub mod solve;
