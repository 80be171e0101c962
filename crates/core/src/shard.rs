//! Sweeps too large for one machine: `sweep --shard K/N` plans the K-th of
//! N slices of a sweep's (altitude, day) plans, and `sweep merge DIR...`
//! joins the slices into the CSV, figures and summary a single run gives,
//! byte for byte.
//!
//! The plans are numbered in the single run's order (altitude-major, each
//! altitude's days in order); plan `i` belongs to shard `i % N + 1`, round
//! robin, so the slices get about the same work even when one altitude
//! costs more than another. A plan depends only on the mission, its
//! altitude and day, the algorithm and the seed, never on which machine or
//! slice runs it, which is why the joined result is the single run's.
//!
//! A shard's folder holds its rows as `sweep.csv` (the single run's columns,
//! for reading) and `shard.json`: the options of the whole sweep, the
//! mission's name and a hash of its file, and the rows with every number
//! written exactly (as the shortest text that reads back to the same
//! float), since the figures are drawn from the numbers, not from the CSV's
//! rounded ones. The merge refuses slices that do not fit together: another
//! mission, other options, another N, a slice twice or one missing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use chrono::NaiveDate;
use serde::{Deserialize, Serialize};

use crate::grid::Metrics;
use crate::planner::Algorithm;
use crate::sweep::{SweepOptions, SweepRow};

/// The file a shard's folder holds.
pub const SHARD_FILE: &str = "shard.json";
/// The `format` of [`SHARD_FILE`].
pub const FORMAT: &str = "wxplan-sweep-shard/1";
/// The most slices a sweep may be cut into.
pub const MAX_SHARDS: usize = 10_000;
/// The largest shard file a merge reads (a year of days at 100 altitudes
/// is ~40 MB).
const MAX_SHARD_BYTES: u64 = 256 * 1024 * 1024;

/// One slice of a sweep: the `k`-th (1-based) of `n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// Parses `K/N` (1 <= K <= N <= [`MAX_SHARDS`]).
    pub fn parse(s: &str) -> Result<Shard, String> {
        let err = || format!("expected K/N with 1 <= K <= N <= {MAX_SHARDS} (e.g. 2/4), got `{s}`");
        let (k, n) = s.split_once('/').ok_or_else(err)?;
        let k: usize = k.trim().parse().map_err(|_| err())?;
        let n: usize = n.trim().parse().map_err(|_| err())?;
        if k == 0 || k > n || n > MAX_SHARDS {
            return Err(err());
        }
        Ok(Shard { k, n })
    }

    /// Whether plan `i` (in the single run's order) is this slice's.
    pub fn owns(self, i: usize) -> bool {
        i % self.n + 1 == self.k
    }

    /// The plans of this slice among `jobs`, with their numbers.
    pub fn select<T: Copy>(self, jobs: &[T]) -> Vec<(usize, T)> {
        jobs.iter()
            .enumerate()
            .filter(|(i, _)| self.owns(*i))
            .map(|(i, j)| (i, *j))
            .collect()
    }
}

/// A float written as the shortest text that reads back to it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Exact(f64);

impl Serialize for Exact {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.0.to_string())
    }
}

impl<'de> Deserialize<'de> for Exact {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Exact, D::Error> {
        let t = String::deserialize(d)?;
        t.parse::<f64>()
            .map(Exact)
            .map_err(|_| serde::de::Error::custom(format!("expected a number written as text, got `{t}`")))
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExactMetrics {
    distance_km: Exact,
    flight_time_h: Exact,
    avg_speed_kmh: Exact,
    risk_degree: Exact,
}

/// One row of a shard (and of a sweep's journal, [`crate::journal`]),
/// numbered in the single run's order, every number exact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ShardRow {
    pub(crate) index: usize,
    altitude_m: Exact,
    day: NaiveDate,
    takeoff: String,
    valid_time: String,
    status: String,
    metrics: Option<ExactMetrics>,
    optimum_h: Option<Exact>,
    blocked_frac: Option<Exact>,
    note: String,
}

impl ShardRow {
    /// Plan `index` of a sweep, written exactly.
    pub(crate) fn of(index: usize, r: &SweepRow) -> ShardRow {
        ShardRow {
            index,
            altitude_m: Exact(r.altitude_m),
            day: r.day,
            takeoff: r.takeoff.clone(),
            valid_time: r.valid_time.clone(),
            status: r.status.clone(),
            metrics: r.metrics.map(|m| ExactMetrics {
                distance_km: Exact(m.distance_km),
                flight_time_h: Exact(m.flight_time_h),
                avg_speed_kmh: Exact(m.avg_speed_kmh),
                risk_degree: Exact(m.risk_degree),
            }),
            optimum_h: r.optimum_h.map(Exact),
            blocked_frac: r.blocked_frac.map(Exact),
            note: r.note.clone(),
        }
    }

    /// Its altitude and day.
    pub(crate) fn job(&self) -> (f64, NaiveDate) {
        (self.altitude_m.0, self.day)
    }

    /// The sweep row it was written from, with the sweep's algorithm and
    /// seed.
    pub(crate) fn row(&self, algorithm: Algorithm, seed: u64) -> SweepRow {
        SweepRow {
            altitude_m: self.altitude_m.0,
            day: self.day,
            takeoff: self.takeoff.clone(),
            valid_time: self.valid_time.clone(),
            algorithm,
            seed,
            status: self.status.clone(),
            metrics: self.metrics.as_ref().map(|m| Metrics {
                distance_km: m.distance_km.0,
                flight_time_h: m.flight_time_h.0,
                avg_speed_kmh: m.avg_speed_kmh.0,
                risk_degree: m.risk_degree.0,
            }),
            optimum_h: self.optimum_h.map(|x| x.0),
            blocked_frac: self.blocked_frac.map(|x| x.0),
            note: self.note.clone(),
        }
    }
}

/// What makes two slices parts of the same sweep (and a journal the
/// journal of a sweep).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SweepId {
    mission: String,
    /// FNV-1a of the mission file's bytes, hex.
    mission_hash: String,
    altitudes_m: Vec<Exact>,
    days: Vec<NaiveDate>,
    algorithm: String,
    seed: u64,
    exempt_endpoints: bool,
    shards: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShardFile {
    format: String,
    shard: usize,
    sweep: SweepId,
    rows: Vec<ShardRow>,
}

/// Which sweep a slice belongs to, beyond its options.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Origin {
    /// The mission's name.
    pub mission: String,
    /// The mission file's bytes (hashed, to tell another mission apart).
    pub mission_bytes: Vec<u8>,
    /// `--exempt-endpoints`.
    pub exempt_endpoints: bool,
}

/// FNV-1a, 64 bits: the same on every machine and every build.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

pub(crate) fn sweep_id(opts: &SweepOptions, origin: &Origin, n: usize) -> SweepId {
    SweepId {
        mission: origin.mission.clone(),
        mission_hash: format!("{:016x}", fnv1a(&origin.mission_bytes)),
        altitudes_m: opts.altitudes_m.iter().copied().map(Exact).collect(),
        days: opts.days.clone(),
        algorithm: opts.algorithm.name().to_string(),
        seed: opts.seed,
        exempt_endpoints: origin.exempt_endpoints,
        shards: n,
    }
}

/// The text of a shard's `shard.json`: its rows (`(number, row)` in the
/// single run's order) and the sweep they belong to.
pub fn shard_json(shard: Shard, opts: &SweepOptions, origin: &Origin, rows: &[(usize, SweepRow)]) -> String {
    let file = ShardFile {
        format: FORMAT.into(),
        shard: shard.k,
        sweep: sweep_id(opts, origin, shard.n),
        rows: rows.iter().map(|(i, r)| ShardRow::of(*i, r)).collect(),
    };
    // Serialising plain data to a string cannot fail.
    serde_json::to_string_pretty(&file).unwrap_or_default() + "\n"
}

/// Writes a shard's `sweep.csv` (its rows, the single run's columns) and
/// `shard.json` into `dir`; returns the paths.
pub fn write_shard(
    shard: Shard,
    opts: &SweepOptions,
    origin: &Origin,
    rows: &[(usize, SweepRow)],
    dir: &Path,
    force: bool,
) -> anyhow::Result<Vec<PathBuf>> {
    crate::files::write::make_folder(dir)?;
    let plain: Vec<SweepRow> = rows.iter().map(|(_, r)| r.clone()).collect();
    let csv = crate::sweep::to_csv(&plain);
    let json = shard_json(shard, opts, origin, rows);
    // Both written as one set: whole slices or nothing.
    Ok(crate::files::write::write_set(
        dir,
        &[("sweep.csv", csv.as_bytes()), (SHARD_FILE, json.as_bytes())],
        force,
    )?)
}

/// The shard file in `dir` (or `dir` itself when it is the file).
fn shard_path(dir: &Path) -> PathBuf {
    if dir.is_dir() {
        dir.join(SHARD_FILE)
    } else {
        dir.to_path_buf()
    }
}

fn read_shard(dir: &Path) -> anyhow::Result<(PathBuf, ShardFile)> {
    let path = shard_path(dir);
    let meta = std::fs::metadata(&path).with_context(|| {
        format!(
            "{}: cannot read the shard (expected a folder written by `sweep --shard K/N`, holding {SHARD_FILE})",
            path.display()
        )
    })?;
    if !meta.is_file() {
        anyhow::bail!("{}: expected a regular file", path.display());
    }
    if meta.len() > MAX_SHARD_BYTES {
        anyhow::bail!(
            "{}: {} bytes, more than the {} a shard file may have",
            path.display(),
            meta.len(),
            MAX_SHARD_BYTES
        );
    }
    let text = std::fs::read_to_string(&path).with_context(|| format!("{}: cannot read", path.display()))?;
    let file: ShardFile = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}: not a shard file written by wxplan sweep --shard: {e}",
            path.display()
        )
    })?;
    if file.format != FORMAT {
        anyhow::bail!(
            "{}: format `{}`, expected `{FORMAT}` (written by another version of wxplan?)",
            path.display(),
            file.format
        );
    }
    Ok((path, file))
}

/// A merged sweep: its options and every row in the single run's order.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    pub mission: String,
    pub opts: SweepOptions,
    pub rows: Vec<SweepRow>,
}

/// Reads the shards in `dirs` and joins them, checking that they are the
/// `N` slices of one sweep, each once.
pub fn merge(dirs: &[PathBuf]) -> anyhow::Result<Merged> {
    if dirs.is_empty() {
        anyhow::bail!("sweep merge: expected the folders of the shards to join");
    }
    let mut files = Vec::new();
    for d in dirs {
        files.push(read_shard(d)?);
    }
    let (first_path, first) = &files[0];
    let id = first.sweep.clone();
    let (n, algorithm) = sweep_of(first_path, &id)?;
    let jobs = id.altitudes_m.len() * id.days.len();
    let mut by_k: BTreeMap<usize, &Path> = BTreeMap::new();
    let mut rows: Vec<Option<SweepRow>> = vec![None; jobs];
    for (path, f) in &files {
        let shard = check_slice(first_path, &id, path, f, jobs, &mut by_k)?;
        for r in &f.rows {
            let row = place_row(path, r, &id, shard, jobs, algorithm)?;
            if rows[r.index].is_some() {
                anyhow::bail!("{}: row {} twice", path.display(), r.index);
            }
            rows[r.index] = Some(row);
        }
    }
    check_all_present(n, &by_k)?;
    // Every shard present with its expected rows, each row once: all are here.
    let rows: Vec<SweepRow> = rows.into_iter().flatten().collect();
    if rows.len() != jobs {
        anyhow::bail!("sweep merge: {} of {jobs} plans present", rows.len());
    }
    Ok(Merged {
        mission: id.mission.clone(),
        opts: SweepOptions {
            altitudes_m: id.altitudes_m.iter().map(|a| a.0).collect(),
            days: id.days.clone(),
            algorithm,
            seed: id.seed,
            threads: 0,
            deadline: crate::deadline::Deadline::none(),
        },
        rows,
    })
}

/// The number of shards and the algorithm of the sweep the first shard
/// (read from `first_path`) names.
fn sweep_of(first_path: &Path, id: &SweepId) -> anyhow::Result<(usize, Algorithm)> {
    let n = id.shards;
    if n == 0 || n > MAX_SHARDS {
        anyhow::bail!(
            "{}: sweep.shards = {n}, expected 1..={MAX_SHARDS}",
            first_path.display()
        );
    }
    let algorithm = Algorithm::from_name(&id.algorithm).ok_or_else(|| {
        anyhow::anyhow!(
            "{}: sweep.algorithm `{}` is not an algorithm this wxplan knows",
            first_path.display(),
            id.algorithm
        )
    })?;
    Ok((n, algorithm))
}

/// Checks that shard file `f` (read from `path`) is a slice of sweep `id`
/// not seen before (`by_k`, where it is recorded) with the rows its slice
/// of the `jobs` plans has; its shard.
fn check_slice<'a>(
    first_path: &Path,
    id: &SweepId,
    path: &'a Path,
    f: &ShardFile,
    jobs: usize,
    by_k: &mut BTreeMap<usize, &'a Path>,
) -> anyhow::Result<Shard> {
    let n = id.shards;
    if f.sweep != *id {
        anyhow::bail!(
            "{} and {} are slices of different sweeps ({}); expected shards of one `sweep --shard K/N` run",
            first_path.display(),
            path.display(),
            difference(id, &f.sweep)
        );
    }
    let shard = Shard { k: f.shard, n };
    if f.shard == 0 || f.shard > n {
        anyhow::bail!("{}: shard {} of {n}, expected 1..={n}", path.display(), f.shard);
    }
    if let Some(other) = by_k.insert(f.shard, path) {
        anyhow::bail!(
            "shard {}/{n} given twice: {} and {}",
            f.shard,
            other.display(),
            path.display()
        );
    }
    let expected = (0..jobs).filter(|&i| shard.owns(i)).count();
    if f.rows.len() != expected {
        anyhow::bail!(
            "{}: {} rows, expected {expected} for shard {}/{n} of {jobs} plans",
            path.display(),
            f.rows.len(),
            f.shard
        );
    }
    Ok(shard)
}

/// Row `r` of `shard` as a sweep row, checked to be one of the shard's
/// plans, at the altitude and on the day the sweep gives that plan.
fn place_row(
    path: &Path,
    r: &ShardRow,
    id: &SweepId,
    shard: Shard,
    jobs: usize,
    algorithm: Algorithm,
) -> anyhow::Result<SweepRow> {
    let n = shard.n;
    let (alt, day) = match (
        id.altitudes_m.get(r.index / id.days.len().max(1)),
        id.days.get(r.index % id.days.len().max(1)),
    ) {
        (Some(a), Some(d)) if r.index < jobs && shard.owns(r.index) => (a.0, *d),
        _ => anyhow::bail!(
            "{}: row {} does not belong to shard {}/{n} of {jobs} plans",
            path.display(),
            r.index,
            shard.k
        ),
    };
    if (r.altitude_m.0, r.day) != (alt, day) {
        anyhow::bail!(
            "{}: row {} is {} m on {}, expected {alt} m on {day}",
            path.display(),
            r.index,
            r.altitude_m.0,
            r.day
        );
    }
    Ok(r.row(algorithm, id.seed))
}

/// Checks that every shard 1..=n was given.
fn check_all_present(n: usize, by_k: &BTreeMap<usize, &Path>) -> anyhow::Result<()> {
    let missing: Vec<String> = (1..=n)
        .filter(|k| !by_k.contains_key(k))
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        anyhow::bail!(
            "sweep merge: shard{} {} of {n} missing (given: {})",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", "),
            by_k.keys().map(|k| k.to_string()).collect::<Vec<_>>().join(", ")
        );
    }
    Ok(())
}

/// What differs between two sweeps, in words.
pub(crate) fn difference(a: &SweepId, b: &SweepId) -> String {
    let mut out = Vec::new();
    if a.mission != b.mission || a.mission_hash != b.mission_hash {
        out.push(format!(
            "mission `{}` ({}) vs `{}` ({})",
            a.mission, a.mission_hash, b.mission, b.mission_hash
        ));
    }
    if a.altitudes_m != b.altitudes_m {
        out.push("altitudes".into());
    }
    if a.days != b.days {
        out.push("days".into());
    }
    if a.algorithm != b.algorithm {
        out.push(format!("algorithm {} vs {}", a.algorithm, b.algorithm));
    }
    if a.seed != b.seed {
        out.push(format!("seed {} vs {}", a.seed, b.seed));
    }
    if a.exempt_endpoints != b.exempt_endpoints {
        out.push("--exempt-endpoints".into());
    }
    if a.shards != b.shards {
        out.push(format!("{} vs {} shards", a.shards, b.shards));
    }
    out.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_cover_every_plan_once() {
        assert_eq!(Shard::parse("2/4"), Ok(Shard { k: 2, n: 4 }));
        for bad in ["0/4", "5/4", "4", "a/b", "1/0", "1/10001", ""] {
            assert!(Shard::parse(bad).unwrap_err().contains("K/N"), "{bad}");
        }
        let jobs: Vec<usize> = (0..10).collect();
        let mut seen = Vec::new();
        for k in 1..=4 {
            let s = Shard { k, n: 4 };
            let mine = s.select(&jobs);
            assert!(mine.len() == 2 || mine.len() == 3);
            seen.extend(mine.iter().map(|(i, _)| *i));
        }
        seen.sort_unstable();
        assert_eq!(seen, jobs);
    }

    #[test]
    fn numbers_read_back_exactly() {
        for x in [0.1, 1.0 / 3.0, 2_546.412_345_678_9, 1e-300, f64::MAX, 16.832_8] {
            let t = serde_json::to_string(&Exact(x)).expect("json");
            let back: Exact = serde_json::from_str(&t).expect("read");
            assert_eq!(back.0.to_bits(), x.to_bits(), "{t}");
        }
        assert!(serde_json::from_str::<Exact>("\"1,5\"").is_err());
    }

    #[test]
    fn the_hash_is_fnv1a() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
