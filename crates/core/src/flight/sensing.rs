//! Rough sensing: what the UAV makes of a sudden hazard.
//!
//! The paper's UAV "can only roughly determine the location of dangerous
//! weather phenomena" (section IV.B). A hazard is sensed once it exists and
//! the UAV comes within `[flight] sensing_range_km` of its influence region
//! (its true centre closer than `radius_km + sensing_range_km`); without the
//! key every hazard is sensed the moment it appears, as before rough sensing
//! existed. When it is first sensed, the UAV draws an error, seeded by the
//! flight's seed and the hazard's index, and keeps it:
//!
//! - the centre is displaced by a vector drawn uniformly over the disc of
//!   radius `position_error_km` (a uniform direction, a distance
//!   `position_error_km * sqrt(u)`), and the estimate drifts as the hazard
//!   does;
//! - the influence radius and the core are both scaled by `1 + e`, `e`
//!   uniform in `±radius_error_pct / 100`.
//!
//! The potential field, the replan triggers, the cells a replan blocks and
//! the safety check of each move use the estimate; the closest approach and
//! the core entries a flight reports are measured on the true hazard. With
//! both errors 0 the estimate is the true hazard, value for value.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::events::Hazard;
use crate::geo::plane::{self, Vec2};
use crate::grid::haversine_km;
use crate::mission::FlightParams;

/// What the UAV believes of one hazard, from when it sensed it.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensed {
    /// The hazard as the UAV sees it: centre displaced, radius and core
    /// scaled, the same times and drift as the true one.
    pub hazard: Hazard,
    /// Hours after take-off at which it was first sensed.
    pub sensed_h: f64,
    /// The error on the centre (east, north), km.
    pub offset_km: Vec2,
    /// The sensed radius over the true one (and the sensed core over the
    /// true core).
    pub scale: f64,
}

/// `fly --json`: a hazard as the UAV sensed it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensedReport {
    /// Hours after take-off at which it was first sensed.
    pub sensed_h: f64,
    /// The sensed centre where the hazard appeared (degrees).
    pub lat: f64,
    pub lon: f64,
    pub radius_km: f64,
    pub core_km: f64,
    /// Distance between the sensed and the true centre (km).
    pub position_error_km: f64,
    /// (sensed radius / true radius - 1) x 100.
    pub radius_error_pct: f64,
}

/// Mixes the flight's seed and the hazard's index into the seed of its
/// sensing error (splitmix64's finaliser), so hazards draw independently and
/// a flight's errors are the same on every run.
fn error_seed(seed: u64, index: usize) -> u64 {
    let mut z = seed ^ (index as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x5e45_1e55_0000_0000;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Sensed {
    /// The estimate of hazard number `index` (0-based) of a flight seeded
    /// with `seed`, first sensed at `t_h`.
    pub fn draw(params: &FlightParams, seed: u64, index: usize, h: &Hazard, t_h: f64) -> Sensed {
        let mut rng = ChaCha8Rng::seed_from_u64(error_seed(seed, index));
        // Always three draws in this order, so one error's size never
        // changes the other's draw.
        let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let u: f64 = rng.random_range(0.0..1.0);
        let e: f64 = rng.random_range(-1.0..=1.0);
        let r = params.position_error_km * u.sqrt();
        let offset_km = if r > 0.0 {
            Vec2::new(r * angle.cos(), r * angle.sin())
        } else {
            Vec2::zeros()
        };
        let scale = if params.radius_error_pct > 0.0 {
            1.0 + e * params.radius_error_pct / 100.0
        } else {
            1.0
        };
        let mut hazard = h.clone();
        if r > 0.0 {
            (hazard.lat, hazard.lon) = plane::displaced(h.lat, h.lon, offset_km);
        }
        if scale != 1.0 {
            hazard.radius_km *= scale;
            hazard.core_km *= scale;
        }
        Sensed {
            hazard,
            sensed_h: t_h,
            offset_km,
            scale,
        }
    }

    pub fn report(&self) -> SensedReport {
        SensedReport {
            sensed_h: self.sensed_h,
            lat: self.hazard.lat,
            lon: self.hazard.lon,
            radius_km: self.hazard.radius_km,
            core_km: self.hazard.core_km,
            position_error_km: self.offset_km.norm(),
            radius_error_pct: (self.scale - 1.0) * 100.0,
        }
    }
}

/// Whether a UAV at `here` (lat, lon) senses the true hazard `h` at `t_h`:
/// it exists and the UAV is within the sensing range of its influence
/// region (always, without a range).
pub fn in_range(params: &FlightParams, here: (f64, f64), h: &Hazard, t_h: f64) -> bool {
    let Some(range) = params.sensing_range_km else {
        return true;
    };
    if !h.active(t_h) {
        return false;
    }
    let (hl, ho) = h.centre(t_h);
    haversine_km(here.0, here.1, hl, ho) < h.radius_km + range
}

/// A sudden hazard and what the flight knows of it.
#[derive(Debug, Clone)]
pub(super) struct Tracked {
    pub(super) hazard: Hazard,
    /// What the UAV makes of it, from when it senses it (`sensing`).
    pub(super) sensed: Option<Sensed>,
    /// The UAV has sensed it (the ground station knows of it).
    pub(super) known: bool,
    /// The current plan accounts for it.
    pub(super) acknowledged: bool,
    /// Closest approach of the track to its centre while it existed (km).
    pub(super) closest_km: Option<f64>,
    pub(super) entered_core: bool,
}

impl Tracked {
    pub(super) fn new(hazard: Hazard) -> Tracked {
        Tracked {
            hazard,
            sensed: None,
            known: false,
            acknowledged: false,
            closest_km: None,
            entered_core: false,
        }
    }

    /// Known to the UAV and there now.
    pub(super) fn known_at(&self, t_h: f64) -> bool {
        self.known && self.hazard.active(t_h)
    }

    /// The hazard as the UAV senses it, once it has.
    pub(super) fn seen(&self) -> Option<&Hazard> {
        self.sensed.as_ref().map(|s| &s.hazard)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hazard() -> Hazard {
        Hazard {
            name: "h".into(),
            lat: 30.0,
            lon: 110.0,
            radius_km: 100.0,
            core_km: 40.0,
            appears_h: 1.0,
            lasts_h: None,
            drift_kmh: Some([10.0, 0.0]),
        }
    }

    fn params(pos: f64, pct: f64) -> FlightParams {
        FlightParams {
            position_error_km: pos,
            radius_error_pct: pct,
            ..FlightParams::default()
        }
    }

    #[test]
    fn without_error_the_estimate_is_the_hazard() {
        let s = Sensed::draw(&params(0.0, 0.0), 7, 2, &hazard(), 3.0);
        assert_eq!(s.hazard, hazard());
        assert_eq!(s.hazard.centre(5.0), hazard().centre(5.0));
        assert_eq!(s.report().position_error_km, 0.0);
        assert_eq!(s.report().radius_error_pct, 0.0);
    }

    #[test]
    fn errors_stay_within_their_bounds_and_are_seeded() {
        let p = params(20.0, 25.0);
        let mut far = 0;
        let mut distinct = std::collections::BTreeSet::new();
        for seed in 0..200u64 {
            let s = Sensed::draw(&p, seed, 0, &hazard(), 1.0);
            let d = s.offset_km.norm();
            assert!(d <= 20.0 + 1e-9, "{d}");
            // The displaced centre lies that far from the true one.
            let true_d = haversine_km(30.0, 110.0, s.hazard.lat, s.hazard.lon);
            assert!((true_d - d).abs() < 0.05, "{true_d} {d}");
            assert!((0.75..=1.25).contains(&s.scale), "{}", s.scale);
            assert!((s.hazard.radius_km - 100.0 * s.scale).abs() < 1e-9);
            assert!((s.hazard.core_km - 40.0 * s.scale).abs() < 1e-9);
            if d > 10.0 {
                far += 1;
            }
            distinct.insert(s.offset_km.x.to_bits());
            // The same seed and index draw the same error.
            assert_eq!(s, Sensed::draw(&p, seed, 0, &hazard(), 1.0));
        }
        // Uniform over the disc: three quarters of the draws lie beyond
        // half the radius (150 of 200 expected).
        assert!((120..=180).contains(&far), "{far}");
        assert_eq!(distinct.len(), 200);
        // Another hazard of the same flight draws another error.
        assert_ne!(
            Sensed::draw(&p, 1, 0, &hazard(), 1.0).offset_km,
            Sensed::draw(&p, 1, 1, &hazard(), 1.0).offset_km
        );
    }

    #[test]
    fn the_range_reaches_beyond_the_influence_region() {
        let h = hazard();
        let mut p = FlightParams::default();
        // No range: always.
        assert!(in_range(&p, (0.0, 0.0), &h, 0.0));
        p.sensing_range_km = Some(50.0);
        // 1 degree of latitude south of the centre: 111.2 km, inside 150.
        assert!(in_range(&p, (29.0, 110.0), &h, 1.0));
        // Not before it appears.
        assert!(!in_range(&p, (29.0, 110.0), &h, 0.5));
        // 1.5 degrees: 166.8 km, beyond 150.
        assert!(!in_range(&p, (28.5, 110.0), &h, 1.0));
        p.sensing_range_km = Some(0.0);
        assert!(!in_range(&p, (29.0, 110.0), &h, 1.0));
        assert!(in_range(&p, (29.2, 110.0), &h, 1.0));
    }
}
