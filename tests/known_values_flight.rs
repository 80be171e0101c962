//! Known values of the flight's potential field, through the flight's own
//! code (`Flight::forces`, `Flight::step`), at a geometry worked out by hand:
//! the attraction (27) toward the destination, one hazard's repulsion (25)
//! and their resultant, and the replan-request rule at both sides of 90
//! degrees. Each assertion fails when its formula's code is changed (checked
//! by mutating it: see the planner's note).
//!
//! The geometry: the UAV on the ground at its start, 45.0 N 100.0 E, the
//! destination at 45.0 N 110.0 E, both cell centres of a 0.5 degree grid. In
//! the local east-north plane (R = 6371 km) the destination is
//! 10 deg x pi/180 x cos 45 deg x R = 786.2669 km due east.

use wxplan::flight::{Events, Flight, Forces, Hazard, Reason, SourceForecasts};
use wxplan::mission::Mission;

mod flight_support;

use flight_support::K_ATT;

const R: f64 = 6371.0;

fn mission() -> Mission {
    flight_support::mission("known-values", "")
}

fn hazard(lat: f64, lon: f64) -> Hazard {
    Hazard {
        name: "h".into(),
        lat,
        lon,
        radius_km: 400.0,
        core_km: 20.0,
        appears_h: 0.0,
        lasts_h: None,
        drift_kmh: None,
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-9)
}

#[test]
fn forces_at_a_known_geometry() {
    let m = mission();
    let forecasts = SourceForecasts::new(&m).expect("forecasts");
    // A hazard 0.9 deg due north: 0.9 x pi/180 x R = 100.0754 km away, so
    // the repulsion points due south with K_REP / d^2 = 998.4930.
    let events = Events {
        hazard: vec![hazard(45.9, 100.0)],
        ..Events::default()
    };
    let flight = Flight::new(&m, &forecasts, &events, 1).expect("flight");
    let (lat, lon) = flight.grid().latlon(flight.cell());
    assert!(close(lat, 45.0, 1e-12) && close(lon, 100.0, 1e-12), "{lat} {lon}");
    let f = flight
        .forces()
        .expect("the hazard is sensed: 100 km inside its 400 km radius");
    let d: f64 = 0.9f64.to_radians() * R;
    assert!(close(d, 100.075_434, 1e-6), "{d}");
    // (27): k_att times the vector to the destination.
    let att_e = K_ATT * 786.266_87;
    assert!(close(f.attraction.x, att_e, 1e-6), "{:?}", f.attraction);
    assert!(f.attraction.y.abs() < 1e-9, "{:?}", f.attraction);
    // (25): k_rep / d^2 along the unit vector from the hazard to the UAV.
    assert!(f.repulsion.x.abs() < 1e-9, "{:?}", f.repulsion);
    assert!(close(f.repulsion.y, -998.493_03, 1e-5), "{:?}", f.repulsion);
    // (26): the sum.
    assert!(
        close(f.resultant.x, att_e, 1e-6) && close(f.resultant.y, -998.493_03, 1e-5),
        "{:?}",
        f.resultant
    );

    // Two hazards add: a second one 0.9 deg due south cancels the first.
    let both = Events {
        hazard: vec![hazard(45.9, 100.0), hazard(44.1, 100.0)],
        ..Events::default()
    };
    let flight = Flight::new(&m, &forecasts, &both, 1).expect("flight");
    let f = flight.forces().expect("sensed");
    assert!(f.repulsion.y.abs() < 1e-6 * 998.493_03, "{:?}", f.repulsion);
    assert!(close(f.resultant.x, att_e, 1e-6), "{:?}", f.resultant);
}

/// The first step of a flight that senses one hazard at once: the angle
/// between the repulsion and the attraction (east) is set by where the
/// hazard lies, 100 km away, 10 degrees either side of due south-of-north.
fn first_step_reasons(angle_deg: f64) -> Vec<Reason> {
    let m = mission();
    let forecasts = SourceForecasts::new(&m).expect("forecasts");
    // The repulsion points from the hazard to the UAV, at `angle_deg` from
    // east: the hazard lies 100 km the other way.
    let (e, n) = (
        -100.0 * angle_deg.to_radians().cos(),
        -100.0 * angle_deg.to_radians().sin(),
    );
    let lat = 45.0 + (n / R).to_degrees();
    let lon = 100.0 + (e / (R * (0.5 * (45.0 + lat)).to_radians().cos())).to_degrees();
    let events = Events {
        hazard: vec![hazard(lat, lon)],
        ..Events::default()
    };
    let mut flight = Flight::new(&m, &forecasts, &events, 1).expect("flight");
    let f = flight.forces().expect("sensed");
    let cos = f.repulsion.dot(&f.attraction) / (f.repulsion.norm() * f.attraction.norm());
    assert!(close(cos.acos().to_degrees(), angle_deg, 1e-3), "{angle_deg}: {f:?}");
    assert!(flight.step(), "the flight goes on");
    flight.replans().iter().map(|r| r.reason).collect()
}

#[test]
fn a_replan_is_requested_below_90_degrees_and_not_above() {
    // 80 degrees: the hazard is behind (south, a little west): replan.
    let below = first_step_reasons(80.0);
    assert_eq!(below, vec![Reason::ReplanRequest], "80 degrees");
    // 100 degrees: the hazard is ahead (south, a little east): the UAV
    // steers by the field, no replan request.
    let above = first_step_reasons(100.0);
    assert!(!above.contains(&Reason::ReplanRequest), "100 degrees: {above:?}");
}

/// The rule itself, right at the boundary: 89.9 degrees asks, 90.1 does not.
#[test]
fn the_replan_rule_flips_at_90_degrees() {
    let f = |deg: f64| {
        let r = deg.to_radians();
        let attraction = nalgebra::Vector2::new(3.0, 0.0);
        let repulsion = nalgebra::Vector2::new(2.0 * r.cos(), 2.0 * r.sin());
        Forces {
            attraction,
            repulsion,
            resultant: attraction + repulsion,
        }
    };
    assert!(f(89.9).replan_requested());
    assert!(f(0.0).replan_requested());
    assert!(!f(90.1).replan_requested());
    assert!(!f(180.0).replan_requested());
}

/// (25) acts only inside the influence radius: the hazard 100.0754 km due
/// north repels with a 100.1 km radius and not with a 100.0 km one.
#[test]
fn the_repulsion_acts_inside_the_radius_only() {
    let m = mission();
    let forecasts = SourceForecasts::new(&m).expect("forecasts");
    let with_radius = |radius_km: f64| {
        let events = Events {
            hazard: vec![Hazard {
                radius_km,
                ..hazard(45.9, 100.0)
            }],
            ..Events::default()
        };
        Flight::new(&m, &forecasts, &events, 1).expect("flight").forces()
    };
    let f = with_radius(100.1).expect("100.08 km inside a 100.1 km radius");
    assert!(close(f.repulsion.y, -998.493_03, 1e-5), "{:?}", f.repulsion);
    assert_eq!(with_radius(100.0), None, "100.08 km outside a 100 km radius");
}

/// "Less than 90 degrees": perpendicular forces ask no replan.
#[test]
fn perpendicular_forces_ask_no_replan() {
    let attraction = nalgebra::Vector2::new(3.0, 0.0);
    let repulsion = nalgebra::Vector2::new(0.0, -2.0);
    let f = Forces {
        attraction,
        repulsion,
        resultant: attraction + repulsion,
    };
    assert!(!f.replan_requested());
}
