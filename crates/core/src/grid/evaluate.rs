//! A path's evaluation against the grid's cells: C1-C5 and the paper's
//! Table 2 figures, computed from the cells alone (not from the edge table
//! the planners use), so it checks what they found.

use super::{PlanningGrid, haversine_km, heading};
use crate::meteo::{self, Infeasible};

impl PlanningGrid {
    /// Checks a path against C1-C5 and computes its metrics from the cells
    /// (independently of the edge table the planners use).
    pub fn evaluate(&self, path: &[usize]) -> Evaluation {
        let mut distance = 0.0;
        let mut time = 0.0;
        let mut risk = 0.0;
        let mut min_step = true;
        let mut max_turn = true;
        let mut icing = true;
        let mut convection = true;
        let mut connected = path.len() >= 2 && path.first() == Some(&self.start) && path.last() == Some(&self.dest);
        let mut seen = vec![false; self.n_cells()];
        let mut prev_move: Option<usize> = None;
        for (i, &idx) in path.iter().enumerate() {
            if idx >= self.n_cells() {
                connected = false;
                break;
            }
            if seen[idx] {
                connected = false;
            }
            seen[idx] = true;
            let cell = &self.cells[idx];
            let exempt =
                (self.params.exempt_endpoints && (i == 0 || i + 1 == path.len())) || (self.in_flight && i == 0);
            if !exempt {
                if cell.ic.is_nan() || cell.ic / 100.0 > 0.5 {
                    icing = false;
                }
                if cell.dor > 2 {
                    convection = false;
                }
                if matches!(
                    cell.blocked,
                    Some(Infeasible::NoData | Infeasible::BelowGround | Infeasible::Hazard)
                ) {
                    connected = false;
                }
            }
            if i > 0 {
                risk += if cell.risk.is_finite() { cell.risk } else { 0.0 };
            }
            if i + 1 < path.len() {
                let next = path[i + 1];
                if next >= self.n_cells() {
                    connected = false;
                    break;
                }
                let Some(m) = self.move_between(idx, next) else {
                    connected = false;
                    continue;
                };
                let (la1, lo1) = self.latlon(idx);
                let (la2, lo2) = self.latlon(next);
                let d = haversine_km(la1, lo1, la2, lo2);
                if d < self.params.p_min_km {
                    min_step = false;
                }
                let theta = heading(la1, lo1, la2, lo2);
                let vg = meteo::ground_speed(
                    self.params.airspeed_kmh,
                    cell.u_ms,
                    cell.v_ms,
                    theta,
                    self.params.wind_model,
                );
                if vg.is_nan() || vg <= 0.0 {
                    connected = false;
                }
                distance += d;
                time += d / vg;
                if !self.turn_ok(prev_move, m) {
                    max_turn = false;
                }
                prev_move = Some(m);
            }
        }
        let max_range = distance <= self.params.l_max_km;
        let constraints = Constraints {
            min_step,
            max_turn,
            max_range,
            icing,
            convection,
        };
        Evaluation {
            metrics: Metrics {
                distance_km: distance,
                flight_time_h: time,
                avg_speed_kmh: if time > 0.0 { distance / time } else { 0.0 },
                risk_degree: risk,
            },
            constraints,
            connected,
        }
    }
}

/// The four figures of the paper's Table 2.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Metrics {
    pub distance_km: f64,
    pub flight_time_h: f64,
    pub avg_speed_kmh: f64,
    pub risk_degree: f64,
}

/// C1-C5, each true when it holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct Constraints {
    pub min_step: bool,
    pub max_turn: bool,
    pub max_range: bool,
    pub icing: bool,
    pub convection: bool,
}

impl Constraints {
    pub fn all(&self) -> bool {
        self.min_step && self.max_turn && self.max_range && self.icing && self.convection
    }
}

/// A path's metrics and constraints.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Evaluation {
    pub metrics: Metrics,
    pub constraints: Constraints,
    /// Start to destination by moves of the move set, no cell twice, every
    /// ground speed positive, no cell without data.
    pub connected: bool,
}

impl Evaluation {
    pub fn feasible(&self) -> bool {
        self.connected && self.constraints.all()
    }
}
