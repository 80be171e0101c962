//! Great circles on a sphere of radius [`EARTH_RADIUS_KM`].

/// Mean Earth radius (km) for great-circle distances.
pub const EARTH_RADIUS_KM: f64 = 6371.0;

/// Great-circle distance (km) between two points given in degrees.
pub fn haversine_km(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let (p1, p2) = (lat1.to_radians(), lat2.to_radians());
    let dp = p2 - p1;
    let dl = (lon2 - lon1).to_radians();
    let a = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
    2.0 * EARTH_RADIUS_KM * a.sqrt().min(1.0).asin()
}

/// Initial great-circle bearing (degrees clockwise from true north, 0..360)
/// of the way from (lat1, lon1) to (lat2, lon2).
pub fn initial_bearing_deg(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let (p1, p2) = (lat1.to_radians(), lat2.to_radians());
    let dl = (lon2 - lon1).to_radians();
    let y = dl.sin() * p2.cos();
    let x = p1.cos() * p2.sin() - p1.sin() * p2.cos() * dl.cos();
    y.atan2(x).to_degrees().rem_euclid(360.0)
}

/// Final great-circle bearing (degrees from true north, 0..360) on arrival
/// at (lat2, lon2) from (lat1, lon1).
pub fn final_bearing_deg(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    (initial_bearing_deg(lat2, lon2, lat1, lon1) + 180.0).rem_euclid(360.0)
}

/// Signed difference `to - from` of two bearings (degrees), in -180..180.
pub fn bearing_change_deg(from: f64, to: f64) -> f64 {
    let d = (to - from).rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}

/// The point `dist_km` from (lat, lon) along the great circle that leaves
/// it at `bearing_deg` (from true north).
pub fn destination(lat: f64, lon: f64, bearing_deg: f64, dist_km: f64) -> (f64, f64) {
    let d = dist_km / EARTH_RADIUS_KM;
    let (p1, l1, b) = (lat.to_radians(), lon.to_radians(), bearing_deg.to_radians());
    let p2 = (p1.sin() * d.cos() + p1.cos() * d.sin() * b.cos())
        .clamp(-1.0, 1.0)
        .asin();
    let l2 = l1 + (b.sin() * d.sin() * p1.cos()).atan2(d.cos() - p1.sin() * p2.sin());
    (p2.to_degrees(), l2.to_degrees())
}

/// The point a fraction `f` (0..1) of the way from (lat1, lon1) to
/// (lat2, lon2) along their great circle.
pub fn intermediate(lat1: f64, lon1: f64, lat2: f64, lon2: f64, f: f64) -> (f64, f64) {
    let d = haversine_km(lat1, lon1, lat2, lon2) / EARTH_RADIUS_KM;
    if d < 1e-12 {
        return (lat1, lon1);
    }
    let (p1, l1, p2, l2) = (
        lat1.to_radians(),
        lon1.to_radians(),
        lat2.to_radians(),
        lon2.to_radians(),
    );
    let a = ((1.0 - f) * d).sin() / d.sin();
    let b = (f * d).sin() / d.sin();
    let x = a * p1.cos() * l1.cos() + b * p2.cos() * l2.cos();
    let y = a * p1.cos() * l1.sin() + b * p2.cos() * l2.sin();
    let z = a * p1.sin() + b * p2.sin();
    (z.atan2((x * x + y * y).sqrt()).to_degrees(), y.atan2(x).to_degrees())
}

/// Signed distance (km) of a point from the great circle through
/// (lat1, lon1) and (lat2, lon2): positive to the right of the way from the
/// first point to the second.
pub fn cross_track_km(lat: f64, lon: f64, lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let d13 = haversine_km(lat1, lon1, lat, lon) / EARTH_RADIUS_KM;
    let b13 = initial_bearing_deg(lat1, lon1, lat, lon).to_radians();
    let b12 = initial_bearing_deg(lat1, lon1, lat2, lon2).to_radians();
    (d13.sin() * (b13 - b12).sin()).clamp(-1.0, 1.0).asin() * EARTH_RADIUS_KM
}

/// Distance (km) from (lat1, lon1) along the great circle towards
/// (lat2, lon2) to the foot of the perpendicular from the point; negative
/// when the foot lies behind the first point.
pub fn along_track_km(lat: f64, lon: f64, lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let d13 = haversine_km(lat1, lon1, lat, lon) / EARTH_RADIUS_KM;
    let xt = cross_track_km(lat, lon, lat1, lon1, lat2, lon2) / EARTH_RADIUS_KM;
    let b13 = initial_bearing_deg(lat1, lon1, lat, lon).to_radians();
    let b12 = initial_bearing_deg(lat1, lon1, lat2, lon2).to_radians();
    let a = (d13.cos() / xt.cos()).clamp(-1.0, 1.0).acos() * EARTH_RADIUS_KM;
    if (b13 - b12).cos() < 0.0 { -a } else { a }
}

/// The heading of formula (12) (radians counter-clockwise from east) of a
/// true bearing (degrees clockwise from north).
pub fn bearing_to_theta(bearing_deg: f64) -> f64 {
    (90.0 - bearing_deg).to_radians()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn haversine_known_distance() {
        // One degree of latitude.
        let d = haversine_km(30.0, 110.0, 31.0, 110.0);
        assert!((d - 111.19).abs() < 0.01, "{d}");
        // KMG to DLC, about 2364 km.
        let d = haversine_km(25.0, 102.5, 38.96, 121.54);
        assert!((d - 2364.0).abs() < 15.0, "{d}");
    }

    #[test]
    fn bearings_destination_and_tracks() {
        assert!((initial_bearing_deg(30.0, 110.0, 31.0, 110.0)).abs() < 1e-9);
        assert!((initial_bearing_deg(0.0, 110.0, 0.0, 111.0) - 90.0).abs() < 1e-9);
        assert!((initial_bearing_deg(30.0, 110.0, 29.0, 110.0) - 180.0).abs() < 1e-9);
        // Along a parallel the great circle leaves poleward of east and
        // arrives equatorward of it.
        let b0 = initial_bearing_deg(30.0, 110.0, 30.0, 120.0);
        let b1 = final_bearing_deg(30.0, 110.0, 30.0, 120.0);
        assert!(b0 < 90.0 && b1 > 90.0, "{b0} {b1}");
        assert!((bearing_change_deg(350.0, 10.0) - 20.0).abs() < 1e-12);
        assert!((bearing_change_deg(10.0, 350.0) + 20.0).abs() < 1e-12);
        let (la, lo) = destination(25.0, 102.5, 45.0, 500.0);
        assert!((haversine_km(25.0, 102.5, la, lo) - 500.0).abs() < 1e-6);
        assert!((initial_bearing_deg(25.0, 102.5, la, lo) - 45.0).abs() < 1e-6);
        let (ma, mo) = intermediate(25.0, 102.5, 38.96, 121.54, 0.5);
        let d = haversine_km(25.0, 102.5, 38.96, 121.54);
        assert!((haversine_km(25.0, 102.5, ma, mo) - d / 2.0).abs() < 1e-6);
        assert!(cross_track_km(ma, mo, 25.0, 102.5, 38.96, 121.54).abs() < 1e-6);
        assert!((along_track_km(ma, mo, 25.0, 102.5, 38.96, 121.54) - d / 2.0).abs() < 1e-6);
        // A point north of an eastbound way lies to its left.
        assert!(cross_track_km(30.5, 115.0, 30.0, 110.0, 30.0, 120.0) < 0.0);
        assert!((bearing_to_theta(90.0)).abs() < 1e-12);
    }
}
