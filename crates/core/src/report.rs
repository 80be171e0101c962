//! What `plan --json` and `grid --json` print (DESIGN section 5), and the
//! loading of a mission into a planning grid that every front end shares.

use std::path::Path;
use std::sync::Arc;

use serde::Serialize;

pub use crate::geo::LatLon;
use crate::grid::{Constraints, Metrics, PlanningGrid};
use crate::mission::Mission;
use crate::planner::{Fates, Outcome, Status};
use crate::smooth::Smoothed;
use crate::weather::WeatherSource;

/// A mission with its weather and its planning grid at take-off.
pub struct Setup {
    pub mission: Mission,
    pub source: Arc<dyn WeatherSource>,
    /// Index of the product in force at take-off.
    pub product: usize,
    pub grid: PlanningGrid,
}

impl Setup {
    /// Reads a mission file, opens its weather and builds the grid of the
    /// product in force at take-off. Errors name the file.
    pub fn load(path: &Path) -> anyhow::Result<Setup> {
        let mission = Mission::load(path)?;
        Setup::from_mission(mission)
    }

    pub fn from_mission(mission: Mission) -> anyhow::Result<Setup> {
        let source = crate::world::open_weather(&mission)?;
        let product = source.product_at(mission.route.takeoff);
        let grid = PlanningGrid::from_source(&mission, source.as_ref(), product).map_err(|error| {
            crate::world::WorldError::Grid {
                origin: mission.origin(),
                error,
            }
        })?;
        Ok(Setup {
            mission,
            source,
            product,
            grid,
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RowCol {
    pub row: usize,
    pub col: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathPoint {
    pub row: usize,
    pub col: usize,
    pub lat: f64,
    pub lon: f64,
}

/// `plan --json`: the keys of DESIGN section 5, then a few more that say how
/// the run ended.
#[derive(Debug, Clone, Serialize)]
pub struct PlanReport {
    pub mission: String,
    pub algorithm: String,
    pub seed: u64,
    pub feasible: bool,
    pub metrics: Metrics,
    pub constraints: Constraints,
    pub path: Vec<PathPoint>,
    pub smoothed: Vec<LatLon>,
    pub iterations: usize,
    pub elapsed_ms: f64,
    /// Beyond DESIGN: the planner's variant and settings.
    pub variant: String,
    /// Beyond DESIGN: how the run ended.
    pub status: Status,
    /// Beyond DESIGN: whether the smoothed curve stays clear of C4/C5 cells.
    pub smoothed_clear: bool,
    /// Beyond DESIGN: how the last iteration's drops ended.
    pub last_iteration: Fates,
    /// Beyond DESIGN: flight time over the optimum's, minus 1 (null when the
    /// optimum is unknown).
    pub gap_to_optimum: Option<f64>,
}

impl PlanReport {
    pub fn new(
        setup: &Setup,
        seed: u64,
        outcome: &Outcome,
        smoothed: &Smoothed,
        elapsed_ms: f64,
        optimum_h: Option<f64>,
    ) -> PlanReport {
        let g = &setup.grid;
        let (metrics, constraints, feasible, path) = match &outcome.best {
            Some(f) => (
                f.eval.metrics,
                f.eval.constraints,
                f.eval.feasible(),
                f.path
                    .iter()
                    .map(|&i| {
                        let (row, col) = g.rc(i);
                        PathPoint {
                            row,
                            col,
                            lat: g.lat[row],
                            lon: g.lon[col],
                        }
                    })
                    .collect(),
            ),
            None => (Metrics::default(), Constraints::default(), false, Vec::new()),
        };
        let gap = match (optimum_h, feasible) {
            (Some(o), true) if o > 0.0 => Some(metrics.flight_time_h / o - 1.0),
            _ => None,
        };
        PlanReport {
            mission: setup.mission.name.clone(),
            algorithm: outcome.algorithm.to_string(),
            seed,
            feasible,
            metrics,
            constraints,
            path,
            smoothed: smoothed.points.iter().map(|&(lat, lon)| LatLon { lat, lon }).collect(),
            iterations: outcome.iterations,
            elapsed_ms,
            variant: outcome.variant.clone(),
            status: outcome.status,
            smoothed_clear: smoothed.clear(),
            last_iteration: outcome.last_fates,
            gap_to_optimum: gap,
        }
    }
}

/// `grid --json`.
#[derive(Debug, Clone, Serialize)]
pub struct GridReport {
    pub lat: Vec<f64>,
    pub lon: Vec<f64>,
    pub altitude_m: f64,
    pub valid_time: String,
    pub airspeed_kmh: f64,
    pub moves: Vec<[i32; 2]>,
    pub p_min_km: f64,
    pub phi_max_deg: f64,
    pub l_max_km: f64,
    pub exempt_endpoints: bool,
    pub start: RowCol,
    pub dest: RowCol,
    pub t_c: Vec<Vec<Option<f64>>>,
    pub rh_pct: Vec<Vec<Option<f64>>>,
    pub u_ms: Vec<Vec<Option<f64>>>,
    pub v_ms: Vec<Vec<Option<f64>>>,
    pub ri: Vec<Vec<Option<f64>>>,
    pub ic: Vec<Vec<Option<f64>>>,
    pub dor: Vec<Vec<u8>>,
    pub risk: Vec<Vec<Option<f64>>>,
    /// Beyond DESIGN: `paper` or `triangle`.
    pub wind_model: crate::meteo::WindModel,
    /// Beyond DESIGN: why each cell may not be flown, or null.
    pub blocked: Vec<Vec<Option<crate::meteo::Infeasible>>>,
    /// Beyond DESIGN: where the weather came from.
    pub source: String,
}

impl GridReport {
    pub fn new(setup: &Setup) -> GridReport {
        let g = &setup.grid;
        let field = |f: &dyn Fn(&crate::grid::Cell) -> f64| -> Vec<Vec<Option<f64>>> {
            (0..g.rows)
                .map(|r| {
                    (0..g.cols)
                        .map(|c| {
                            let v = f(&g.cells[r * g.cols + c]);
                            v.is_finite().then_some(v)
                        })
                        .collect()
                })
                .collect()
        };
        let (sr, sc) = g.rc(g.start);
        let (dr, dc) = g.rc(g.dest);
        GridReport {
            lat: g.lat.clone(),
            lon: g.lon.clone(),
            altitude_m: g.params.altitude_m,
            valid_time: g.params.valid_time.to_rfc3339(),
            airspeed_kmh: g.params.airspeed_kmh,
            moves: g.moves.iter().map(|&(dr, dc)| [dr, dc]).collect(),
            p_min_km: g.params.p_min_km,
            phi_max_deg: g.params.phi_max_deg,
            l_max_km: g.params.l_max_km,
            exempt_endpoints: g.params.exempt_endpoints,
            start: RowCol { row: sr, col: sc },
            dest: RowCol { row: dr, col: dc },
            t_c: field(&|c| c.t_c),
            rh_pct: field(&|c| c.rh_pct),
            u_ms: field(&|c| c.u_ms),
            v_ms: field(&|c| c.v_ms),
            ri: field(&|c| c.ri),
            ic: field(&|c| c.ic),
            dor: (0..g.rows)
                .map(|r| (0..g.cols).map(|c| g.cells[r * g.cols + c].dor).collect())
                .collect(),
            risk: field(&|c| c.risk),
            wind_model: g.params.wind_model,
            blocked: (0..g.rows)
                .map(|r| (0..g.cols).map(|c| g.cells[r * g.cols + c].blocked).collect())
                .collect(),
            source: setup.source.info().description,
        }
    }
}
