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
}
