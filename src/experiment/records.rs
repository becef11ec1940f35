//! The rows of `runs.csv`, `trace.csv` (docs/results-folder.md) and `anytime.csv` (see [`super::anytime`]): tidy, one observation per row, columns named
//! so that pandas and R read them as they are.
//!
//! A swept experiment (docs/objective.md) appends one column per swept field, named by its dotted path, after
//! every column of the row type: the row types stay plain serde structs whose fixed columns can
//! grow, and the sweep values travel beside them ([`write_atomic_with`], [`read_with`]). Readers
//! that do not know the sweep read the fixed columns as before (serde ignores the extra ones).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{atomic, manifest};
use crate::model::tolerance::ToleranceReport;
use crate::model::{Configuration, Design, Mechanism, Status, Turns};

/// One row of `runs.csv`: a finished run and the metrics of its best design. The columns docs/results-folder.md
/// names come first, in its order. The tolerance columns name the built dimensions as
/// docs/tolerance.md spells them (`a_L`, `B_x`), hence the capitals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[allow(non_snake_case)]
pub struct RunRecord {
    /// Solver label (the manifest's `name`).
    pub solver: String,
    /// Configuration sign `t1`.
    pub t1: i8,
    /// Configuration sign `t2` (empty for a mechanism with one sign).
    pub t2: Option<i8>,
    /// Configuration sign `t3` (empty for a mechanism with fewer than three).
    pub t3: Option<i8>,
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
    /// Max structural error over the sweeps of the turning directions the objective includes
    /// (degrees; the worse of `max_err_left_deg` and `max_err_right_deg` with `turns = "both"`).
    pub max_err_deg: f64,
    /// RMS structural error over the left-turn sweep (degrees).
    pub rms_err_deg: f64,
    /// Max structural error over the left-turn sweep (degrees). Empty in a folder written before
    /// `max_err_deg` covered the objective's turns, where `max_err_deg` was the left turn's
    /// ([`RunRecord::upgrade_turns`]).
    #[serde(default)]
    pub max_err_left_deg: Option<f64>,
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
    /// Design variable `c` (cm; empty outside the six-bar).
    pub c: Option<f64>,
    /// Design variable `d` (cm; empty outside the six-bar).
    pub d: Option<f64>,
    /// Design variable `e` (cm; empty outside the six-bar).
    pub e: Option<f64>,
    /// Design variable `beta` (degrees).
    pub beta: f64,
    /// `ok`, `below_floor`, `flipped` or `unassembled`.
    pub status: Status,
    /// Position of the run in the plan.
    pub run: usize,
    /// Solver kind (one of `manifest::SOLVER_KINDS`).
    pub kind: String,
    /// Why the solver stopped: `budget`, `converged`, or for a Python solver `returned` (before its
    /// budget) or `error: <exception>` (it raised; the result is its best design so far).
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
    /// docs/objective.md); a chain is labelled by its last stage. Empty when read from a file written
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
    /// The mechanism (docs/model.md); `six_bar` when read from a file written before the column
    /// existed.
    #[serde(default)]
    pub mechanism: Mechanism,
    /// Design variable `r`, the rack length (cm; empty outside the rack and pinion).
    #[serde(default)]
    pub r: Option<f64>,
    /// Design variable `h`, the rack height (cm; empty outside the rack and pinion).
    #[serde(default)]
    pub h: Option<f64>,
    /// `M` of the nominal built linkage after the adjustment (degrees; empty without a
    /// `[tolerance]` table, as every `tol_` and `sensitivity_` column): docs/tolerance.md.
    #[serde(default)]
    pub tol_nominal_err_deg: Option<f64>,
    /// The largest `M` found over the tolerance box (degrees).
    #[serde(default)]
    pub tol_worst_err_deg: Option<f64>,
    /// A Monte Carlo sample beat the vertex search and the climb.
    #[serde(default)]
    pub tol_search_beaten: Option<bool>,
    /// The first-order bound of the near-active extrema (degrees).
    #[serde(default)]
    pub tol_bound_err_deg: Option<f64>,
    /// Median `M` over the Monte Carlo samples (degrees).
    #[serde(default)]
    pub tol_p50_err_deg: Option<f64>,
    /// 95th percentile of `M` over the samples (degrees).
    #[serde(default)]
    pub tol_p95_err_deg: Option<f64>,
    /// Fraction of the samples that stay `ok`.
    #[serde(default)]
    pub tol_ok_fraction: Option<f64>,
    /// Built linkages the analysis evaluated (outside the run's budget).
    #[serde(default)]
    pub tol_evaluations: Option<u64>,
    /// Wall time of the analysis (milliseconds; like `wall_ms`, differs between repeats).
    #[serde(default)]
    pub tol_ms: Option<f64>,
    /// `dM/da_L` (deg per cm; empty where the mechanism has no `a_L`).
    #[serde(default)]
    pub sensitivity_a_L: Option<f64>,
    /// `dM/da_R` (deg per cm; empty where the mechanism has no `a_R`).
    #[serde(default)]
    pub sensitivity_a_R: Option<f64>,
    /// `dM/db` (deg per cm; empty where the mechanism has no `b`).
    #[serde(default)]
    pub sensitivity_b: Option<f64>,
    /// `dM/db_L` (deg per cm; empty where the mechanism has no `b_L`).
    #[serde(default)]
    pub sensitivity_b_L: Option<f64>,
    /// `dM/db_R` (deg per cm; empty where the mechanism has no `b_R`).
    #[serde(default)]
    pub sensitivity_b_R: Option<f64>,
    /// `dM/dc_L` (deg per cm; empty where the mechanism has no `c_L`).
    #[serde(default)]
    pub sensitivity_c_L: Option<f64>,
    /// `dM/dc_R` (deg per cm; empty where the mechanism has no `c_R`).
    #[serde(default)]
    pub sensitivity_c_R: Option<f64>,
    /// `dM/dd` (deg per cm; empty where the mechanism has no `d`).
    #[serde(default)]
    pub sensitivity_d: Option<f64>,
    /// `dM/dB_x` (deg per cm; empty where the mechanism has no `B_x`).
    #[serde(default)]
    pub sensitivity_B_x: Option<f64>,
    /// `dM/dB_y` (deg per cm; empty where the mechanism has no `B_y`).
    #[serde(default)]
    pub sensitivity_B_y: Option<f64>,
    /// `dM/dr` (deg per cm; empty where the mechanism has no `r`).
    #[serde(default)]
    pub sensitivity_r: Option<f64>,
    /// `dM/dh` (deg per cm; empty where the mechanism has no `h`).
    #[serde(default)]
    pub sensitivity_h: Option<f64>,
    /// `dM/dbeta_L` (deg per degree; empty where the mechanism has no `beta_L`).
    #[serde(default)]
    pub sensitivity_beta_L: Option<f64>,
    /// `dM/dbeta_R` (deg per degree; empty where the mechanism has no `beta_R`).
    #[serde(default)]
    pub sensitivity_beta_R: Option<f64>,
    /// `a_L` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_a_L: Option<f64>,
    /// `a_R` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_a_R: Option<f64>,
    /// `b` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_b: Option<f64>,
    /// `b_L` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_b_L: Option<f64>,
    /// `b_R` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_b_R: Option<f64>,
    /// `c_L` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_c_L: Option<f64>,
    /// `c_R` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_c_R: Option<f64>,
    /// `d` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_d: Option<f64>,
    /// `B_x` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_B_x: Option<f64>,
    /// `B_y` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_B_y: Option<f64>,
    /// `r` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_r: Option<f64>,
    /// `h` of the built linkage that reaches `tol_worst_err_deg` (cm).
    #[serde(default)]
    pub tol_worst_h: Option<f64>,
    /// `beta_L` of the built linkage that reaches `tol_worst_err_deg` (degrees).
    #[serde(default)]
    pub tol_worst_beta_L: Option<f64>,
    /// `beta_R` of the built linkage that reaches `tol_worst_err_deg` (degrees).
    #[serde(default)]
    pub tol_worst_beta_R: Option<f64>,
    /// Under `alignment = "toe"` (docs/model.md#alignment): the adjustable tie rod's length as
    /// re-set at assembly (cm; the six-bar's and the rack's right tie rod, the four-bar's one tie
    /// rod, which its `b` also records); empty without alignment.
    #[serde(default)]
    pub aligned_tie_rod: Option<f64>,
    /// The free design variables of the result that lie on a bound of the search box (within
    /// 1e-9 of its width), `;`-separated (`a;d`): a result on a bound may want a wider box.
    /// Empty when none does (and in files written before the column).
    #[serde(default)]
    pub on_bounds: String,
}

impl RunRecord {
    /// Max structural error over the left-turn sweep (degrees), in a folder of any age (an old
    /// record's `max_err_deg` was the left turn's).
    pub fn left_err_deg(&self) -> f64 {
        self.max_err_left_deg.unwrap_or(self.max_err_deg)
    }

    /// Brings a record of a folder written before `max_err_deg` covered the objective's turns
    /// (its `max_err_left_deg` empty, its `max_err_deg` the left turn's) to today's columns:
    /// `max_err_left_deg` is the old `max_err_deg`, and with `turns = "both"` `max_err_deg` is the
    /// worse of both turns. Returns whether the record was such an old one whose `max_err_deg`
    /// changed, so that its folder's traces (left turns alone) can be flagged.
    pub fn upgrade_turns(&mut self, turns: Turns) -> bool {
        if self.max_err_left_deg.is_some() {
            return false;
        }
        self.max_err_left_deg = Some(self.max_err_deg);
        match turns {
            Turns::Left => false,
            Turns::Both => {
                self.max_err_deg = self.max_err_deg.max(self.max_err_right_deg);
                true
            }
        }
    }

    /// Fills the tolerance columns from the analysis of the run's design (`ms` its wall time).
    pub fn set_tolerance(&mut self, report: &ToleranceReport, ms: f64) {
        self.tol_nominal_err_deg = Some(report.nominal_err_deg);
        self.tol_worst_err_deg = Some(report.worst_err_deg);
        self.tol_search_beaten = Some(report.search_beaten);
        self.tol_bound_err_deg = Some(report.bound_err_deg);
        self.tol_p50_err_deg = Some(report.p50_err_deg);
        self.tol_p95_err_deg = Some(report.p95_err_deg);
        self.tol_ok_fraction = Some(report.ok_fraction);
        self.tol_evaluations = Some(report.evaluations as u64);
        self.tol_ms = Some(ms);
        fn slot<'a>(record: &'a mut RunRecord, name: &str) -> [&'a mut Option<f64>; 2] {
            match name {
                "a_L" => [&mut record.sensitivity_a_L, &mut record.tol_worst_a_L],
                "a_R" => [&mut record.sensitivity_a_R, &mut record.tol_worst_a_R],
                "b" => [&mut record.sensitivity_b, &mut record.tol_worst_b],
                "b_L" => [&mut record.sensitivity_b_L, &mut record.tol_worst_b_L],
                "b_R" => [&mut record.sensitivity_b_R, &mut record.tol_worst_b_R],
                "c_L" => [&mut record.sensitivity_c_L, &mut record.tol_worst_c_L],
                "c_R" => [&mut record.sensitivity_c_R, &mut record.tol_worst_c_R],
                "d" => [&mut record.sensitivity_d, &mut record.tol_worst_d],
                "B_x" => [&mut record.sensitivity_B_x, &mut record.tol_worst_B_x],
                "B_y" => [&mut record.sensitivity_B_y, &mut record.tol_worst_B_y],
                "r" => [&mut record.sensitivity_r, &mut record.tol_worst_r],
                "h" => [&mut record.sensitivity_h, &mut record.tol_worst_h],
                "beta_L" => [&mut record.sensitivity_beta_L, &mut record.tol_worst_beta_L],
                "beta_R" => [&mut record.sensitivity_beta_R, &mut record.tol_worst_beta_R],
                other => unreachable!("{other} is not a built dimension"),
            }
        }
        for (k, name) in report.dimensions.iter().enumerate() {
            let [sensitivity, worst] = slot(self, name);
            *sensitivity = Some(report.sensitivities[k]);
            *worst = Some(report.worst_point[k]);
        }
    }

    /// The run's configuration; `None` when its signs do not fit its mechanism.
    pub fn configuration(&self) -> Option<Configuration> {
        Configuration::from_columns(self.mechanism, [Some(self.t1), self.t2, self.t3])
    }

    /// The run's design as a union design vector (entries its mechanism does not have are 0).
    pub fn design(&self) -> Design {
        let some = |v: Option<f64>| v.unwrap_or(0.0);
        [
            self.a,
            self.b,
            some(self.c),
            some(self.d),
            some(self.e),
            self.beta,
            some(self.r),
            some(self.h),
        ]
    }
}

/// The design columns of a run: `a, b, beta` and, where the mechanism has them, `c, d, e, r, h`
/// (docs/model.md: a mechanism's unused columns are empty).
pub struct DesignColumns {
    /// `a`.
    pub a: f64,
    /// `b`.
    pub b: f64,
    /// `c`.
    pub c: Option<f64>,
    /// `d`.
    pub d: Option<f64>,
    /// `e`.
    pub e: Option<f64>,
    /// `beta`.
    pub beta: f64,
    /// `r`.
    pub r: Option<f64>,
    /// `h`.
    pub h: Option<f64>,
}

impl DesignColumns {
    /// The columns of `x` for `mechanism`.
    pub fn of(mechanism: Mechanism, x: &Design) -> DesignColumns {
        let has = |i: usize| mechanism.has_variable(i).then_some(x[i]);
        DesignColumns {
            a: x[0],
            b: x[1],
            c: has(2),
            d: has(3),
            e: has(4),
            beta: x[5],
            r: has(6),
            h: has(7),
        }
    }
}

/// The `t1, t2, t3` columns of a configuration (unused ones empty).
pub fn sign_columns(configuration: Configuration) -> (i8, Option<i8>, Option<i8>) {
    let [t1, t2, t3] = configuration.columns();
    (t1.expect("every configuration has a first sign"), t2, t3)
}

/// One row of `trace.csv`: the best so far of a run at an evaluation count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceRecord {
    /// Solver label.
    pub solver: String,
    /// Configuration sign `t1`.
    pub t1: i8,
    /// Configuration sign `t2` (empty for a mechanism with one sign).
    pub t2: Option<i8>,
    /// Configuration sign `t3` (empty for a mechanism with fewer than three).
    pub t3: Option<i8>,
    /// Replicate number.
    pub replicate: u64,
    /// Evaluations used when this best was found (the run's total on its final row).
    pub evaluations: u64,
    /// Best objective so far.
    pub objective: f64,
    /// Max structural error of that best design over the turning directions the objective
    /// includes (degrees; left turns alone in a folder written before it covered both,
    /// [`RunRecord::upgrade_turns`]).
    pub max_err_deg: f64,
    /// Position of the run in the plan.
    pub run: usize,
}

/// One row of `anytime.csv` (see [`super::anytime`] for what the rows mean): a hitting time of an
/// `F` target (`kind = target`) or the best-so-far design at a budget (`kind = budget`). Columns
/// that do not apply to a kind are empty. The rows of a run follow its plan position `run`, which
/// joins them to `runs.csv` (and to any columns appended there).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnytimeRecord {
    /// Solver label.
    pub solver: String,
    /// Configuration sign `t1`.
    pub t1: i8,
    /// Configuration sign `t2` (empty for a mechanism with one sign).
    pub t2: Option<i8>,
    /// Configuration sign `t3` (empty for a mechanism with fewer than three).
    pub t3: Option<i8>,
    /// Replicate number.
    pub replicate: u64,
    /// Position of the run in the plan.
    pub run: usize,
    /// `target` or `budget`.
    pub kind: String,
    /// The `F` target `10^(k/8)` (`target` rows).
    pub target_objective: Option<f64>,
    /// The budget in evaluations; the run's total on its last `budget` row (`budget` rows).
    pub budget: Option<u64>,
    /// `target`: the first evaluation count with best-so-far `F <= target_objective`; `budget`:
    /// the count at which the design of the row was found (the run's total on the last row).
    pub evaluations: u64,
    /// The best-so-far `F` at `evaluations` (the run's result on the last `budget` row).
    pub objective: f64,
    /// Dense-sweep max structural error of that design over the objective's turning directions
    /// (`budget` rows; degrees; left turns alone in a folder written before it covered both).
    pub max_err_deg: Option<f64>,
    /// Status of that design (`budget` rows).
    pub status: Option<Status>,
}

/// Writes rows as CSV with a header to `path` atomically ([`atomic::write`]): a reader sees the old
/// file or the whole new one.
pub fn write_atomic<T: Table>(path: &Path, rows: &[T]) -> std::io::Result<()> {
    write_atomic_with(path, rows, &[], &[])
}

/// [`write_atomic`] with the columns `names` appended after the row type's, row `i` holding
/// `values[i]` (one value per name).
pub fn write_atomic_with<T: Table>(
    path: &Path,
    rows: &[T],
    names: &[String],
    values: &[Vec<f64>],
) -> std::io::Result<()> {
    let bytes = append_columns(table_bytes(rows)?, names, values)?;
    atomic::write(path, &bytes)
}

/// The CSV text of `rows` with its header (the header alone when there are no rows).
fn table_bytes<T: Table>(rows: &[T]) -> std::io::Result<Vec<u8>> {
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
    Ok(bytes)
}

/// CSV text with the columns `names` appended to its header and `values[i]` to its row `i`.
fn append_columns(
    bytes: Vec<u8>,
    names: &[String],
    values: &[Vec<f64>],
) -> std::io::Result<Vec<u8>> {
    if names.is_empty() {
        return Ok(bytes);
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(bytes.as_slice());
    let mut out = Vec::new();
    // A swept field the row type holds already (`mechanism` in `runs.csv`) is not appended again:
    // readers find it by name either way.
    let mut append = vec![true; names.len()];
    {
        let mut writer = csv::Writer::from_writer(&mut out);
        for (i, record) in reader.byte_records().enumerate() {
            let mut record = record.map_err(std::io::Error::other)?;
            if i == 0 {
                for (name, append) in names.iter().zip(append.iter_mut()) {
                    *append = !record.iter().any(|h| h == name.as_bytes());
                    if *append {
                        record.push_field(name.as_bytes());
                    }
                }
            } else {
                let row = values.get(i - 1).filter(|row| row.len() == names.len());
                let row = row.ok_or_else(|| {
                    std::io::Error::other(format!("row {i} has no value for every swept column"))
                })?;
                for ((&value, name), _) in row.iter().zip(names).zip(&append).filter(|(_, a)| **a) {
                    record.push_field(manifest::swept_text(name, value).as_bytes());
                }
            }
            writer
                .write_byte_record(&record)
                .map_err(std::io::Error::other)?;
        }
        writer.flush()?;
    }
    Ok(out)
}

/// Reads all rows of a CSV file with the values of the columns `names` (in that order) beside
/// each; a missing or non-numeric column is an error naming the file. A line that does not read
/// (a cut or corrupted copy: too few fields, a bad value, no end of line on the last) is an error
/// naming the file and the line, and, for a table of a results folder, how to recover
/// ([`damaged_line`]).
pub fn read_with<T: for<'de> Deserialize<'de>>(
    path: &Path,
    names: &[String],
) -> Result<Vec<(T, Vec<f64>)>, String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let bytes = std::fs::read(path).map_err(|e| fail(&e))?;
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let headers = reader.headers().map_err(|e| csv_failure(path, &e))?.clone();
    let columns = names
        .iter()
        .map(|name| {
            headers
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| fail(&format!("no column `{name}` for the swept field")))
        })
        .collect::<Result<Vec<usize>, String>>()?;
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| csv_failure(path, &e))?;
        let line = record.position().map_or(0, csv::Position::line);
        let row: T = record
            .deserialize(Some(&headers))
            .map_err(|e| csv_failure(path, &e))?;
        let values = columns
            .iter()
            .zip(names)
            .map(|(&c, name)| {
                manifest::swept_value(name, &record[c]).ok_or_else(|| {
                    damaged_line(
                        path,
                        line,
                        &format!("`{name}` = {:?} is not a number", &record[c]),
                    )
                })
            })
            .collect::<Result<Vec<f64>, String>>()?;
        rows.push((row, values));
    }
    unterminated(path, &bytes)?;
    Ok(rows)
}

/// Reads all rows of a CSV file (errors as [`read_with`]'s).
pub fn read<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Vec<T>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let rows = csv::Reader::from_reader(bytes.as_slice())
        .deserialize()
        .collect::<Result<Vec<T>, _>>()
        .map_err(|e| csv_failure(path, &e))?;
    unterminated(path, &bytes)?;
    Ok(rows)
}

/// Refuses a file whose last line has no end of line: steerbench ends every line of its tables,
/// so such a line was cut (and may read as another value).
fn unterminated(path: &Path, bytes: &[u8]) -> Result<(), String> {
    match bytes.last() {
        Some(&b) if b != b'\n' => {
            let line = bytes.iter().filter(|&&b| b == b'\n').count() as u64 + 1;
            Err(damaged_line(path, line, "cut: no end of line"))
        }
        _ => Ok(()),
    }
}

/// The message of a CSV error: the line and what is wrong with it when the error has a position.
fn csv_failure(path: &Path, e: &csv::Error) -> String {
    let line = e.position().map(csv::Position::line);
    let what = match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("{len} fields where the header has {expected_len}: cut or corrupted"),
        csv::ErrorKind::Deserialize { err, .. } => err.to_string(),
        csv::ErrorKind::Utf8 { err, .. } => format!("not UTF-8 text: {err}"),
        _ => e.to_string(),
    };
    match line {
        Some(line) => damaged_line(path, line, &what),
        None => format!("{}: {e}", path.display()),
    }
}

/// The file of a results folder's table (`runs.csv`, `trace.csv`, `anytime.csv`) into which
/// `run --resume` moves the lines that do not read: `runs.damaged.csv` beside `runs.csv`.
pub fn damaged_file(path: &Path) -> std::path::PathBuf {
    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    path.with_file_name(format!("{stem}.damaged.csv"))
}

/// `path: line N is damaged (what)`, followed for a table of a results folder (`runs.csv`,
/// `trace.csv` or `anytime.csv` beside a `provenance.toml`) by how to recover: the resume that
/// keeps every complete run, moves the damaged lines aside and reruns only their runs, spelled
/// for the CLI or, for a folder of Python solvers, for `steerbench.run`.
pub fn damaged_line(path: &Path, line: u64, what: &str) -> String {
    let mut message = format!("{}: line {line} is damaged ({what})", path.display());
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let dir = path.parent().unwrap_or(Path::new("."));
    let table = matches!(
        name.as_deref(),
        Some("runs.csv" | "trace.csv" | "anytime.csv")
    );
    let Some(provenance) = table
        .then(|| super::provenance::Provenance::read(dir).ok())
        .flatten()
    else {
        return message;
    };
    let aside = damaged_file(path);
    let aside = aside
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let how = match &provenance.python {
        Some(_) => format!(
            "steerbench.run({:?}, solvers, out={:?}, resume=True) from Python",
            provenance.manifest,
            dir.display().to_string()
        ),
        None => {
            let shard = if provenance.shard == "1/1" {
                String::new()
            } else {
                format!(" --shard {}", provenance.shard)
            };
            format!(
                "`steerbench run {} --out {}{shard} --resume`",
                provenance.manifest,
                dir.display()
            )
        }
    };
    message.push_str(&format!(
        "; the folder's tables are cut or corrupted (a partial copy?): {how} keeps every \
         complete run, moves the damaged lines to {aside} and reruns only their runs"
    ));
    message
}

/// A table of a results folder read line by line, for its repair: the rows that read, each with
/// its line number and the values of the swept columns, and the lines that do not, verbatim.
#[derive(Debug, Clone)]
pub struct Lines<T> {
    /// The header line as written (without its end of line).
    pub header: String,
    /// The rows that read: line number (the header is line 1), the line as found, row, swept
    /// values.
    pub rows: Vec<(u64, String, T, Vec<f64>)>,
    /// The lines that do not read: line number, the line as found, why.
    pub damaged: Vec<(u64, String, String)>,
}

/// Reads a table line by line ([`Lines`]): a line with another number of fields than the header,
/// a value that does not read, a swept value that is not a number, or a last line without its
/// end of line is damaged; the others are kept. (steerbench writes no line break inside a field,
/// so a line is a row.) A cut header makes every line damaged.
pub fn read_lines<T: for<'de> Deserialize<'de>>(
    path: &Path,
    names: &[String],
) -> Result<Lines<T>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut pieces: Vec<&[u8]> = bytes.split(|&b| b == b'\n').collect();
    // What follows the last end of line: empty for a whole file, a cut line otherwise.
    let tail = pieces.pop().unwrap_or_default();
    let text = |piece: &[u8]| String::from_utf8_lossy(piece).into_owned();
    let mut lines = Lines {
        header: String::new(),
        rows: Vec::new(),
        damaged: Vec::new(),
    };
    let parse = |piece: &[u8]| -> Option<csv::StringRecord> {
        // A small buffer: one reader per line, and a table has up to a few hundred thousand.
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .buffer_capacity(piece.len() + 1)
            .from_reader(piece);
        let mut records = reader.records();
        let first = records.next()?.ok()?;
        records.next().is_none().then_some(first)
    };
    let headers = pieces.first().and_then(|h| parse(h));
    let Some(headers) = headers else {
        // No whole header: nothing can be read.
        for (i, piece) in pieces.iter().chain([&tail]).enumerate() {
            if !piece.is_empty() {
                let why = "cut or corrupted header".to_string();
                lines.damaged.push((i as u64 + 1, text(piece), why));
            }
        }
        return Ok(lines);
    };
    lines.header = text(pieces[0]);
    let columns: Option<Vec<usize>> = names
        .iter()
        .map(|name| headers.iter().position(|h| h == name))
        .collect();
    let Some(columns) = columns else {
        return Err(format!(
            "{}: no column for every swept field ({})",
            path.display(),
            names.join(", ")
        ));
    };
    for (i, piece) in pieces.iter().enumerate().skip(1) {
        let line = i as u64 + 1;
        let read = parse(piece)
            .ok_or_else(|| "not one CSV row".to_string())
            .and_then(|record| {
                if record.len() != headers.len() {
                    return Err(format!(
                        "{} fields where the header has {}",
                        record.len(),
                        headers.len()
                    ));
                }
                let row: T = record
                    .deserialize(Some(&headers))
                    .map_err(|e| e.to_string())?;
                let values = columns
                    .iter()
                    .zip(names)
                    .map(|(&c, name)| {
                        manifest::swept_value(name, &record[c])
                            .ok_or_else(|| format!("`{name}` = {:?} is not a number", &record[c]))
                    })
                    .collect::<Result<Vec<f64>, String>>()?;
                Ok((row, values))
            });
        match read {
            Ok((row, values)) => lines.rows.push((line, text(piece), row, values)),
            Err(why) => lines.damaged.push((line, text(piece), why)),
        }
    }
    if !tail.is_empty() {
        let line = pieces.len() as u64 + 1;
        lines
            .damaged
            .push((line, text(tail), "cut: no end of line".to_string()));
    }
    Ok(lines)
}

/// A CSV table with a fixed header (written even when it has no rows).
pub trait Table: Serialize {
    /// The header line, as serde writes it for a row.
    const HEADER: &'static str;
}

impl Table for RunRecord {
    const HEADER: &'static str = "solver,t1,t2,t3,replicate,seed,evaluations,wall_ms,objective,\
max_err_deg,rms_err_deg,max_err_left_deg,max_err_right_deg,min_transmission_deg,assembles,a,b,c,d,e,beta,status,\
run,kind,stop,penalty,worst_inner_deg,rms_err_right_deg,right_reach_deg,right_locks,\
min_transmission_right_deg,straight_outer_deg,objective_kind,minimax_gap_deg,minimax_active_extrema,\
mechanism,r,h,\
tol_nominal_err_deg,tol_worst_err_deg,tol_search_beaten,tol_bound_err_deg,tol_p50_err_deg,\
tol_p95_err_deg,tol_ok_fraction,tol_evaluations,tol_ms,sensitivity_a_L,sensitivity_a_R,\
sensitivity_b,sensitivity_b_L,sensitivity_b_R,sensitivity_c_L,sensitivity_c_R,sensitivity_d,\
sensitivity_B_x,sensitivity_B_y,sensitivity_r,sensitivity_h,sensitivity_beta_L,\
sensitivity_beta_R,tol_worst_a_L,tol_worst_a_R,tol_worst_b,tol_worst_b_L,tol_worst_b_R,\
tol_worst_c_L,tol_worst_c_R,tol_worst_d,tol_worst_B_x,tol_worst_B_y,tol_worst_r,tol_worst_h,\
tol_worst_beta_L,tol_worst_beta_R,aligned_tie_rod,on_bounds";
}

impl Table for AnytimeRecord {
    const HEADER: &'static str = "solver,t1,t2,t3,replicate,run,kind,target_objective,budget,\
evaluations,objective,max_err_deg,status";
}

impl Table for TraceRecord {
    const HEADER: &'static str = "solver,t1,t2,t3,replicate,evaluations,objective,max_err_deg,run";
}
