//! The embedded synthetic weather (placeholder: a standard atmosphere).

use chrono::{DateTime, Duration, Utc};

use super::{Column, LevelValues, SourceInfo, WeatherSource};

/// Pressure levels of the synthetic products (hPa), bottom up.
pub const LEVELS_HPA: [f64; 10] = [1000.0, 925.0, 850.0, 700.0, 600.0, 500.0, 400.0, 300.0, 250.0, 200.0];

pub struct Synthetic {
    seed: u64,
    times: Vec<DateTime<Utc>>,
}

impl Synthetic {
    /// Products every 3 h for 7 days from `first` (57 products).
    pub fn new(seed: u64, first: DateTime<Utc>) -> Synthetic {
        let times = (0..=56).map(|i| first + Duration::hours(3 * i)).collect();
        Synthetic { seed, times }
    }
}

impl Synthetic {
    /// The products as forecast at `issue` (placeholder: no forecast error).
    pub fn issued(seed: u64, first: DateTime<Utc>, _issue: DateTime<Utc>) -> Synthetic {
        Synthetic::new(seed, first)
    }
}

impl WeatherSource for Synthetic {
    fn info(&self) -> SourceInfo {
        SourceInfo {
            kind: "synthetic".into(),
            description: format!("synthetic weather, seed {}", self.seed),
            reference_time: self.times.first().copied(),
        }
    }

    fn valid_times(&self) -> &[DateTime<Utc>] {
        &self.times
    }

    fn column(&self, _product: usize, lat: f64, _lon: f64) -> Column {
        let t0 = 300.0 - 0.5 * (lat - 25.0);
        let levels = LEVELS_HPA
            .iter()
            .map(|&p| {
                let z = t0 / 0.0065 * (1.0 - (p / 1013.25f64).powf(0.190263));
                LevelValues {
                    p_hpa: p,
                    gh_m: z,
                    t_k: t0 - 0.0065 * z,
                    rh_pct: 50.0,
                    u_ms: 5.0 + z / 500.0,
                    v_ms: 0.0,
                }
            })
            .collect();
        Column {
            levels,
            surface_m: None,
        }
    }
}
