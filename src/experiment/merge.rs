//! `steerbench merge`: shard folders of one manifest combined into what one unsharded run would
//! have written, after checking that they come from one manifest and that no run is missing or
//! doubled.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use super::manifest;
use super::plan::{Shard, plan};
use super::provenance::{Provenance, now_utc};
use super::records::{self, AnytimeRecord, RunRecord, TraceRecord};
use super::runner::{RunError, io};

/// Merges finished shard folders into `out` (which must not hold results unless `force`).
/// Returns the number of runs merged.
pub fn merge(out: &Path, shards: &[PathBuf], force: bool) -> Result<usize, RunError> {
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
    for (dir, p) in shards.iter().zip(&provenances) {
        if p.manifest_sha256 != first.manifest_sha256 {
            return Err(RunError::Input(format!(
                "{}: comes from another manifest than {} (sha256 {} vs {})",
                dir.display(),
                shards[0].display(),
                &p.manifest_sha256[..12],
                &first.manifest_sha256[..12]
            )));
        }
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

    let mut runs: Vec<RunRecord> = Vec::new();
    let mut traces: Vec<TraceRecord> = Vec::new();
    let mut anytime: Vec<AnytimeRecord> = Vec::new();
    for dir in shards {
        runs.extend(records::read::<RunRecord>(&dir.join("runs.csv")).map_err(RunError::Input)?);
        traces
            .extend(records::read::<TraceRecord>(&dir.join("trace.csv")).map_err(RunError::Input)?);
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
    runs.sort_by_key(|r| r.run);
    traces.sort_by_key(|t| t.run);
    anytime.sort_by_key(|t| t.run);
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

    if out.join("provenance.toml").exists() && !force {
        return Err(RunError::Input(format!(
            "{}: already holds results; use --force to replace them (nothing was changed)",
            out.display()
        )));
    }
    fs::create_dir_all(out).map_err(io(out))?;
    let (manifest_copy, trace_csv, anytime_csv, runs_csv) = (
        out.join("manifest.toml"),
        out.join("trace.csv"),
        out.join("anytime.csv"),
        out.join("runs.csv"),
    );
    fs::write(&manifest_copy, &manifest.source).map_err(io(&manifest_copy))?;
    records::write_atomic(&trace_csv, &traces).map_err(io(&trace_csv))?;
    records::write_atomic(&anytime_csv, &anytime).map_err(io(&anytime_csv))?;
    records::write_atomic(&runs_csv, &runs).map_err(io(&runs_csv))?;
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
        ..first.clone()
    };
    merged.write(out).map_err(io(out))?;
    Ok(expected)
}
