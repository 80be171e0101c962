//! What a flight reports: its track, replans, hazards and the figures of
//! Table 2 for the flown track (`fly --json`).

use super::*;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackPoint {
    pub t_h: f64,
    pub lat: f64,
    pub lon: f64,
    pub mode: Mode,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replan {
    pub t_h: f64,
    pub lat: f64,
    pub lon: f64,
    pub reason: Reason,
    /// Whether IIWD found a feasible path (if not, the UAV keeps its plan or
    /// keeps steering by the field, and asks again later).
    pub found: bool,
    /// Whether the plan was made on the evolving weather (the issued
    /// product's own forecasts from now on, `planning.weather =
    /// "evolving"`) rather than on the product frozen at its valid time.
    pub evolving: bool,
    pub iterations: usize,
    pub elapsed_ms: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HazardReport {
    pub name: String,
    pub lat: f64,
    pub lon: f64,
    pub radius_km: f64,
    pub core_km: f64,
    /// Closest approach of the flown track to the hazard's centre while it
    /// existed (null if the UAV never flew while it existed).
    pub min_distance_km: Option<f64>,
    pub entered_core: bool,
    /// The hazard as the UAV sensed it (rough sensing; null if it never
    /// did). The two above are measured on the true hazard.
    pub sensed: Option<SensedReport>,
}

/// The four figures of Table 2 for the flown track.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FlownMetrics {
    pub distance_km: f64,
    pub flight_time_h: f64,
    pub avg_speed_kmh: f64,
    pub risk_degree: f64,
}

/// `fly --json`.
#[derive(Debug, Clone, Serialize)]
pub struct FlightReport {
    pub reached: bool,
    pub track: Vec<TrackPoint>,
    pub replans: Vec<Replan>,
    pub hazards: Vec<HazardReport>,
    pub metrics: FlownMetrics,
    /// Beyond the issue: moves flown through cells the weather in force
    /// blocks (C4/C5), when a new product closed the way and no feasible
    /// replan was left.
    pub blocked_steps: usize,
    /// Beyond the issue: why the flight ended, when it did not reach.
    pub ended: String,
}
