//! The runner: executes a manifest's plan (or one shard of it) in parallel and writes the results
//! folder (docs/results-folder.md).
//!
//! Contract of the folder, which `--resume` and `merge` rely on:
//! - `manifest.toml` is the manifest as run; `provenance.toml` records its SHA-256 and how it ran.
//! - While running, each finished run is written at once to `.runs/NNNNNN.trace.csv`,
//!   `.runs/NNNNNN.anytime.csv` and then `.runs/NNNNNN.run.csv`, each atomically (temporary file,
//!   sync, rename): a run whose `.run.csv` exists is complete; anything else is redone on resume.
//! - At the end `runs.csv`, `trace.csv` and `anytime.csv` (exact hitting times and fixed-budget
//!   designs, [`super::anytime`]) are written atomically in plan order and `.runs/` is removed
//!   (renamed to `.runs.removed/` first, so a kill leaves it whole or not at all). Every file is
//!   replaced by [`atomic::write`] (synced, renamed, folder synced). Their contents depend only on
//!   the manifest (not on threads, shards or resumes); only
//!   `wall_ms` and `provenance.toml` record the circumstances.
//! - A finished folder whose tables are damaged (a line cut or corrupted, runs missing: a partial
//!   copy) is repaired by `--resume`: the lines that do not read are moved to
//!   `<table>.damaged.csv`, the complete runs are put back into `.runs/` from the tables, and only
//!   the runs whose rows were damaged or missing are run again ([`super::repair`]).
//!
//! This file is the runner itself (the folder made ready, the runs executed in parallel, a run
//! turned into its rows); the folder's bookkeeping is [`super::folder`], the repair of a damaged
//! folder [`super::repair`].

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::anytime;
use super::folder::{
    PARTIAL_DIR, REMOVED_DIR, Spelling, check_partial_within, check_same_experiment,
    check_same_solvers, check_same_version_with, finalize, io, is_done, manifest_identity,
    ours_version, prepare_folder, write_run,
};
pub use super::folder::{RunError, RunOptions};
use super::manifest::Manifest;
use super::plan::{Run, plan};
use super::provenance::{Provenance, now_utc};
use super::records::{self, AnytimeRecord, DesignColumns, RunRecord, TraceRecord};
use super::repair::{repair, survey};
use crate::model::{Alignment, Configuration, Objective, Status, metrics, tolerance};
use crate::solve::{self, Outcome, Problem, TracePoint};

/// Trace rows per decade of evaluations (COCO-style log thinning).
pub const TRACE_ROWS_PER_DECADE: f64 = 8.0;

/// What a finished invocation did.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// The results folder.
    pub out: PathBuf,
    /// Every run of this folder's part of the plan, in plan order.
    pub records: Vec<RunRecord>,
    /// Runs executed by this invocation (the rest were already done).
    pub executed: usize,
    /// Evaluations used by the runs executed now.
    pub evaluations: u64,
    /// Wall time of this invocation.
    pub wall: Duration,
}

/// A folder made ready for the runs of its part of the plan ([`begin`]).
#[derive(Debug, Clone)]
pub struct Begun {
    /// The provenance written (to be finished by [`finish`]).
    pub provenance: Provenance,
    /// Every run of the folder's part of the plan, in plan order.
    pub runs: Vec<Run>,
    /// The runs not yet done, in plan order.
    pub pending: Vec<Run>,
    /// When it began.
    pub started: Instant,
}

/// What [`begin`] found.
#[derive(Debug, Clone)]
pub enum Start {
    /// The folder holds this experiment finished already: nothing is left to run.
    Finished(Summary),
    /// Runs to do.
    Begun(Box<Begun>),
}

/// Checks and prepares `options.out` for `manifest`'s part `options.shard` (writing the
/// manifest copy and provenance), and finds the runs not yet done: the part of [`execute`] before
/// any run, shared with the Python package's runner, whose runs are executed by Python workers.
pub fn begin(manifest: &Manifest, options: &RunOptions) -> Result<Start, RunError> {
    let started = Instant::now();
    let out = &options.out;
    // The folder's part of the plan: its shard, and of that the replicates asked for.
    let shard_runs: Vec<Run> = plan(manifest)
        .into_iter()
        .filter(|r| options.shard.contains(r))
        .collect();
    let runs: Vec<Run> = shard_runs
        .iter()
        .filter(|r| {
            options
                .replicates
                .as_ref()
                .is_none_or(|k| k.contains(&r.replicate))
        })
        .copied()
        .collect();
    let partial = out.join(PARTIAL_DIR);
    let debris = out.join(REMOVED_DIR);
    if debris.exists() && out.join("provenance.toml").exists() {
        fs::remove_dir_all(&debris).map_err(io(&debris))?;
    }
    if options.resume && !partial.exists() && out.join("runs.csv").exists() {
        // A finished folder: if it is of the same manifest and shard, nothing is left to run and
        // nothing is touched, except a `finished` left empty by a stop between the final tables
        // and the provenance's last write; unless its tables are damaged, when it is repaired
        // and the damaged runs are run again.
        let mut old = Provenance::read(out).map_err(RunError::Input)?;
        check_same_experiment(
            out,
            &old,
            &manifest_identity(manifest),
            &options.shard.to_string(),
            Spelling::of(options),
        )?;
        check_same_solvers(out, &old, options.python.as_ref())?;
        let survey = survey(out, manifest, &runs, &shard_runs, options)?;
        if survey.is_clean() {
            if old.finished.is_empty() {
                old.finished = now_utc();
                old.write(out).map_err(io(out))?;
            }
            return Ok(Start::Finished(Summary {
                out: out.clone(),
                records: survey.kept.into_iter().map(|k| k.1).collect(),
                executed: 0,
                evaluations: 0,
                wall: started.elapsed(),
            }));
        }
        let (_, _, _, ours) = ours_version();
        check_same_version_with(
            out,
            &old,
            &ours,
            "this binary",
            options.allow_mixed_versions,
            Spelling::of(options).mixed_versions(),
        )?;
        repair(out, manifest, survey)?;
    } else if options.resume && partial.exists() && options.replicates.is_some() {
        check_partial_within(out, &partial, &runs, &shard_runs)?;
    }
    let provenance = prepare_folder(manifest, options, runs.len())?;
    fs::create_dir_all(&partial).map_err(io(&partial))?;
    let pending: Vec<Run> = runs
        .iter()
        .filter(|r| !is_done(&partial, r))
        .copied()
        .collect();
    Ok(Start::Begun(Box::new(Begun {
        provenance,
        runs,
        pending,
        started,
    })))
}

/// Writes the final tables of a folder whose runs are all done and finishes its provenance: the
/// part of [`execute`] after the runs.
pub fn finish(
    manifest: &Manifest,
    options: &RunOptions,
    begun: Begun,
    threads: usize,
    executed: usize,
    evaluations: u64,
) -> Result<Summary, RunError> {
    let out = &options.out;
    let records = finalize(out, manifest, &begun.runs)?;
    let mut provenance = begun.provenance;
    provenance.threads = threads;
    provenance.finished = now_utc();
    provenance.write(out).map_err(io(out))?;
    Ok(Summary {
        out: out.clone(),
        records,
        executed,
        evaluations,
        wall: begun.started.elapsed(),
    })
}

/// Writes a finished run's files into the folder's `.runs/`: the trace and anytime rows, then its
/// `.run.csv`, each atomically (the runner's own per-run files).
pub fn record_run(
    out: &Path,
    manifest: &Manifest,
    run: &Run,
    record: &RunRecord,
    trace: &[TraceRecord],
    anytime: &[AnytimeRecord],
) -> Result<(), RunError> {
    write_run(
        &out.join(PARTIAL_DIR),
        manifest,
        run,
        record,
        trace,
        anytime,
    )
}

/// Runs `manifest` (its part `options.shard`) into `options.out`.
pub fn execute(manifest: &Manifest, options: &RunOptions) -> Result<Summary, RunError> {
    let begun = match begin(manifest, options)? {
        Start::Finished(summary) => return Ok(summary),
        Start::Begun(begun) => *begun,
    };
    let out = &options.out;
    let partial = out.join(PARTIAL_DIR);
    let runs = &begun.runs;
    let mut pending: Vec<&Run> = begun.pending.iter().collect();
    let interrupt = options.stop_after.filter(|&n| n < pending.len());
    if let Some(n) = interrupt {
        pending.truncate(n);
    }
    let bar = progress_bar(options.progress, runs.len(), runs.len() - pending.len());
    let best = Mutex::new(f64::INFINITY);
    let threads = if options.threads == 0 {
        rayon::current_num_threads()
    } else {
        options.threads
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Io(format!("cannot start {threads} threads: {e}")))?;
    let evaluations: Vec<u64> = pool.install(|| {
        // One job per run (`with_max_len(1)`): rayon otherwise hands each thread a contiguous
        // chunk of runs it cannot split once started, and a chunk of slow `sqp` runs at the end
        // of the plan left one of two cores idle for a fifth of `symmetric`. Results do not depend
        // on the order.
        pending
            .par_iter()
            .with_max_len(1)
            .map(|run| {
                let (record, trace, anytime) = execute_run(manifest, run);
                write_run(&partial, manifest, run, &record, &trace, &anytime)?;
                if record.status == Status::Ok {
                    let mut best = best.lock().expect("no panics while held");
                    *best = best.min(record.max_err_deg);
                    bar.set_message(format!("best max error {:.4} deg", *best));
                }
                bar.inc(1);
                Ok(record.evaluations)
            })
            .collect::<Result<Vec<u64>, RunError>>()
    })?;
    bar.finish_and_clear();
    if interrupt.is_some() {
        return Ok(Summary {
            out: out.clone(),
            records: Vec::new(),
            executed: pending.len(),
            evaluations: evaluations.iter().sum(),
            wall: begun.started.elapsed(),
        });
    }
    let executed = pending.len();
    finish(
        manifest,
        options,
        begun,
        threads,
        executed,
        evaluations.iter().sum(),
    )
}

fn progress_bar(enabled: bool, total: usize, done: usize) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} runs, {elapsed} elapsed, ETA {eta} {msg}",
        )
        .expect("a valid template"),
    );
    bar.set_position(done as u64);
    bar
}

/// Executes one run: its problem, its solver, its seeded generator, then the metrics of the best
/// design, the thinned trace and the exact anytime rows. Depends only on the manifest and the run.
pub fn execute_run(
    manifest: &Manifest,
    run: &Run,
) -> (RunRecord, Vec<TraceRecord>, Vec<AnytimeRecord>) {
    let spec = &manifest.solvers[run.solver];
    let problem = run_problem(manifest, run);
    let solver = spec.build(&manifest.solvers);
    let mut rng = ChaCha8Rng::seed_from_u64(run.seed);
    let clock = Instant::now();
    let outcome = solve::run(solver.as_ref(), &problem, manifest.budget, &mut rng);
    let wall_ms = clock.elapsed().as_secs_f64() * 1e3;
    let solver = RunSolver {
        name: &spec.name,
        kind: spec.kind_name(),
        objective_kind: solver.objective_kind().as_str(),
    };
    run_rows(run, &solver, &problem, &outcome, wall_ms)
}

/// The problem a run solves ([`problem_of`] its sweep point and configuration).
pub fn run_problem(manifest: &Manifest, run: &Run) -> Problem {
    problem_of(manifest, run.sweep_point, run.configuration)
}

/// The problem of a configuration at a sweep point: the point's vehicle and objective, the
/// mechanism's bounds and fixed variables.
pub fn problem_of(
    manifest: &Manifest,
    sweep_point: usize,
    configuration: Configuration,
) -> Problem {
    let (vehicle, settings) = manifest.problem_at(&manifest.sweep.points()[sweep_point]);
    let mechanism = configuration.mechanism();
    let objective = Objective::new(vehicle, &settings, configuration);
    let bounds = manifest.bounds_of(mechanism);
    Problem::new(
        objective,
        &bounds.lower,
        &bounds.upper,
        &manifest.fixed_of(mechanism),
    )
    .with_tolerance(manifest.tolerance)
}

/// How a run's rows name its solver.
#[derive(Debug, Clone, Copy)]
pub struct RunSolver<'a> {
    /// The label (`solver` column).
    pub name: &'a str,
    /// The kind (`kind` column; `python` for the Python package's solvers).
    pub kind: &'a str,
    /// What it minimized (`objective_kind` column).
    pub objective_kind: &'a str,
}

/// A finished run's rows: the metrics of its result, the thinned trace and the exact anytime
/// rows. The one place a run becomes CSV, for built-in and external solvers alike.
pub fn run_rows(
    run: &Run,
    solver: &RunSolver<'_>,
    problem: &Problem,
    outcome: &Outcome,
    wall_ms: f64,
) -> (RunRecord, Vec<TraceRecord>, Vec<AnytimeRecord>) {
    let mechanism = run.configuration.mechanism();
    let sweep_points = problem.objective().settings().sweep_points;
    let objective = problem.objective();
    let m = metrics::evaluate(objective, &outcome.design, sweep_points);
    let (t1, t2, t3) = records::sign_columns(run.configuration);
    let DesignColumns {
        a,
        b,
        c,
        d,
        e,
        beta,
        r,
        h,
    } = DesignColumns::of(mechanism, &objective.recorded_design(&outcome.design));
    let mut record = RunRecord {
        solver: solver.name.to_string(),
        t1,
        t2,
        t3,
        replicate: run.replicate,
        seed: run.seed,
        evaluations: outcome.evaluations,
        wall_ms,
        objective: outcome.objective,
        max_err_deg: m.max_err_deg,
        rms_err_deg: m.rms_err_deg,
        max_err_left_deg: Some(m.max_err_left_deg),
        max_err_right_deg: m.max_err_right_deg,
        min_transmission_deg: m.min_transmission_deg,
        assembles: m.assembles,
        a,
        b,
        c,
        d,
        e,
        beta,
        status: m.status,
        run: run.index,
        kind: solver.kind.to_string(),
        stop: outcome.stop.as_str().to_string(),
        penalty: m.penalty,
        worst_inner_deg: m.worst_inner_deg,
        rms_err_right_deg: m.rms_err_right_deg,
        right_reach_deg: m.right_reach_deg,
        right_locks: m.right_locks,
        min_transmission_right_deg: m.min_transmission_right_deg,
        straight_outer_deg: m.straight_outer_deg,
        objective_kind: solver.objective_kind.to_string(),
        minimax_gap_deg: outcome.certificate.map(|c| c.gap_deg),
        minimax_active_extrema: outcome.certificate.map(|c| c.active_extrema),
        mechanism,
        r,
        h,
        aligned_tie_rod: (objective.alignment() == Alignment::Toe)
            .then(|| objective.aligned_rod_length(&outcome.design)),
        on_bounds: on_bounds(problem, &outcome.design),
        ..RunRecord::default() // the tolerance columns, filled below when the problem has a box
    };
    if let Some(tolerance) = problem.tolerance() {
        // After the budget and outside it (docs/tolerance.md); the Monte Carlo seeded by the
        // run's seed, so `evaluate --tolerance --seed <seed>` repeats it.
        let clock = Instant::now();
        let report = tolerance::analyse(problem.objective(), &outcome.design, tolerance, run.seed);
        record.set_tolerance(&report, clock.elapsed().as_secs_f64() * 1e3);
    }
    let trace = thin_trace(outcome)
        .into_iter()
        .map(|point| TraceRecord {
            solver: solver.name.to_string(),
            t1,
            t2,
            t3,
            replicate: run.replicate,
            evaluations: point.evaluations,
            objective: point.objective,
            max_err_deg: metrics::max_error_deg(problem.objective(), &point.design, sweep_points),
            run: run.index,
        })
        .collect();
    let anytime = anytime_records(&record, outcome, problem.objective(), sweep_points);
    (record, trace, anytime)
}

/// The free variables of `x` on a bound of the problem's box (within 1e-9 of its width), as
/// `runs.csv`'s `on_bounds` writes them.
fn on_bounds(problem: &Problem, x: &crate::model::Design) -> String {
    let free = problem.free();
    let (lower, upper) = (problem.lower(), problem.upper());
    let names: Vec<&str> = (0..free.len())
        .filter(|&k| {
            let (value, lo, hi) = (x[free[k]], lower[k], upper[k]);
            (value - lo).min(hi - value) <= 1e-9 * (hi - lo)
        })
        .map(|k| crate::model::VARIABLE_NAMES[free[k]])
        .collect();
    names.join(";")
}

/// The rows of `anytime.csv` of a run: its hitting times of the `F` grid, then its designs at the
/// fixed budgets and at its end ([`anytime`]).
fn anytime_records(
    record: &RunRecord,
    outcome: &Outcome,
    objective: &Objective,
    sweep_points: usize,
) -> Vec<AnytimeRecord> {
    let row = |kind: &str, evaluations: u64, objective: f64| AnytimeRecord {
        solver: record.solver.clone(),
        t1: record.t1,
        t2: record.t2,
        t3: record.t3,
        replicate: record.replicate,
        run: record.run,
        kind: kind.to_string(),
        target_objective: None,
        budget: None,
        evaluations,
        objective,
        max_err_deg: None,
        status: None,
    };
    let hits = anytime::hits(&outcome.trace)
        .into_iter()
        .map(|h| AnytimeRecord {
            target_objective: Some(h.target),
            ..row("target", h.evaluations, h.objective)
        });
    let budgets = anytime::at_budgets(outcome, objective, sweep_points)
        .into_iter()
        .map(|b| AnytimeRecord {
            budget: Some(b.budget),
            max_err_deg: Some(b.max_err_deg),
            status: Some(b.status),
            ..row("budget", b.evaluations, b.objective)
        });
    hits.chain(budgets).collect()
}

/// The improvements kept for `trace.csv`: in each log-spaced bin of evaluations
/// (`floor(TRACE_ROWS_PER_DECADE * log10(evaluations))`) the last improvement, so a few dozen
/// rows per run; then a final row at the run's total evaluations with the run's result (for a
/// minimax solver its preferred design, whose `F` may exceed the best `F` seen).
pub fn thin_trace(outcome: &Outcome) -> Vec<TracePoint> {
    let bin = |evaluations: u64| {
        (TRACE_ROWS_PER_DECADE * (evaluations.max(1) as f64).log10()).floor() as i64
    };
    let mut kept: Vec<TracePoint> = Vec::new();
    for point in &outcome.trace {
        match kept.last_mut() {
            Some(last) if bin(last.evaluations) == bin(point.evaluations) => *last = *point,
            _ => kept.push(*point),
        }
    }
    let result = outcome.result_point();
    match kept.last_mut() {
        Some(last) if last.evaluations == result.evaluations => *last = result,
        _ => kept.push(result),
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::anytime::tests::point;
    use crate::model::N_VARS;
    use crate::solve::StopReason;

    #[test]
    fn trace_keeps_the_last_improvement_per_log_bin_and_ends_with_the_result() {
        // An improvement at every evaluation from 1 to 100000.
        let trace: Vec<TracePoint> = (1..=100_000).map(|e| point(e, 1.0 / e as f64)).collect();
        let outcome = Outcome {
            design: [1e-5; N_VARS],
            objective: 1e-5,
            evaluations: 100_000,
            stop: StopReason::Budget,
            trace,
            certificate: None,
        };
        let kept = thin_trace(&outcome);
        // Five decades at eight bins each (1e5 itself falls in the last bin of the fifth decade,
        // log10 rounding down there).
        assert_eq!(kept.len(), 40);
        let bin = |e: u64| (TRACE_ROWS_PER_DECADE * (e as f64).log10()).floor() as i64;
        assert!(kept.windows(2).all(|w| w[0].evaluations < w[1].evaluations));
        assert!(kept.windows(2).all(|w| w[0].objective > w[1].objective));
        // Each kept row is the last improvement of its bin.
        for row in &kept[..kept.len() - 1] {
            assert_ne!(bin(row.evaluations), bin(row.evaluations + 1), "{row:?}");
        }
        assert_eq!(*kept.last().unwrap(), point(100_000, 1e-5));
    }

    #[test]
    fn the_final_row_is_the_run_result_even_when_a_solver_preferred_another_point() {
        let outcome = Outcome {
            design: [7.0; N_VARS],
            objective: 0.5,
            evaluations: 50,
            stop: StopReason::Budget,
            trace: vec![point(1, 2.0), point(50, 0.25)],
            certificate: None,
        };
        let kept = thin_trace(&outcome);
        assert_eq!(kept.len(), 2);
        assert_eq!(kept[1].design, [7.0; N_VARS]);
        assert_eq!(kept[1].objective, 0.5);
        let later = Outcome {
            evaluations: 80,
            ..outcome
        };
        let kept = thin_trace(&later);
        assert_eq!(kept.len(), 3);
        assert_eq!((kept[2].evaluations, kept[2].objective), (80, 0.5));
    }
}
