//! The checks before an upload is confirmed, as one pure function of the
//! link's state and the plan: `wxplan upload` and the console's `u` show the
//! same lines and refuse for the same reasons.
//!
//! Shown: where the vehicle is from the start (distance and compass
//! bearing), its type and autopilot against the mission's (a fixed wing at
//! the mission's airspeed, the `[export]` firmware), whether it is armed,
//! the link's state, and its home against the plan's. Refused: a LOST (or
//! never connected) link, and an armed vehicle unless replacing a mission
//! in flight was asked for (`--in-flight`).

use wxplan_core::export;
use wxplan_core::geo::haversine_km;
use wxplan_core::mission::export::Firmware;

use super::modes::Autopilot;
use super::telemetry::{Connection, LinkState};

/// What the plan says the checks compare against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanFacts {
    /// The start (lat, lon).
    pub start: (f64, f64),
    /// The plan's home (lat, lon).
    pub home: (f64, f64),
    /// The autopilot the mission is exported for.
    pub autopilot: Autopilot,
    pub airspeed_kmh: f64,
}

impl PlanFacts {
    /// The facts of an exported plan: its home is the start.
    pub fn of(plan: &export::Plan) -> PlanFacts {
        let home = (plan.home.0, export::wrap_lon(plan.home.1));
        PlanFacts {
            start: home,
            home,
            autopilot: match plan.params.firmware {
                Firmware::Ardupilot => Autopilot::ArduPilot,
                Firmware::Px4 => Autopilot::Px4,
            },
            airspeed_kmh: plan.airspeed_kmh,
        }
    }
}

/// One line of the confirmation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Check {
    /// What is checked ("position", "vehicle", "autopilot", "armed", "link", "home").
    pub what: &'static str,
    pub line: String,
    /// Whether the upload is refused for it.
    pub refuse: bool,
    /// Whether it deserves the operator's attention (shown as a warning).
    pub warn: bool,
}

impl Check {
    fn ok(what: &'static str, line: String) -> Check {
        Check {
            what,
            line,
            refuse: false,
            warn: false,
        }
    }

    fn warn(what: &'static str, line: String) -> Check {
        Check {
            what,
            line,
            refuse: false,
            warn: true,
        }
    }

    fn refuse(what: &'static str, line: String) -> Check {
        Check {
            what,
            line,
            refuse: true,
            warn: true,
        }
    }
}

/// Beyond this, the vehicle's home or position is far from the plan's (km).
pub const FAR_KM: f64 = 5.0;

/// Compass bearing (degrees clockwise from north) from `a` to `b`.
pub fn bearing_deg(a: (f64, f64), b: (f64, f64)) -> f64 {
    let (la1, lo1, la2, lo2) = (a.0.to_radians(), a.1.to_radians(), b.0.to_radians(), b.1.to_radians());
    let dlon = lo2 - lo1;
    let y = dlon.sin() * la2.cos();
    let x = la1.cos() * la2.sin() - la1.sin() * la2.cos() * dlon.cos();
    (y.atan2(x).to_degrees() + 360.0) % 360.0
}

/// The eight compass points, for a bearing.
fn compass(deg: f64) -> &'static str {
    const P: [&str; 8] = ["N", "NE", "E", "SE", "S", "SW", "W", "NW"];
    P[(((deg + 22.5) % 360.0) / 45.0) as usize % 8]
}

/// The checks, in the order the confirmation shows them; `heartbeat_age_s`
/// is the age of the last heartbeat when the state was taken.
pub fn checks(state: &LinkState, plan: &PlanFacts, in_flight: bool, heartbeat_age_s: Option<f64>) -> Vec<Check> {
    let mut out = Vec::new();
    match state.connection {
        Connection::Connected => out.push(Check::ok("link", "link connected".into())),
        Connection::Lost => {
            let age = heartbeat_age_s.map_or(String::new(), |a| format!(" {a:.0} s"));
            out.push(Check::refuse(
                "link",
                format!("link LOST (no heartbeat for{age}): refusing to upload"),
            ));
        }
        Connection::Waiting => out.push(Check::refuse(
            "link",
            "no vehicle: nothing has sent a heartbeat: refusing to upload".into(),
        )),
    }
    let Some(v) = &state.vehicle else { return out };
    match &state.position {
        Some(f) => {
            let d = haversine_km(plan.start.0, plan.start.1, f.lat, f.lon);
            let b = bearing_deg(plan.start, (f.lat, f.lon));
            let line = format!(
                "vehicle {d:.1} km {} of the start (bearing {b:.0} deg) at {:.5},{:.5}",
                compass(b),
                f.lat,
                f.lon
            );
            out.push(if d > FAR_KM {
                Check::warn("position", line)
            } else {
                Check::ok("position", line)
            });
        }
        None => out.push(Check::warn(
            "position",
            "vehicle position unknown (no GLOBAL_POSITION_INT)".into(),
        )),
    }
    let kind = if v.kind == "fixed wing" {
        Check::ok(
            "vehicle",
            format!("vehicle a fixed wing, as planned ({:.0} km/h)", plan.airspeed_kmh),
        )
    } else {
        Check::warn(
            "vehicle",
            format!(
                "vehicle a {}, the mission is planned for a fixed wing at {:.0} km/h",
                v.kind, plan.airspeed_kmh
            ),
        )
    };
    out.push(kind);
    out.push(if v.autopilot == plan.autopilot {
        Check::ok("autopilot", format!("autopilot {}, as exported", v.autopilot.name()))
    } else {
        Check::warn(
            "autopilot",
            format!(
                "autopilot {}, the mission is exported for {}",
                v.autopilot.name(),
                plan.autopilot.name()
            ),
        )
    });
    out.push(match (v.armed, in_flight) {
        (false, _) => Check::ok("armed", format!("disarmed ({})", v.mode)),
        (true, true) => Check::warn("armed", format!("armed ({}): replacing the mission in flight", v.mode)),
        (true, false) => Check::refuse(
            "armed",
            format!(
                "vehicle armed ({}): refusing to replace its mission in flight (--in-flight to allow)",
                v.mode
            ),
        ),
    });
    match state.home {
        Some(h) => {
            let d = haversine_km(plan.home.0, plan.home.1, h.0, h.1);
            let line = format!(
                "vehicle home {d:.1} km {} of the plan's home",
                compass(bearing_deg(plan.home, (h.0, h.1)))
            );
            out.push(if d > FAR_KM {
                Check::warn("home", line)
            } else {
                Check::ok("home", line)
            });
        }
        None => out.push(Check::ok("home", "vehicle home not reported (no HOME_POSITION)".into())),
    }
    out
}

/// The first refusal, as its one line.
pub fn refusal(checks: &[Check]) -> Option<&str> {
    checks.iter().find(|c| c.refuse).map(|c| c.line.as_str())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::telemetry::{Fix, Vehicle};
    use std::time::Instant;

    fn state(kind: &'static str, armed: bool, connection: Connection) -> LinkState {
        let now = Instant::now();
        LinkState {
            connection,
            vehicle: Some(Vehicle {
                system_id: 1,
                component_id: 1,
                kind,
                autopilot: Autopilot::ArduPilot,
                armed,
                mode: "AUTO".into(),
                status: "active",
            }),
            last_heartbeat: Some(now),
            position: Some(Fix {
                lat: 25.0,
                lon: 103.5,
                alt_m: 2000.0,
                relative_alt_m: 0.0,
                vn: 0.0,
                ve: 0.0,
                vd: 0.0,
                heading_deg: None,
                time_boot_ms: 0,
                received: now,
            }),
            ..LinkState::default()
        }
    }

    const PLAN: PlanFacts = PlanFacts {
        start: (25.0, 102.5),
        home: (25.0, 102.5),
        autopilot: Autopilot::ArduPilot,
        airspeed_kmh: 120.0,
    };

    #[test]
    fn a_quadrotor_far_east_is_shown_and_armed_refused() {
        let s = state("quadrotor", true, Connection::Connected);
        let c = checks(&s, &PLAN, false, None);
        let pos = c.iter().find(|c| c.what == "position").unwrap();
        assert!(
            pos.warn && pos.line.contains("km E of the start (bearing 90 deg)"),
            "{pos:?}"
        );
        assert!(pos.line.starts_with("vehicle 100.8 km"), "{pos:?}");
        let kind = c.iter().find(|c| c.what == "vehicle").unwrap();
        assert!(kind.warn && kind.line.contains("a quadrotor"), "{kind:?}");
        assert_eq!(
            refusal(&c),
            Some("vehicle armed (AUTO): refusing to replace its mission in flight (--in-flight to allow)")
        );
        assert_eq!(refusal(&checks(&s, &PLAN, true, None)), None);
    }

    #[test]
    fn a_lost_link_is_refused() {
        let s = state("fixed wing", false, Connection::Lost);
        let c = checks(&s, &PLAN, false, None);
        assert!(refusal(&c).is_some_and(|l| l.starts_with("link LOST")), "{c:?}");
        let s = state("fixed wing", false, Connection::Connected);
        assert_eq!(refusal(&checks(&s, &PLAN, false, None)), None);
    }

    #[test]
    fn bearings() {
        assert!((bearing_deg((0.0, 0.0), (1.0, 0.0)) - 0.0).abs() < 1e-9);
        assert!((bearing_deg((0.0, 0.0), (0.0, 1.0)) - 90.0).abs() < 1e-9);
        assert!((bearing_deg((0.0, 0.0), (-1.0, 0.0)) - 180.0).abs() < 1e-9);
        assert_eq!(compass(350.0), "N");
        assert_eq!(compass(225.0), "SW");
    }
}
