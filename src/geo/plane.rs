//! The local east-north plane: headings and angles between moves.

/// Heading (radians, counter-clockwise from east) of the move from
/// (lat1, lon1) to (lat2, lon2) in the local east-north plane at the mid
/// latitude.
pub fn heading(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let mid = (0.5 * (lat1 + lat2)).to_radians();
    let dx = (lon2 - lon1).to_radians() * mid.cos();
    let dy = (lat2 - lat1).to_radians();
    dy.atan2(dx)
}

/// Angle (degrees) between two vectors.
pub fn angle_deg(a: (f64, f64), b: (f64, f64)) -> f64 {
    let dot = a.0 * b.0 + a.1 * b.1;
    let na = (a.0 * a.0 + a.1 * a.1).sqrt();
    let nb = (b.0 * b.0 + b.1 * b.1).sqrt();
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    (dot / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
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
}
