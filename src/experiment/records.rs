//! The rows of `runs.csv` and `trace.csv` (SPEC §6): tidy, one observation per row, columns named
//! so that pandas and R read them as they are.

use std::fs;
use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::model::Status;

/// One row of `runs.csv`: a finished run and the metrics of its best design. The columns SPEC §6
/// names come first, in its order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Solver label (the manifest's `name`).
    pub solver: String,
    /// Configuration sign `t1`.
    pub t1: i8,
    /// Configuration sign `t2`.
    pub t2: i8,
    /// Configuration sign `t3`.
    pub t3: i8,
    /// Replicate number, from 0.
    pub replicate: u64,
    /// The run's seed.
    pub seed: u64,
    /// Objective evaluations used, exactly.
    pub evaluations: u64,
    /// Wall time of the solver (milliseconds); the only column that differs between repeats.
    pub wall_ms: f64,
    /// Best objective `F`.
    pub objective: f64,
    /// Max structural error over the left-turn sweep (degrees).
    pub max_err_deg: f64,
    /// RMS structural error over the left-turn sweep (degrees).
    pub rms_err_deg: f64,
    /// Max structural error over the right-turn sweep (degrees).
    pub max_err_right_deg: f64,
    /// Smallest transmission angle over the left-turn sweep (degrees).
    pub min_transmission_deg: f64,
    /// Every left-turn sweep point closes.
    pub assembles: bool,
    /// Design variable `a` (cm).
    pub a: f64,
    /// Design variable `b` (cm).
    pub b: f64,
    /// Design variable `c` (cm).
    pub c: f64,
    /// Design variable `d` (cm).
    pub d: f64,
    /// Design variable `e` (cm).
    pub e: f64,
    /// Design variable `beta` (degrees).
    pub beta: f64,
    /// `ok`, `flipped` or `unassembled`.
    pub status: Status,
    /// Position of the run in the plan.
    pub run: usize,
    /// Solver kind (`ga`, `nelder_mead`, `pso`, `sqp`, `chain`).
    pub kind: String,
    /// Why the solver stopped (`budget`, `converged`).
    pub stop: String,
    /// Penalty `P` at the precision points (eq. 13, without `kappa`).
    pub penalty: f64,
    /// `delta_i` of the left-turn maximum (degrees).
    pub worst_inner_deg: f64,
    /// RMS structural error over the right-turn sweep (degrees).
    pub rms_err_right_deg: f64,
    /// The right wheel's largest inner angle reached (degrees).
    pub right_reach_deg: f64,
    /// The linkage locks before the right wheel reaches full lock.
    pub right_locks: bool,
    /// Smallest transmission angle over the right-turn sweep (degrees).
    pub min_transmission_right_deg: f64,
    /// `delta_o` straight ahead (degrees).
    pub straight_outer_deg: f64,
    /// What the solver minimized: `least_squares` (`F`) or `minimax` (the dense-sweep max error,
    /// SPEC §7); a chain is labelled by its last stage. Empty when read from a file written
    /// before the column existed.
    #[serde(default)]
    pub objective_kind: String,
    /// A minimax result's certificate gap (degrees; empty otherwise): the dense-sweep maximum
    /// minus the model maximum of the last QP at the result.
    #[serde(default)]
    pub minimax_gap_deg: Option<f64>,
    /// A minimax result's active extrema on the dense sweep (empty otherwise).
    #[serde(default)]
    pub minimax_active_extrema: Option<usize>,
}

/// One row of `trace.csv`: the best so far of a run at an evaluation count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceRecord {
    /// Solver label.
    pub solver: String,
    /// Configuration sign `t1`.
    pub t1: i8,
    /// Configuration sign `t2`.
    pub t2: i8,
    /// Configuration sign `t3`.
    pub t3: i8,
    /// Replicate number.
    pub replicate: u64,
    /// Evaluations used when this best was found (the run's total on its final row).
    pub evaluations: u64,
    /// Best objective so far.
    pub objective: f64,
    /// Max structural error of that best design over the left-turn sweep (degrees).
    pub max_err_deg: f64,
    /// Position of the run in the plan.
    pub run: usize,
}

/// Writes rows as CSV with a header to `path` atomically: a temporary file in the same folder,
/// flushed and synced, then renamed over `path`. A reader sees the old file or the whole new one.
pub fn write_atomic<T: Table>(path: &Path, rows: &[T]) -> std::io::Result<()> {
    let mut bytes = Vec::new();
    {
        let mut writer = csv::Writer::from_writer(&mut bytes);
        for row in rows {
            writer.serialize(row).map_err(std::io::Error::other)?;
        }
        writer.flush()?;
    }
    if rows.is_empty() {
        // csv writes no header without a row; an empty table still gets its header.
        bytes = format!("{}\n", T::HEADER).into_bytes();
    }
    let tmp = path.with_extension("tmp");
    {
        let mut file = fs::File::create(&tmp)?;
        file.write_all(&bytes)?;
        file.sync_all()?;
    }
    fs::rename(&tmp, path)
}

/// Reads all rows of a CSV file.
pub fn read<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Vec<T>, String> {
    let mut reader =
        csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    reader
        .deserialize()
        .collect::<Result<Vec<T>, _>>()
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// A CSV table with a fixed header (written even when it has no rows).
pub trait Table: Serialize {
    /// The header line, as serde writes it for a row.
    const HEADER: &'static str;
}

impl Table for RunRecord {
    const HEADER: &'static str = "solver,t1,t2,t3,replicate,seed,evaluations,wall_ms,objective,\
max_err_deg,rms_err_deg,max_err_right_deg,min_transmission_deg,assembles,a,b,c,d,e,beta,status,\
run,kind,stop,penalty,worst_inner_deg,rms_err_right_deg,right_reach_deg,right_locks,\
min_transmission_right_deg,straight_outer_deg,objective_kind,minimax_gap_deg,minimax_active_extrema";
}

impl Table for TraceRecord {
    const HEADER: &'static str = "solver,t1,t2,t3,replicate,evaluations,objective,max_err_deg,run";
}
