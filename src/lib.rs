//! steerbench: a benchmarking harness for the optimal synthesis of a six-bar steering linkage
//! formulated in natural coordinates (Romero-Núñez & Tuiran-Villalba, DYNA 85(207), 2018).
//!
//! Data flows one way: manifest -> plan of runs -> solver runs -> CSV -> statistics -> tables and
//! figures. [`model`] is the mechanism and its objective.

pub mod experiment;
pub mod model;
pub mod report;
pub mod solve;
