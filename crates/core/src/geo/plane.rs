//! The local east-north plane, on [`nalgebra::Vector2`].
//!
//! Near a point the sphere is flat enough to measure in kilometres east (x)
//! and north (y): a longitude difference counts `cos(latitude)` times a
//! latitude difference, at a reference latitude (the mid latitude of the two
//! points, unless said otherwise). The grid's headings, the flight's
//! potential field (formulas 25-27), the drift of sudden hazards and the fly
//! view's arrows all measure here, so they agree with each other.
//!
//! Angles follow the paper's formula (12): counter-clockwise from due east.
//! Compass bearings (clockwise from north) are [`bearing_deg`].

use nalgebra::Vector2;

use super::EARTH_RADIUS_KM;

/// A vector in the local plane: (east, north), in km unless said otherwise.
pub type Vec2 = Vector2<f64>;

/// Heading (radians, counter-clockwise from east) of the move from
/// (lat1, lon1) to (lat2, lon2) in the local east-north plane at the mid
/// latitude.
pub fn heading(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let mid = (0.5 * (lat1 + lat2)).to_radians();
    let dx = (lon2 - lon1).to_radians() * mid.cos();
    let dy = (lat2 - lat1).to_radians();
    dy.atan2(dx)
}

/// The vector (east, north) in km from one point to another, in the local
/// plane at their mid latitude.
pub fn offset_km(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> Vec2 {
    let mid = (0.5 * (lat1 + lat2)).to_radians();
    Vec2::new(
        (lon2 - lon1).to_radians() * mid.cos() * EARTH_RADIUS_KM,
        (lat2 - lat1).to_radians() * EARTH_RADIUS_KM,
    )
}

/// Kilometres east and north spanned by `dlon` and `dlat` degrees at a
/// latitude (the cosine at least 1e-6, so nothing divides by zero at a
/// pole).
pub fn span_km(lat: f64, dlat: f64, dlon: f64) -> Vec2 {
    Vec2::new(
        dlon.to_radians() * EARTH_RADIUS_KM * lat.to_radians().cos().max(1e-6),
        dlat.to_radians() * EARTH_RADIUS_KM,
    )
}

/// The point reached from (lat, lon) by `v` km (east, north), with the
/// longitude scale taken at the mid latitude of the move. Returns
/// (lat, lon).
pub fn displaced(lat: f64, lon: f64, v: Vec2) -> (f64, f64) {
    let dlat = (v.y / EARTH_RADIUS_KM).to_degrees();
    let lat2 = lat + dlat;
    let coslat = ((lat + lat2) * 0.5).to_radians().cos().max(1e-6);
    let dlon = (v.x / (EARTH_RADIUS_KM * coslat)).to_degrees();
    (lat2, lon + dlon)
}

/// Cosine of the angle between two vectors; 0 when either is zero.
pub fn cos_between(a: Vec2, b: Vec2) -> f64 {
    let (na, nb) = (a.norm(), b.norm());
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    a.dot(&b) / (na * nb)
}

/// Angle (degrees, 0..180) between two vectors; 0 when either is zero.
pub fn angle_deg(a: Vec2, b: Vec2) -> f64 {
    let (na, nb) = (a.norm(), b.norm());
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    (a.dot(&b) / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Direction of a vector in degrees counter-clockwise from east, 0..360.
pub fn direction_deg(v: Vec2) -> f64 {
    v.y.atan2(v.x).to_degrees().rem_euclid(360.0)
}

/// Compass bearing of a vector in degrees clockwise from north, 0..360.
pub fn bearing_deg(v: Vec2) -> f64 {
    v.x.atan2(v.y).to_degrees().rem_euclid(360.0)
}

/// Distance from point `p` to the segment from `a` to `b` (all in the same
/// plane and unit).
pub fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_is_counter_clockwise_from_east() {
        assert!((heading(30.0, 110.0, 30.0, 111.0)).abs() < 1e-12);
        assert!((heading(30.0, 110.0, 31.0, 110.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // NE on a 0.25 deg grid at 30N is steeper than 45 degrees.
        assert!(heading(30.0, 110.0, 30.25, 110.25).to_degrees() > 45.0);
    }

    #[test]
    fn offsets_scale_longitude_by_the_cosine_of_the_mid_latitude() {
        let v = offset_km(60.0, 10.0, 60.0, 12.0);
        // Two degrees of longitude at 60N are one degree of latitude's worth.
        assert!((v.x - 2.0 * 111.194_926_6 * 0.5).abs() < 1e-3, "{v}");
        assert_eq!(v.y, 0.0);
        let n = offset_km(0.0, 0.0, 1.0, 0.0);
        assert!((n.y - 111.194_926_6).abs() < 1e-3 && n.x == 0.0, "{n}");
        let k = span_km(60.0, 1.0, 1.0);
        assert!((k.x - 0.5 * k.y).abs() < 1e-9 && (k.y - 111.194_926_6).abs() < 1e-3);
        assert!(span_km(90.0, 1.0, 1.0).x > 0.0);
    }

    #[test]
    fn displacing_by_an_offset_lands_on_the_other_point() {
        let (lat, lon) = displaced(30.0, 110.0, Vec2::new(0.0, 111.19));
        assert!((lat - 31.0).abs() < 1e-3 && lon == 110.0, "{lat} {lon}");
        let v = offset_km(30.0, 110.0, 31.0, 112.0);
        let (lat, lon) = displaced(30.0, 110.0, v);
        assert!((lat - 31.0).abs() < 1e-9 && (lon - 112.0).abs() < 1e-9, "{lat} {lon}");
    }

    #[test]
    fn angles_between_vectors() {
        let e = Vec2::new(1.0, 0.0);
        assert_eq!(angle_deg(e, Vec2::new(0.0, 2.0)), 90.0);
        assert!((angle_deg(e, Vec2::new(1.0, 1.0)) - 45.0).abs() < 1e-12);
        assert!((angle_deg(e, Vec2::new(-1.0, 0.0)) - 180.0).abs() < 1e-12);
        assert_eq!(angle_deg(e, Vec2::zeros()), 0.0);
        assert!((cos_between(e, Vec2::new(1.0, 1.0)) - 0.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(cos_between(Vec2::zeros(), e), 0.0);
        assert!(cos_between(e, Vec2::new(-1.0, 0.1)) < 0.0);
    }

    #[test]
    fn directions_and_bearings() {
        assert_eq!(direction_deg(Vec2::new(0.0, 1.0)), 90.0);
        assert_eq!(direction_deg(Vec2::new(0.0, -1.0)), 270.0);
        assert_eq!(bearing_deg(Vec2::new(0.0, 1.0)), 0.0);
        assert_eq!(bearing_deg(Vec2::new(1.0, 0.0)), 90.0);
        assert_eq!(bearing_deg(Vec2::new(-1.0, 0.0)), 270.0);
    }

    #[test]
    fn point_to_segment_distance() {
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0));
        assert_eq!(distance_to_segment(Vec2::new(5.0, 3.0), a, b), 3.0);
        assert_eq!(distance_to_segment(Vec2::new(-3.0, 4.0), a, b), 5.0);
        assert_eq!(distance_to_segment(Vec2::new(13.0, -4.0), a, b), 5.0);
        assert_eq!(distance_to_segment(Vec2::new(3.0, 4.0), a, a), 5.0);
    }
}
