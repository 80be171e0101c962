//! Small synthetic grids for tests of the planners.
use super::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn params(phi_max_deg: f64, l_max_km: f64, moves: u8) -> GridParams {
    GridParams {
        altitude_m: 6000.0,
        valid_time: crate::mission::default_takeoff(),
        airspeed_kmh: 120.0,
        p_min_km: 10.0,
        phi_max_deg,
        l_max_km,
        moves,
        exempt_endpoints: false,
        wind_model: WindModel::Paper,
        risk_reading: RiskReading::Fraction,
    }
}

/// A random grid: random winds, some icing and convective cells.
pub fn random(seed: u64, rows: usize, cols: usize, blocked_frac: f64, params: GridParams) -> Option<PlanningGrid> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let lat: Vec<f64> = (0..rows).map(|r| 30.0 + 0.25 * r as f64).collect();
    let lon: Vec<f64> = (0..cols).map(|c| 110.0 + 0.25 * c as f64).collect();
    let mut cells = Vec::new();
    for _ in 0..rows * cols {
        let u = rng.random_range(-20.0..25.0);
        let v = rng.random_range(-15.0..15.0);
        let roll: f64 = rng.random();
        let (t, rh, ri) = if roll < blocked_frac * 0.6 {
            (-7.0, 95.0, 5.0)
        } else if roll < blocked_frac {
            (-20.0, 30.0, -3.0)
        } else {
            let rh = rng.random_range(20.0..80.0);
            let ri = if rng.random::<f64>() < 0.2 { -0.5 } else { 3.0 };
            (-10.0, rh, ri)
        };
        cells.push(Cell::from_fields(t, rh, u, v, 450.0, ri, params.risk_reading));
    }
    let start = (rng.random_range(0..rows), rng.random_range(0..cols));
    let mut dest = (rng.random_range(0..rows), rng.random_range(0..cols));
    while dest == start {
        dest = (rng.random_range(0..rows), rng.random_range(0..cols));
    }
    for (r, c) in [start, dest] {
        let i = r * cols + c;
        cells[i] = Cell::from_fields(
            -10.0,
            40.0,
            cells[i].u_ms,
            cells[i].v_ms,
            450.0,
            3.0,
            params.risk_reading,
        );
    }
    PlanningGrid::new(lat, lon, cells, params, start, dest).ok()
}
