//! `steerbench merge`: shard folders of one manifest combined into what one unsharded run would
//! have written, after checking that they come from one manifest and that no run is missing or
//! doubled.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use super::atomic;
use super::folder::{RunError, check_same_version, claim_folder, io};
use super::manifest;
use super::plan::{Shard, plan};
use super::provenance::{Provenance, mixed_versions, now_utc};
use super::records::{self, AnytimeRecord, RunRecord, TraceRecord};

/// Merges finished shard folders into `out` (which must not hold results unless `force`, and must
/// not be any other non-empty folder). Shards written by different code are refused unless
/// `allow_mixed_versions`, which records every version. Returns the number of runs merged.
pub fn merge(
    out: &Path,
    shards: &[PathBuf],
    force: bool,
    allow_mixed_versions: bool,
) -> Result<usize, RunError> {
    if shards.is_empty() {
        return Err(RunError::Input(
            "merge needs at least one shard folder".into(),
        ));
    }
    let mut provenances = Vec::new();
    for dir in shards {
        let p = Provenance::read(dir).map_err(RunError::Input)?;
        if dir.join(".runs").exists() || !dir.join("runs.csv").exists() {
            return Err(RunError::Input(format!(
                "{}: shard {} is not finished; resume it first",
                dir.display(),
                p.shard
            )));
        }
        provenances.push(p);
    }
    let first = &provenances[0];
    let first_identity = first.content_identity(&shards[0]);
    for (dir, p) in shards.iter().zip(&provenances) {
        let identity = p.content_identity(dir);
        if identity != first_identity {
            return Err(RunError::Input(format!(
                "{}: comes from a manifest with other values than {} (content sha256 {} vs {})",
                dir.display(),
                shards[0].display(),
                &identity[..12],
                &first_identity[..12]
            )));
        }
        check_same_version(
            dir,
            p,
            &first.version(),
            &shards[0].display().to_string(),
            allow_mixed_versions,
        )?;
    }
    let mut seen_shards = BTreeMap::new();
    for (dir, p) in shards.iter().zip(&provenances) {
        let shard: Shard = p
            .shard
            .parse()
            .map_err(|e| RunError::Input(format!("{}: provenance shard {e}", dir.display())))?;
        if let Some(other) = seen_shards.insert(shard.index, dir) {
            return Err(RunError::Input(format!(
                "shard {} is given twice: {} and {}",
                p.shard,
                other.display(),
                dir.display()
            )));
        }
    }
    let manifest_path = shards[0].join("manifest.toml");
    let manifest = manifest::load(&manifest_path).map_err(|e| RunError::Input(e.to_string()))?;
    let expected = plan(&manifest).len();

    // Rows with their sweep values (docs/manifest.md#sweep), which travel with them; anytime.csv joins runs.csv
    // on `run` and carries none.
    let names = manifest.sweep.names();
    let mut runs: Vec<(RunRecord, Vec<f64>)> = Vec::new();
    let mut traces: Vec<(TraceRecord, Vec<f64>)> = Vec::new();
    let mut anytime: Vec<AnytimeRecord> = Vec::new();
    for dir in shards {
        runs.extend(
            records::read_with::<RunRecord>(&dir.join("runs.csv"), &names)
                .map_err(RunError::Input)?,
        );
        traces.extend(
            records::read_with::<TraceRecord>(&dir.join("trace.csv"), &names)
                .map_err(RunError::Input)?,
        );
        let anytime_csv = dir.join("anytime.csv");
        if !anytime_csv.exists() {
            return Err(RunError::Input(format!(
                "{}: missing; the shard comes from an older steerbench and must be rerun",
                anytime_csv.display()
            )));
        }
        anytime.extend(records::read::<AnytimeRecord>(&anytime_csv).map_err(RunError::Input)?);
    }
    // Stable sorts: each run's rows keep their order.
    runs.sort_by_key(|r| r.0.run);
    traces.sort_by_key(|t| t.0.run);
    anytime.sort_by_key(|t| t.run);
    let (runs, run_values): (Vec<RunRecord>, Vec<Vec<f64>>) = runs.into_iter().unzip();
    let (traces, trace_values): (Vec<TraceRecord>, Vec<Vec<f64>>) = traces.into_iter().unzip();
    for pair in runs.windows(2) {
        if pair[0].run == pair[1].run {
            return Err(RunError::Input(format!(
                "run {} appears twice",
                pair[0].run
            )));
        }
    }
    if let Some(missing) = (0..expected).find(|&i| runs.get(i).is_none_or(|r| r.run != i)) {
        return Err(RunError::Input(format!(
            "run {missing} of {expected} is missing: merge every shard of the plan"
        )));
    }
    if runs.len() != expected {
        return Err(RunError::Input(format!(
            "{} runs in the shards but the plan has {expected}",
            runs.len()
        )));
    }

    claim_folder(out, force, "use --force to replace them")?;
    fs::create_dir_all(out).map_err(io(out))?;
    let (manifest_copy, trace_csv, anytime_csv, runs_csv) = (
        out.join("manifest.toml"),
        out.join("trace.csv"),
        out.join("anytime.csv"),
        out.join("runs.csv"),
    );
    atomic::write(&manifest_copy, manifest.source.as_bytes()).map_err(io(&manifest_copy))?;
    records::write_atomic_with(&trace_csv, &traces, &names, &trace_values)
        .map_err(io(&trace_csv))?;
    records::write_atomic(&anytime_csv, &anytime).map_err(io(&anytime_csv))?;
    records::write_atomic_with(&runs_csv, &runs, &names, &run_values).map_err(io(&runs_csv))?;
    let merged = Provenance {
        shard: Shard::WHOLE.to_string(),
        runs: expected,
        started: provenances
            .iter()
            .map(|p| p.started.clone())
            .min()
            .unwrap_or_default(),
        finished: now_utc(),
        invocations: provenances.iter().map(|p| p.invocations).sum(),
        merged_from: shards.iter().map(|d| d.display().to_string()).collect(),
        mixed_versions: mixed_versions(&provenances),
        ..first.clone()
    };
    merged.write(out).map_err(io(out))?;
    Ok(expected)
}
