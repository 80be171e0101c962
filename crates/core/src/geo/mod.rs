//! Geometry: great circles on the sphere ([`sphere`]), the local east-north
//! plane ([`plane`]) and geographic boxes ([`Bounds`]).
//!
//! Every other module takes its distances, bearings and angles from here, so
//! that one convention holds across the grid, the flight, the route and the
//! views.

pub mod plane;
pub mod sphere;

pub use plane::{Vec2, angle_deg, heading};
pub use sphere::{EARTH_RADIUS_KM, haversine_km};

/// A point in degrees (`plan --json` writes it as `{"lat", "lon"}`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LatLon {
    pub lat: f64,
    pub lon: f64,
}

/// A geographic box in degrees: latitudes south to north, longitudes west to
/// east.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub lat_min: f64,
    pub lat_max: f64,
    pub lon_min: f64,
    pub lon_max: f64,
}

impl Bounds {
    pub fn new(lat_min: f64, lat_max: f64, lon_min: f64, lon_max: f64) -> Bounds {
        Bounds {
            lat_min,
            lat_max,
            lon_min,
            lon_max,
        }
    }

    /// Whether a point lies in the box (edges included).
    pub fn contains(&self, lat: f64, lon: f64) -> bool {
        (self.lat_min..=self.lat_max).contains(&lat) && (self.lon_min..=self.lon_max).contains(&lon)
    }
}

impl std::fmt::Display for Bounds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.2}..{:.2}N, {:.2}..{:.2}E",
            self.lat_min, self.lat_max, self.lon_min, self.lon_max
        )
    }
}
