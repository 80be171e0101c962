//! `w`: the plan in force written in every export format (QGC `.plan`,
//! WPL, GeoJSON, KML), made by the pipeline's [`wxplan_core::engine::flight_of`]
//! (a plan on the time-dependent graph at its levels, with its times).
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
use wxplan_core::engine::{self, FlightOf};
use wxplan_core::evolve::Point4;
use wxplan_core::export;
use wxplan_core::grid::PlanningGrid;
use wxplan_core::weather::WeatherSource;
use wxplan_core::world::World;

/// The world the console plans in (the runtime's), as the app holds it.
#[derive(Clone)]
pub struct WorldRef(pub Arc<dyn World>);

impl std::fmt::Debug for WorldRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("WorldRef")
    }
}

/// The plan `w` writes.
#[derive(Debug, Clone)]
pub struct PlanToWrite {
    pub grid: Arc<PlanningGrid>,
    pub path: Vec<usize>,
    /// The algorithm's name, or "flight" for the plan in force in fly mode.
    pub algorithm: &'static str,
    pub seed: u64,
    pub departure: DateTime<Utc>,
    /// Each point's level and time, for a run's plan on the time-dependent
    /// graph (none in fly mode: the flight's plan in force is frozen).
    pub timing: Option<Vec<Point4>>,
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
                timing: None,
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
            timing: best.timing.clone(),
        })
    }

    /// The plan in force made into its route and waypoints by the pipeline,
    /// with `ground_m` as home's elevation; the error is one line.
    pub fn made_plan(&self, fence: bool, ground_m: Option<f64>) -> Result<(PlanToWrite, export::Plan), String> {
        let p = self.plan_to_write()?;
        let grid_at = |k: usize, z: f64| match &self.world {
            Some(w) => w.0.weather_grid(k, z),
            None => Err(wxplan_core::world::WorldError::NoWeather),
        };
        let flight = engine::flight_of(&FlightOf {
            mission: &self.mission,
            grid_at: &grid_at,
            valid_times: &self.valid_times,
            base: &p.grid,
            path: &p.path,
            timing: p.timing.as_deref(),
            algorithm: p.algorithm,
            seed: p.seed,
            departure: p.departure,
            ground_m,
            fence,
        });
        let plan = flight.export.map_err(|e| e.to_string())?;
        Ok((p, plan))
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
    let (p, plan) = app.made_plan(true, ground_m)?;
    export::write_named(&plan, &app.mission, p.algorithm, p.seed, folder).map_err(|e| e.to_string())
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
