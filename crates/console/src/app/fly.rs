//! Fly mode: a simulated flight (`wxplan_core::flight`) on a worker thread, as the
//! console's state sees it.
//!
//! `p` starts a flight from the mission's take-off (at the console's flight
//! level and seed), pauses and resumes it; `P` leaves fly mode. The worker
//! publishes [`FlightSnapshot`]s tagged with the flight's id (latest wins);
//! the reducer keeps the newest one of the current flight and drops the
//! rest. `>` / `<` change the time speed-up (simulated hours per wall
//! second), `H` places a sudden hazard at the cursor (`{` / `}` change its
//! radius; its core is [`CORE_FRACTION`] of it), and `f` releases the next
//! forecast product early. Keys that would change the plan under the flight
//! (hazard cells, level, algorithm, restart, previous product) say to leave
//! fly mode first.

use std::sync::Arc;

use super::{App, Command, Effect};
use wxplan_core::flight::{End, FlightReport, Forces, Hazard, Mode as FlightMode};
use wxplan_core::grid::{PlanningGrid, haversine_km};

/// Time speed-ups of `<` / `>`: simulated hours per wall-clock second.
pub const SPEEDS_H_PER_S: [f64; 9] = [0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0];
/// The speed-up a console starts with (1 h/s).
pub const DEFAULT_SPEED: usize = 3;

/// Influence radii of `{` / `}` for sudden hazards (km).
pub const HAZARD_RADII_KM: [f64; 7] = [50.0, 75.0, 100.0, 150.0, 200.0, 250.0, 300.0];
/// The radius a console starts with (150 km).
pub const DEFAULT_RADIUS: usize = 3;
/// A sudden hazard's core as a fraction of its radius (the demo events
/// files use about a third).
pub const CORE_FRACTION: f64 = 0.35;
/// Distance (km) the UAV must keep outside a new hazard's core for `H` to
/// place it: nearer, it could not get out.
pub const PLACE_MARGIN_KM: f64 = 10.0;

/// A flight for the runtime to start (replacing any other).
#[derive(Debug, Clone, PartialEq)]
pub struct FlightRequest {
    pub run_id: u64,
    pub seed: u64,
    pub altitude_m: f64,
    pub speed_h_per_s: f64,
    /// The operator's hazards (`x`), flown as hazards from take-off.
    pub hazards: Vec<Hazard>,
    /// A live flight: the vehicle on the link replaces the simulated UAV
    /// (its fixes arrive as [`FlyCmd::Vehicle`]; the flight never steps
    /// by itself).
    pub live: bool,
}

/// A position of the vehicle, as a live flight takes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleFix {
    pub lat: f64,
    pub lon: f64,
    /// Compass degrees, when the vehicle gives or implies one.
    pub heading_deg: Option<f64>,
    /// The vehicle's clock (ms since boot): the flight's time runs with it.
    pub time_boot_ms: u32,
}

/// The operator's hazard cells (`x`) as the flight's hazards: centred on
/// the cell, the core half a cell across, sensed a cell away.
pub fn operator_hazards(grid: &PlanningGrid, cells: impl IntoIterator<Item = usize>) -> Vec<Hazard> {
    let spacing_km = if grid.rows > 1 {
        haversine_km(grid.lat[0], grid.lon[0], grid.lat[1], grid.lon[0])
    } else {
        50.0
    };
    cells
        .into_iter()
        .filter(|&i| i < grid.n_cells())
        .map(|i| {
            let (r, c) = grid.rc(i);
            let (lat, lon) = grid.latlon(i);
            Hazard {
                name: format!("x r{r} c{c}"),
                lat,
                lon,
                radius_km: spacing_km,
                core_km: 0.5 * spacing_km,
                appears_h: 0.0,
                lasts_h: None,
                drift_kmh: None,
            }
        })
        .collect()
}

/// What the console asks of a running flight.
#[derive(Debug, Clone, PartialEq)]
pub enum FlyCmd {
    AddHazard(Hazard),
    ReleaseForecast,
    SetPaused(bool),
    SetSpeed(f64),
    /// Live flight: the vehicle is here now.
    Vehicle(VehicleFix),
}

/// The flight after some step, as the worker publishes it.
#[derive(Debug, Clone)]
pub struct FlightSnapshot {
    pub run_id: u64,
    /// Steps taken (moves and replans).
    pub steps: usize,
    pub t_h: f64,
    pub mode: FlightMode,
    /// The UAV's cell.
    pub cell: usize,
    /// The flown cells, from take-off, one per move.
    pub cells: Vec<usize>,
    /// The rest of the current plan, from the UAV's cell.
    pub remaining: Vec<usize>,
    /// Every plan flown, with the hour it began; the last is the current.
    pub plans: Vec<(f64, Vec<usize>)>,
    /// The forces at the UAV while it senses a hazard (formulas 25-27).
    pub forces: Option<Forces>,
    /// Every hazard, from the events file and from `H` (drawn while active).
    pub hazards: Vec<Hazard>,
    /// The grid of the product in force.
    pub grid: Arc<PlanningGrid>,
    /// The reference (issue) time of the product in force, when known.
    pub reference_time: Option<chrono::DateTime<chrono::Utc>>,
    /// Track, replans, closest approaches and metrics so far.
    pub report: FlightReport,
    pub end: Option<End>,
}

/// The current flight as the console knows it.
#[derive(Debug, Clone)]
pub struct Fly {
    pub id: u64,
    pub paused: bool,
    pub snap: Option<Box<FlightSnapshot>>,
    pub failed: Option<String>,
    /// Sudden hazards placed with `H`, for their names.
    pub placed: usize,
    /// The vehicle flies it (see [`FlightRequest::live`]).
    pub live: bool,
    /// The last fix passed to a live flight.
    pub last_fix: Option<VehicleFix>,
}

impl Fly {
    fn new(id: u64, live: bool) -> Fly {
        Fly {
            id,
            paused: false,
            snap: None,
            failed: None,
            placed: 0,
            live,
            last_fix: None,
        }
    }

    /// The flight has reached, been abandoned or failed.
    pub fn ended(&self) -> bool {
        self.failed.is_some() || self.snap.as_ref().is_some_and(|s| s.end.is_some())
    }

    /// One or two words for the status line.
    pub fn label(&self) -> String {
        match (&self.failed, self.snap.as_deref()) {
            (Some(_), _) => "flight failed".into(),
            (None, None) => "taking off".into(),
            (None, Some(s)) => match &s.end {
                Some(End::Reached) => "reached".into(),
                Some(End::Abandoned(_)) => "flight ended".into(),
                None if self.paused => "paused".into(),
                None if self.live => "live".into(),
                None => "flying".into(),
            },
        }
    }
}

/// Why `H` places no hazard.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refusal {
    #[error("H places a sudden hazard in flight: p starts one")]
    NotFlying,
    #[error("the flight is still planning its take-off")]
    TakingOff,
    #[error("no cursor on the map")]
    NoCursor,
    #[error("the UAV is {distance_km:.0} km from there, inside a {core_km:.0} km core: move the cursor away")]
    UavInCore { distance_km: f64, core_km: f64 },
    #[error("the destination would lie in the core: move the cursor away")]
    DestInCore,
}

/// Why a hazard cannot be placed there, if it cannot: the UAV must be able
/// to get out of it and the destination must stay outside its core.
pub fn placement_refusal(grid: &PlanningGrid, uav: usize, h: &Hazard) -> Option<Refusal> {
    let (ul, uo) = grid.latlon(uav);
    let d = haversine_km(ul, uo, h.lat, h.lon);
    if d <= h.core_km + PLACE_MARGIN_KM {
        return Some(Refusal::UavInCore {
            distance_km: d,
            core_km: h.core_km,
        });
    }
    let (dl, dd) = grid.latlon(grid.dest);
    if haversine_km(dl, dd, h.lat, h.lon) <= h.core_km {
        return Some(Refusal::DestInCore);
    }
    None
}

impl App {
    pub fn speed_h_per_s(&self) -> f64 {
        SPEEDS_H_PER_S[self.fly_speed.min(SPEEDS_H_PER_S.len() - 1)]
    }

    pub fn hazard_radius_km(&self) -> f64 {
        HAZARD_RADII_KM[self.fly_radius.min(HAZARD_RADII_KM.len() - 1)]
    }

    /// Whether the console shows a flight.
    pub fn flying(&self) -> bool {
        self.fly.is_some()
    }

    /// The latest snapshot of the current flight.
    pub fn flight(&self) -> Option<&FlightSnapshot> {
        self.fly.as_ref()?.snap.as_deref()
    }

    /// The grid the map shows: the flight's product in force in fly mode,
    /// else the current run's.
    pub fn map_grid(&self) -> Option<&Arc<PlanningGrid>> {
        match self.flight() {
            Some(s) => Some(&s.grid),
            None => self
                .time_view
                .as_ref()
                .and_then(|v| v.grid.as_ref())
                .or(self.grid.as_ref()),
        }
    }

    fn start_flight(&mut self) -> Vec<Effect> {
        let id = self.next_flight_id;
        self.next_flight_id += 1;
        let live = self.link.is_some();
        self.fly = Some(Fly::new(id, live));
        let mut fx = Vec::new();
        // The flight plans on its own worker: the planner's run holds meanwhile.
        if self.running() && !self.paused {
            self.paused = true;
            fx.push(Effect::SetPaused(true));
        }
        fx.push(Effect::StartFlight(FlightRequest {
            run_id: id,
            seed: self.seed,
            altitude_m: self.altitude_m,
            speed_h_per_s: self.speed_h_per_s(),
            hazards: match &self.grid {
                Some(g) => operator_hazards(g, self.hazards.iter().copied()),
                None => vec![],
            },
            live,
        }));
        self.message = Some(if live {
            format!(
                "live flight at {:.0} m: the vehicle replaces the simulated UAV; replans start from its cell",
                self.altitude_m
            )
        } else {
            format!(
                "taking off at {:.0} m, x{} h/s: planning the first leg",
                self.altitude_m,
                self.speed_h_per_s()
            )
        });
        // The vehicle's position now, for the flight to start from.
        fx.extend(self.forward_fix());
        fx
    }

    /// Live flight: the vehicle's latest fix for the flight, if it is new.
    pub(super) fn forward_fix(&mut self) -> Option<Effect> {
        let p = self.link.as_ref()?.state()?.position?;
        let fix = VehicleFix {
            lat: p.lat,
            lon: p.lon,
            heading_deg: p.heading_deg,
            time_boot_ms: p.time_boot_ms,
        };
        let f = self.fly.as_mut().filter(|f| f.live && !f.ended())?;
        if f.last_fix == Some(fix) {
            return None;
        }
        f.last_fix = Some(fix);
        Some(Effect::Flight {
            run_id: f.id,
            cmd: FlyCmd::Vehicle(fix),
        })
    }

    /// The hazard `H` would place now, or why it cannot.
    fn hazard_at_cursor(&self) -> Result<(u64, Hazard), Refusal> {
        let radius = self.hazard_radius_km();
        let fly = self.fly.as_ref().ok_or(Refusal::NotFlying)?;
        let s = fly.snap.as_deref().ok_or(Refusal::TakingOff)?;
        let grid = &s.grid;
        let idx = self
            .cursor
            .filter(|&(r, c)| r < grid.rows && c < grid.cols)
            .map(|(r, c)| r * grid.cols + c)
            .ok_or(Refusal::NoCursor)?;
        let (lat, lon) = grid.latlon(idx);
        let h = Hazard {
            name: format!("H{}", fly.placed + 1),
            lat,
            lon,
            radius_km: radius,
            core_km: radius * CORE_FRACTION,
            appears_h: s.t_h,
            lasts_h: None,
            drift_kmh: None,
        };
        match placement_refusal(grid, s.cell, &h) {
            Some(why) => Err(why),
            None => Ok((fly.id, h)),
        }
    }

    fn place_hazard(&mut self) -> Vec<Effect> {
        let (run_id, h) = match self.hazard_at_cursor() {
            Ok(x) => x,
            Err(why) => {
                self.message = Some(why.to_string());
                return vec![];
            }
        };
        if let Some(f) = self.fly.as_mut() {
            f.placed += 1;
        }
        let ns = if h.lat >= 0.0 { 'N' } else { 'S' };
        let ew = if h.lon >= 0.0 { 'E' } else { 'W' };
        self.message = Some(format!(
            "{} at {:.2}{ns} {:.2}{ew}: radius {:.0} km, core {:.0} km",
            h.name,
            h.lat.abs(),
            h.lon.abs(),
            h.radius_km,
            h.core_km
        ));
        vec![Effect::Flight {
            run_id,
            cmd: FlyCmd::AddHazard(h),
        }]
    }

    /// The flight's keys, and the keys whose meaning fly mode changes.
    /// `None` leaves the command to the planner's reducer.
    pub(super) fn fly_command(&mut self, cmd: Command) -> Option<Vec<Effect>> {
        let fx = match cmd {
            Command::Fly | Command::Pause | Command::TimeSlower | Command::TimeFaster
                if self.fly.as_ref().is_some_and(|f| f.live && !f.ended()) =>
            {
                self.message = Some(
                    "live flight: the vehicle flies by itself (nothing to pause or speed up); P leaves fly mode".into(),
                );
                vec![]
            }
            Command::Fly => self.fly_key(),
            Command::LeaveFly => self.leave_fly(),
            Command::TimeSlower | Command::TimeFaster => self.step_fly_speed(cmd == Command::TimeFaster),
            Command::RadiusDown | Command::RadiusUp => self.step_hazard_radius(cmd == Command::RadiusUp),
            Command::SuddenHazard => match &self.fly {
                None => {
                    self.message = Some(Refusal::NotFlying.to_string());
                    vec![]
                }
                Some(f) if f.ended() => {
                    self.message = Some("the flight has ended: p flies again".into());
                    vec![]
                }
                Some(_) => self.place_hazard(),
            },
            // In the air, space pauses the flight as p does.
            Command::Pause if self.fly.is_some() => self.pause_flight(),
            Command::Step | Command::Slower | Command::Faster if self.fly.is_some() => {
                self.message = Some("in fly mode: < > set the time speed-up; P leaves it to step the planner".into());
                vec![]
            }
            Command::NextForecast if self.fly.is_some() => self.release_forecast(),
            Command::Hazard
            | Command::PrevForecast
            | Command::LevelUp
            | Command::LevelDown
            | Command::CycleAlgorithm
            | Command::Restart
                if self.fly.is_some() =>
            {
                self.message = Some("in fly mode: P leaves it to change the plan".into());
                vec![]
            }
            _ => return None,
        };
        Some(fx)
    }

    /// p: start a flight (or a new one after the last ended), or pause and
    /// resume the one in the air.
    fn fly_key(&mut self) -> Vec<Effect> {
        match &mut self.fly {
            None => self.start_flight(),
            Some(f) if f.ended() => self.start_flight(),
            Some(f) => {
                f.paused = !f.paused;
                vec![Effect::Flight {
                    run_id: f.id,
                    cmd: FlyCmd::SetPaused(f.paused),
                }]
            }
        }
    }

    fn leave_fly(&mut self) -> Vec<Effect> {
        match &self.fly {
            None => {
                self.message = Some("not flying: p starts a flight".into());
                vec![]
            }
            Some(f) if !f.ended() => {
                self.ask(super::ask::Ask::LeaveFlight);
                vec![]
            }
            Some(_) => self.leave_fly_now(),
        }
    }

    /// Leaves fly mode, discarding the flight.
    pub(super) fn leave_fly_now(&mut self) -> Vec<Effect> {
        if self.fly.take().is_none() {
            return vec![];
        }
        self.message = Some(if self.running() && self.paused {
            "back to planning; the planner is paused (space resumes it)".into()
        } else {
            "back to planning".into()
        });
        vec![Effect::StopFlight]
    }

    fn step_fly_speed(&mut self, faster: bool) -> Vec<Effect> {
        self.fly_speed = if faster {
            (self.fly_speed + 1).min(SPEEDS_H_PER_S.len() - 1)
        } else {
            self.fly_speed.saturating_sub(1)
        };
        let speed = self.speed_h_per_s();
        self.message = Some(format!("time x{speed} h/s (simulated hours per second)"));
        match &self.fly {
            Some(f) => vec![Effect::Flight {
                run_id: f.id,
                cmd: FlyCmd::SetSpeed(speed),
            }],
            None => vec![],
        }
    }

    fn step_hazard_radius(&mut self, up: bool) -> Vec<Effect> {
        self.fly_radius = if up {
            (self.fly_radius + 1).min(HAZARD_RADII_KM.len() - 1)
        } else {
            self.fly_radius.saturating_sub(1)
        };
        let r = self.hazard_radius_km();
        self.message = Some(format!(
            "sudden hazards: radius {r:.0} km, core {:.0} km",
            r * CORE_FRACTION
        ));
        vec![]
    }

    fn pause_flight(&mut self) -> Vec<Effect> {
        match &mut self.fly {
            Some(f) if !f.ended() => {
                f.paused = !f.paused;
                self.message = Some(if f.paused {
                    "flight paused (space or p resumes it)".into()
                } else {
                    "flight resumed".into()
                });
                vec![Effect::Flight {
                    run_id: f.id,
                    cmd: FlyCmd::SetPaused(f.paused),
                }]
            }
            _ => {
                self.message = Some("the flight has ended: p flies again, P leaves fly mode".into());
                vec![]
            }
        }
    }

    fn release_forecast(&mut self) -> Vec<Effect> {
        match &self.fly {
            Some(f) if !f.ended() => {
                self.message = Some("next forecast released: the UAV replans at its next step".into());
                vec![Effect::Flight {
                    run_id: f.id,
                    cmd: FlyCmd::ReleaseForecast,
                }]
            }
            _ => {
                self.message = Some("the flight has ended: p flies again, P leaves fly mode".into());
                vec![]
            }
        }
    }

    pub(super) fn accept_flight(&mut self, s: FlightSnapshot) {
        let Some(f) = self.fly.as_mut() else {
            return;
        };
        if f.id != s.run_id || f.failed.is_some() {
            return;
        }
        let newly_ended = s.end.is_some() && f.snap.as_ref().is_none_or(|o| o.end.is_none());
        if newly_ended {
            let r = &s.report;
            self.message = Some(match &s.end {
                Some(End::Reached) => format!(
                    "reached the destination after {:.2} h, {:.0} km, {} replans; p flies again",
                    r.metrics.flight_time_h,
                    r.metrics.distance_km,
                    r.replans.len()
                ),
                Some(End::Abandoned(why)) => format!("the flight ended: {why}"),
                None => String::new(),
            });
        }
        if f.snap.is_none() && !newly_ended {
            // In the air: the take-off message has done its job.
            self.message = None;
        }
        f.snap = Some(Box::new(s));
    }

    pub(super) fn flight_failed(&mut self, run_id: u64, message: String) {
        if let Some(f) = self.fly.as_mut()
            && f.id == run_id
        {
            f.failed = Some(message);
        }
    }

    pub(super) fn flight_notice(&mut self, run_id: u64, message: String) {
        if self.fly.as_ref().is_some_and(|f| f.id == run_id) {
            self.message = Some(message);
        }
    }
}
