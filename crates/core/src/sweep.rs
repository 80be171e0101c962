//! The paper's altitude study (Figs. 9-12), measured: one plan per flight
//! altitude and take-off day, as CSV, four SVG figures and a summary of the
//! trends.
//!
//! Each (altitude, day) is the mission with its altitude and take-off date
//! replaced (the take-off time of day is the mission's), its weather opened
//! at that take-off and its grid built at the product in force then. The
//! planner runs with the given seed; the exact optimum runs too, for the gap.
//! A take-off whose grid cannot be built (an endpoint in icing, say) is a row
//! with the reason and no metrics. The rows are computed on a rayon pool and
//! come back in (altitude, day) order, the same whatever the thread count.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context;
use chrono::{NaiveDate, TimeZone, Utc};
use rayon::prelude::*;

use crate::deadline::{Deadline, TimedOut};
use crate::engine::{self, Request};
use crate::grid::Metrics;
use crate::mission::Mission;
use crate::planner::{Algorithm, Status};
use crate::report::Setup;

/// What to sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    pub altitudes_m: Vec<f64>,
    pub days: Vec<NaiveDate>,
    pub algorithm: Algorithm,
    pub seed: u64,
    /// Worker threads; 0 for one per core.
    pub threads: usize,
    /// A wall-clock limit (`--timeout`): past it the plans under way stop,
    /// are not kept as rows, and the sweep ends [`TimedOut`] (the journal
    /// keeps what finished; `--resume` plans the rest).
    pub deadline: Deadline,
}

/// One plan of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    pub altitude_m: f64,
    pub day: NaiveDate,
    /// The take-off, RFC 3339.
    pub takeoff: String,
    /// The valid time of the product planned on (empty without a grid).
    pub valid_time: String,
    pub algorithm: Algorithm,
    pub seed: u64,
    /// `done`, `no-feasible-path`, `effort-limit`, or `error`.
    pub status: String,
    /// The planner's path, when it is feasible.
    pub metrics: Option<Metrics>,
    /// The optimum's flight time, when proven.
    pub optimum_h: Option<f64>,
    /// Share of the grid's cells that may not be flown (C4, C5, no data).
    pub blocked_frac: Option<f64>,
    /// Why there is no grid, for `error` rows.
    pub note: String,
}

/// Parses `A..B` (inclusive, YYYY-MM-DD) or a single date.
pub fn parse_days(s: &str) -> Result<Vec<NaiveDate>, String> {
    let err = || format!("expected days as YYYY-MM-DD..YYYY-MM-DD, got `{s}`");
    let parse = |t: &str| NaiveDate::parse_from_str(t.trim(), "%Y-%m-%d").map_err(|_| err());
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => (parse(a)?, parse(b)?),
        None => (parse(s)?, parse(s)?),
    };
    if b < a {
        return Err(format!("the last day {b} is before the first {a}"));
    }
    let n = (b - a).num_days() + 1;
    if n > 366 {
        return Err(format!("{n} days is more than a year; expected a shorter range"));
    }
    Ok(a.iter_days().take(n as usize).collect())
}

/// The most altitudes a sweep takes.
pub const MAX_ALTITUDES: usize = 1_000;
/// The most plans (altitudes x days) a sweep makes.
pub const MAX_PLANS: usize = 20_000;

/// Refuses a sweep of more than [`MAX_PLANS`] plans, before any is made.
pub fn check_plans(altitudes: usize, days: usize) -> Result<(), String> {
    let n = altitudes.saturating_mul(days);
    if n > MAX_PLANS {
        return Err(format!(
            "{altitudes} altitudes x {days} days is {n} plans, more than {MAX_PLANS} (the most a sweep makes); split it with --shard or fewer --altitudes/--days"
        ));
    }
    Ok(())
}

/// Parses `2000,3000,...` (metres), at most [`MAX_ALTITUDES`] of them.
pub fn parse_altitudes(s: &str) -> Result<Vec<f64>, String> {
    let n = s.split(',').count();
    if n > MAX_ALTITUDES {
        return Err(format!(
            "{n} altitudes is more than {MAX_ALTITUDES} (the most a sweep takes)"
        ));
    }
    let mut out = Vec::new();
    for part in s.split(',') {
        let v: f64 = part
            .trim()
            .parse()
            .map_err(|_| format!("expected altitudes in metres separated by commas, got `{part}`"))?;
        if !(v.is_finite() && (0.0..=20000.0).contains(&v)) {
            return Err(format!("expected an altitude in 0..20000 m, got {v}"));
        }
        if !out.contains(&v) {
            out.push(v);
        }
    }
    if out.is_empty() {
        return Err("expected at least one altitude".into());
    }
    Ok(out)
}

/// One plan of the sweep; `None` when the deadline stopped it.
fn plan_one(mission: &Mission, alt: f64, day: NaiveDate, opts: &SweepOptions) -> Option<SweepRow> {
    let takeoff = Utc.from_utc_datetime(&day.and_time(mission.route.takeoff.time()));
    let mut row = SweepRow {
        altitude_m: alt,
        day,
        takeoff: takeoff.to_rfc3339(),
        valid_time: String::new(),
        algorithm: opts.algorithm,
        seed: opts.seed,
        status: "error".into(),
        metrics: None,
        optimum_h: None,
        blocked_frac: None,
        note: String::new(),
    };
    // The mission flown that day at that altitude: its weather is the
    // forecast issued at the day's take-off, planned through the one
    // pipeline (`engine::plan`, with the optimum as the yardstick).
    let mut m = mission.clone();
    m.route.takeoff = takeoff;
    m.route.altitude_m = alt;
    let mut setup = match Setup::from_mission(m) {
        Ok(s) => s,
        Err(e) => {
            row.note = format!("{e:#}");
            return Some(row);
        }
    };
    let g = &setup.grid;
    row.valid_time = g.params.valid_time.to_rfc3339();
    row.blocked_frac = Some(g.cells.iter().filter(|c| c.blocked.is_some()).count() as f64 / g.n_cells() as f64);
    let req = Request {
        algo: opts.algorithm,
        seed: opts.seed,
        optimum: true,
        fence: false,
        route: false,
        deadline: opts.deadline,
    };
    let planned = match engine::prepare(&mut setup, opts.algorithm, None).and_then(|()| engine::plan(&setup, &req)) {
        Ok(p) => p,
        Err(e) if e.is::<TimedOut>() => return None,
        Err(e) => {
            row.note = format!("{e:#}");
            return Some(row);
        }
    };
    row.optimum_h = planned.optimum_h;
    row.metrics = planned.feasible().map(|f| f.eval.metrics);
    let out = &planned.outcome;
    row.status = match out.status {
        Status::Done if row.metrics.is_some() => "done",
        Status::Done | Status::NoFeasiblePath => "no-feasible-path",
        Status::EffortLimit { .. } => "effort-limit",
        Status::Cancelled => "cancelled",
    }
    .into();
    Some(row)
}

/// The (altitude, day) plans of a sweep, in its order (altitude-major);
/// `sweep --shard` numbers them so ([`crate::shard`]).
pub fn jobs(opts: &SweepOptions) -> Vec<(f64, NaiveDate)> {
    opts.altitudes_m
        .iter()
        .flat_map(|&a| opts.days.iter().map(move |&d| (a, d)))
        .collect()
}

/// Plans every (altitude, day); `on_row(done, total)` after each.
pub fn sweep(
    mission: &Mission,
    opts: &SweepOptions,
    on_row: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> anyhow::Result<Vec<SweepRow>> {
    sweep_jobs(mission, opts, &jobs(opts), on_row)
}

/// Plans the given (altitude, day) plans of a sweep (a slice of
/// [`jobs`]), in their order; `on_row(done, total)` after each.
pub fn sweep_jobs(
    mission: &Mission,
    opts: &SweepOptions,
    jobs: &[(f64, NaiveDate)],
    on_row: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> anyhow::Result<Vec<SweepRow>> {
    let total = jobs.len();
    let done = AtomicUsize::new(0);
    sweep_each(mission, opts, jobs, &|_, _| {
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(f) = on_row {
            f(n, total);
        }
        Ok(())
    })
}

/// Plans the given (altitude, day) plans of a sweep, in their order, and
/// hands each row to `each(position in jobs, row)` as it finishes (the
/// journal keeps it there); an error from `each` stops the sweep.
pub fn sweep_each(
    mission: &Mission,
    opts: &SweepOptions,
    jobs: &[(f64, NaiveDate)],
    each: &(dyn Fn(usize, &SweepRow) -> anyhow::Result<()> + Sync),
) -> anyhow::Result<Vec<SweepRow>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .with_context(|| format!("cannot start {} worker threads", opts.threads))?;
    pool.install(|| {
        jobs.par_iter()
            .enumerate()
            .map(|(k, &(a, d))| {
                let row = plan_one(mission, a, d, opts).ok_or_else(|| TimedOut::after(&opts.deadline))?;
                each(k, &row)?;
                Ok(row)
            })
            .collect()
    })
}

fn opt_num(v: Option<f64>, prec: usize) -> String {
    v.map(|x| format!("{x:.prec$}")).unwrap_or_default()
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace('\n', " "))
    } else {
        s.to_string()
    }
}

/// The rows as CSV, one header line.
pub fn to_csv(rows: &[SweepRow]) -> String {
    let mut out = String::from(
        "altitude_m,day,takeoff,valid_time,algorithm,seed,status,feasible,distance_km,flight_time_h,avg_speed_kmh,risk_degree,optimum_h,gap_to_optimum,blocked_frac,note\n",
    );
    for r in rows {
        let m = r.metrics.as_ref();
        let gap = match (m, r.optimum_h) {
            (Some(m), Some(o)) if o > 0.0 => Some(m.flight_time_h / o - 1.0),
            _ => None,
        };
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.altitude_m,
            r.day,
            r.takeoff,
            r.valid_time,
            r.algorithm.name(),
            r.seed,
            r.status,
            m.is_some(),
            opt_num(m.map(|m| m.distance_km), 3),
            opt_num(m.map(|m| m.flight_time_h), 5),
            opt_num(m.map(|m| m.avg_speed_kmh), 3),
            opt_num(m.map(|m| m.risk_degree), 4),
            opt_num(r.optimum_h, 5),
            opt_num(gap, 6),
            opt_num(r.blocked_frac, 4),
            csv_field(&r.note),
        );
    }
    out
}

/// One of the four figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Figure {
    Distance,
    FlightTime,
    AvgSpeed,
    RiskDegree,
}

impl Figure {
    pub const ALL: [Figure; 4] = [
        Figure::Distance,
        Figure::FlightTime,
        Figure::AvgSpeed,
        Figure::RiskDegree,
    ];

    pub fn file_name(self) -> &'static str {
        match self {
            Figure::Distance => "distance.svg",
            Figure::FlightTime => "flight_time.svg",
            Figure::AvgSpeed => "avg_speed.svg",
            Figure::RiskDegree => "risk_degree.svg",
        }
    }

    fn title(self) -> &'static str {
        match self {
            Figure::Distance => "Flight distance by take-off day (Fig. 9)",
            Figure::FlightTime => "Flight time by take-off day (Fig. 10)",
            Figure::AvgSpeed => "Average flight speed by take-off day (Fig. 11)",
            Figure::RiskDegree => "Total risk degree by take-off day (Fig. 12)",
        }
    }

    fn unit(self) -> &'static str {
        match self {
            Figure::Distance => "distance (km)",
            Figure::FlightTime => "flight time (h)",
            Figure::AvgSpeed => "average speed (km/h)",
            Figure::RiskDegree => "risk degree",
        }
    }

    fn value(self, m: &Metrics) -> f64 {
        match self {
            Figure::Distance => m.distance_km,
            Figure::FlightTime => m.flight_time_h,
            Figure::AvgSpeed => m.avg_speed_kmh,
            Figure::RiskDegree => m.risk_degree,
        }
    }
}

/// Writes one figure as SVG (see [`figure_svg`]) to `path`, whole or not at
/// all, over an existing file only with `force`, never through a link.
pub fn write_figure(
    rows: &[SweepRow],
    opts: &SweepOptions,
    fig: Figure,
    path: &Path,
    force: bool,
) -> anyhow::Result<()> {
    let svg = figure_text(rows, opts, fig, path)?;
    Ok(crate::files::write::write_file(path, svg.as_bytes(), force)?)
}

/// A figure's SVG, or an error naming the file it was for.
fn figure_text(rows: &[SweepRow], opts: &SweepOptions, fig: Figure, path: &Path) -> anyhow::Result<String> {
    figure_svg(rows, opts, fig).map_err(|e| anyhow::anyhow!("{}: cannot draw the figure: {e}", path.display()))
}

/// One figure as SVG text: the metric against the day, one line per
/// altitude (a day without a feasible plan breaks the line).
pub fn figure_svg(rows: &[SweepRow], opts: &SweepOptions, fig: Figure) -> Result<String, String> {
    use plotters::prelude::*;
    let days = &opts.days;
    let vals: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.metrics.as_ref().map(|m| fig.value(m)))
        .collect();
    let (lo, hi) = vals
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo.is_finite() {
        let pad = ((hi - lo) * 0.08).max(hi.abs() * 0.01).max(1e-3);
        (lo - pad, hi + pad)
    } else {
        (0.0, 1.0)
    };
    let mut svg = String::new();
    let draw = |svg: &mut String| -> Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::with_string(svg, (960, 520)).into_drawing_area();
        root.fill(&WHITE)?;
        // The legend gets its own strip on the right, clear of the lines.
        let (plot, legend) = root.split_horizontally(850);
        let n = days.len();
        let mut chart = ChartBuilder::on(&plot)
            .caption(fig.title(), ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), lo..hi)?;
        let label = |x: &f64| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < n {
                days[k as usize].format("%m-%d").to_string()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_labels(n.max(2))
            .x_label_formatter(&label)
            .x_desc("take-off day (UTC)")
            .y_desc(fig.unit())
            .draw()?;
        for (k, &alt) in opts.altitudes_m.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            let pts: Vec<Option<(f64, f64)>> = days
                .iter()
                .enumerate()
                .map(|(i, d)| {
                    rows.iter()
                        .find(|r| r.altitude_m == alt && r.day == *d)
                        .and_then(|r| r.metrics.as_ref())
                        .map(|m| (i as f64, fig.value(m)))
                })
                .collect();
            for run in pts.split(|p| p.is_none()) {
                let seg: Vec<(f64, f64)> = run.iter().flatten().copied().collect();
                chart.draw_series(LineSeries::new(seg.clone(), color.stroke_width(2)))?;
                chart.draw_series(seg.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
            }
            let y = 60 + 22 * k as i32;
            legend.draw(&PathElement::new(vec![(4, y), (28, y)], color.stroke_width(2)))?;
            legend.draw(&Circle::new((16, y), 3, color.filled()))?;
            legend.draw(&Text::new(format!("{alt:.0} m"), (34, y - 7), ("sans-serif", 14)))?;
        }
        root.present()?;
        Ok(())
    };
    draw(&mut svg).map_err(|e| e.to_string())?;
    Ok(svg)
}

/// The files a sweep writes into `dir`: `sweep.csv` and the four figures.
pub fn output_paths(dir: &Path) -> Vec<PathBuf> {
    output_names().iter().map(|n| dir.join(n)).collect()
}

/// Refuses, before a sweep runs, outputs it could not write: an `--out`
/// that is a symbolic link or not a folder, an existing file without
/// `force`, a link, a folder in the way. A missing `dir` is fine (it is
/// created).
pub fn check_outputs(dir: &Path, force: bool) -> anyhow::Result<()> {
    if !crate::files::write::check_folder(dir)? {
        return Ok(());
    }
    for p in output_paths(dir) {
        crate::files::write::check_target(&p, force)?;
    }
    Ok(())
}

/// Writes `sweep.csv` and the four figures into `dir` as one set (whole or
/// none of it: [`crate::files::write::write_set`]), over existing files
/// only with `force`, never through a link; returns the paths.
pub fn write_outputs(rows: &[SweepRow], opts: &SweepOptions, dir: &Path, force: bool) -> anyhow::Result<Vec<PathBuf>> {
    crate::files::write::make_folder(dir)?;
    check_outputs(dir, force)?;
    let paths = output_paths(dir);
    let mut texts = vec![to_csv(rows)];
    for (fig, p) in Figure::ALL.iter().zip(&paths[1..]) {
        texts.push(figure_text(rows, opts, *fig, p)?);
    }
    let names = output_names();
    let files: Vec<(&str, &[u8])> = names.iter().copied().zip(texts.iter().map(|t| t.as_bytes())).collect();
    Ok(crate::files::write::write_set(dir, &files, force)?)
}

/// The names of the files a sweep writes: `sweep.csv` and the figures.
pub fn output_names() -> Vec<&'static str> {
    std::iter::once("sweep.csv")
        .chain(Figure::ALL.iter().map(|f| f.file_name()))
        .collect()
}

/// Per altitude: means over the days with a feasible plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AltitudeMeans {
    pub altitude_m: f64,
    pub feasible: usize,
    pub days: usize,
    pub metrics: Option<Metrics>,
}

/// The means of each altitude, in the order of the options.
pub fn altitude_means(rows: &[SweepRow], opts: &SweepOptions) -> Vec<AltitudeMeans> {
    opts.altitudes_m
        .iter()
        .map(|&alt| {
            let ms: Vec<Metrics> = rows
                .iter()
                .filter(|r| r.altitude_m == alt)
                .filter_map(|r| r.metrics)
                .collect();
            let n = ms.len() as f64;
            let mean = |f: fn(&Metrics) -> f64| ms.iter().map(f).sum::<f64>() / n;
            AltitudeMeans {
                altitude_m: alt,
                feasible: ms.len(),
                days: opts.days.len(),
                metrics: (!ms.is_empty()).then(|| Metrics {
                    distance_km: mean(|m| m.distance_km),
                    flight_time_h: mean(|m| m.flight_time_h),
                    avg_speed_kmh: mean(|m| m.avg_speed_kmh),
                    risk_degree: mean(|m| m.risk_degree),
                }),
            }
        })
        .collect()
}

/// Of the pairs (lower altitude, higher altitude) flown on the same day,
/// how many have the higher one's value above the lower one's, and how many
/// were compared.
fn pairs_rising(rows: &[SweepRow], opts: &SweepOptions, f: fn(&Metrics) -> f64) -> (usize, usize) {
    let mut alts = opts.altitudes_m.clone();
    alts.sort_by(f64::total_cmp);
    let (mut up, mut n) = (0, 0);
    for d in &opts.days {
        let at = |a: f64| {
            rows.iter()
                .find(|r| r.altitude_m == a && r.day == *d)
                .and_then(|r| r.metrics)
        };
        for (i, &a) in alts.iter().enumerate() {
            for &b in &alts[i + 1..] {
                if let (Some(ma), Some(mb)) = (at(a), at(b)) {
                    n += 1;
                    up += usize::from(f(&mb) > f(&ma));
                }
            }
        }
    }
    (up, n)
}

/// A short text summary of the trends the sweep measured.
pub fn summary(rows: &[SweepRow], opts: &SweepOptions) -> Vec<String> {
    let mut out = Vec::new();
    let means = altitude_means(rows, opts);
    out.push(format!(
        "{} by altitude (means over the days with a feasible plan):",
        opts.algorithm.name()
    ));
    out.push(format!(
        "{:>10} {:>9} {:>12} {:>14} {:>12} {:>8}",
        "altitude", "feasible", "distance km", "flight time h", "speed km/h", "risk"
    ));
    for a in &means {
        match a.metrics {
            Some(m) => out.push(format!(
                "{:>8.0} m {:>9} {:>12.1} {:>14.3} {:>12.2} {:>8.3}",
                a.altitude_m,
                format!("{}/{}", a.feasible, a.days),
                m.distance_km,
                m.flight_time_h,
                m.avg_speed_kmh,
                m.risk_degree
            )),
            None => out.push(format!("{:>8.0} m {:>9}", a.altitude_m, format!("0/{}", a.days))),
        }
    }
    let trend = |name: &str, f: fn(&Metrics) -> f64| {
        let (up, n) = pairs_rising(rows, opts, f);
        if n == 0 {
            return format!("{name}: no day with two feasible altitudes to compare");
        }
        let share = up as f64 / n as f64;
        let word = if share >= 0.75 {
            "rises with altitude"
        } else if share <= 0.25 {
            "falls with altitude"
        } else {
            "shows no consistent trend with altitude"
        };
        format!(
            "{name} {word}: the higher of two altitudes on the same day has the larger value in {up} of {n} pairs ({:.0} %)",
            100.0 * share
        )
    };
    out.push(trend("average speed", |m| m.avg_speed_kmh));
    out.push(trend("flight time", |m| m.flight_time_h));
    out.push(trend("risk degree", |m| m.risk_degree));
    out.push(trend("distance", |m| m.distance_km));
    // Days: the fastest and slowest by mean flight time over the altitudes,
    // among the days on which every altitude has a feasible plan.
    let common: Vec<(NaiveDate, f64)> = opts
        .days
        .iter()
        .filter_map(|d| {
            let v: Vec<f64> = opts
                .altitudes_m
                .iter()
                .map(|&a| {
                    rows.iter()
                        .find(|r| r.altitude_m == a && r.day == *d)
                        .and_then(|r| r.metrics.map(|m| m.flight_time_h))
                })
                .collect::<Option<Vec<f64>>>()?;
            Some((*d, v.iter().sum::<f64>() / v.len() as f64))
        })
        .collect();
    let fastest = common.iter().min_by(|a, b| a.1.total_cmp(&b.1));
    let slowest = common.iter().max_by(|a, b| a.1.total_cmp(&b.1));
    match (fastest, slowest) {
        (Some(f), Some(s)) if common.len() > 1 => out.push(format!(
            "take-off day matters: on the {} days with a feasible plan at every altitude, the mean flight time over the altitudes ranges from {:.2} h ({}) to {:.2} h ({})",
            common.len(),
            f.1,
            f.0,
            s.1,
            s.0
        )),
        _ => out.push("fewer than two days have a feasible plan at every altitude".into()),
    }
    let errors: Vec<&SweepRow> = rows.iter().filter(|r| r.status == "error").collect();
    if !errors.is_empty() {
        out.push(format!(
            "{} take-offs had no grid (see the note column), e.g. {} m on {}: {}",
            errors.len(),
            errors[0].altitude_m,
            errors[0].day,
            errors[0].note
        ));
    }
    let infeasible = rows.iter().filter(|r| r.status == "no-feasible-path").count();
    if infeasible > 0 {
        out.push(format!("{infeasible} take-offs had no feasible path"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn days_and_altitudes_parse_and_errors_say_what_was_expected() {
        let d = parse_days("2020-05-30..2020-06-02").expect("days");
        assert_eq!(d.len(), 4);
        assert_eq!(d[3].to_string(), "2020-06-02");
        assert_eq!(parse_days("2020-05-26").map(|d| d.len()), Ok(1));
        assert!(parse_days("2020-06-02..2020-05-30").is_err());
        assert!(parse_days("yesterday").unwrap_err().contains("YYYY-MM-DD"));
        assert_eq!(parse_altitudes("2000, 3000,2000"), Ok(vec![2000.0, 3000.0]));
        assert!(parse_altitudes("2000,high").unwrap_err().contains("high"));
        assert!(parse_altitudes("-5").is_err());
    }

    #[test]
    fn csv_quotes_notes_and_leaves_missing_numbers_empty() {
        let row = SweepRow {
            altitude_m: 2000.0,
            day: NaiveDate::from_ymd_opt(2020, 5, 26).expect("date"),
            takeoff: "2020-05-26T00:00:00+00:00".into(),
            valid_time: String::new(),
            algorithm: Algorithm::Iiwd,
            seed: 1,
            status: "error".into(),
            metrics: None,
            optimum_h: None,
            blocked_frac: None,
            note: "route.dest: icing, \"blocked\"".into(),
        };
        let csv = to_csv(&[row]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].split(',').count(), 16);
        assert!(
            lines[1].ends_with(",,,,,,,\"route.dest: icing, \"\"blocked\"\"\""),
            "{}",
            lines[1]
        );
    }
}
