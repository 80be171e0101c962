//! `w`: the plan in force written in every export format (QGC `.plan`,
//! WPL, GeoJSON, KML) through [`wxplan_core::export::write_current`].
//!
//! Which plan: in fly mode the flight's remaining plan, from the UAV's cell,
//! on the grid of the product in force, departing at the simulated time
//! now; otherwise the current run's best feasible path on the current grid,
//! departing at the mission's take-off (or, on a later product, at its valid
//! time). The reducer only picks it ([`App::plan_to_write`]); the runtime
//! writes the files and passes the outcome back as
//! [`super::Action::PlanWritten`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use chrono::{DateTime, Duration, Utc};

use super::App;
use wxplan_core::export;
use wxplan_core::grid::PlanningGrid;
use wxplan_core::weather::WeatherSource;

/// The plan `w` writes.
#[derive(Debug, Clone)]
pub struct PlanToWrite {
    pub grid: Arc<PlanningGrid>,
    pub path: Vec<usize>,
    /// The algorithm's name, or "flight" for the plan in force in fly mode.
    pub algorithm: &'static str,
    pub seed: u64,
    pub departure: DateTime<Utc>,
}

impl App {
    /// The plan `w` writes, or why there is none (one line).
    pub fn plan_to_write(&self) -> Result<PlanToWrite, String> {
        if let Some(fly) = &self.fly {
            let Some(s) = fly.snap.as_deref() else {
                return Err("no plan yet: the flight is taking off".into());
            };
            if s.end.is_some() {
                return Err("the flight has ended: no plan in force".into());
            }
            if s.remaining.len() < 2 {
                return Err("no plan in force from the UAV's cell".into());
            }
            return Ok(PlanToWrite {
                grid: s.grid.clone(),
                path: s.remaining.clone(),
                algorithm: "flight",
                seed: self.seed,
                departure: self.mission.route.takeoff + Duration::milliseconds((s.t_h * 3.6e6).round() as i64),
            });
        }
        let (Some(grid), Some(best)) = (&self.grid, &self.run.best) else {
            return Err("no plan yet: wait for the planner to find a path".into());
        };
        if !best.eval.feasible() {
            return Err("no feasible plan yet".into());
        }
        Ok(PlanToWrite {
            grid: grid.clone(),
            path: best.path.clone(),
            algorithm: self.run.algorithm.name(),
            seed: self.run.seed,
            departure: self.mission.route.takeoff.max(grid.params.valid_time),
        })
    }
}

/// Writes the plan in force into `folder` (fresh names, nothing
/// overwritten) and returns the paths, or a one-line error. `source` is the
/// weather the grid came from: its ground height at the plan's first cell
/// is home's elevation for relative altitudes, as `wxplan export` takes it
/// (0 without a source or where it has no terrain).
pub fn write(app: &App, folder: &Path, source: Option<&dyn WeatherSource>) -> Result<Vec<PathBuf>, String> {
    let p = app.plan_to_write()?;
    let ground_m = source.zip(p.path.first()).and_then(|(s, &home)| {
        let (lat, lon) = p.grid.latlon(home);
        s.column(s.product_at(p.grid.params.valid_time), lat, lon).surface_m
    });
    export::write_current(&export::Current {
        mission: &app.mission,
        grid: &p.grid,
        path: &p.path,
        algorithm: p.algorithm,
        seed: p.seed,
        departure: p.departure,
        ground_m,
        folder,
    })
    .map_err(|e| e.to_string())
}

/// The status line after `w`.
pub fn message(r: &Result<Vec<PathBuf>, String>) -> String {
    match r {
        Ok(paths) => {
            let dir = paths
                .first()
                .and_then(|p| p.parent())
                .map(|d| d.display().to_string())
                .unwrap_or_default();
            let names: Vec<String> = paths
                .iter()
                .filter_map(|p| p.file_name())
                .map(|n| n.to_string_lossy().into_owned())
                .collect();
            format!("plan written to {dir}: {}", names.join(", "))
        }
        Err(e) => format!("plan not written: {e}"),
    }
}
