//! Meteorological indices of the paper, as pure functions.
//!
//! Units: temperature in degrees Celsius unless the name says kelvin,
//! relative humidity in percent, wind in m/s, heights in metres, pressure in
//! hPa, speeds of the UAV in km/h.

/// Gravitational acceleration (m/s^2).
pub const G: f64 = 9.80665;
/// Gas constant of dry air (J/(kg K)).
pub const R_DRY: f64 = 287.05;
/// R/c_p of dry air, the exponent of potential temperature.
pub const KAPPA: f64 = 0.2857;
/// 0 degrees Celsius in kelvin.
pub const T0_K: f64 = 273.15;
/// Metres per second to kilometres per hour.
pub const MS_TO_KMH: f64 = 3.6;

/// Icing index Ic, formula (7): `[(RH - 50) * 2] * [T (T + 14) / (-49)]`,
/// zero when either factor is negative. `t_c` in deg C, `rh_pct` in %.
/// Range 0..100 for RH <= 100 %; the maximum 100 is at T = -7 deg C, RH = 100 %.
pub fn icing_index(t_c: f64, rh_pct: f64) -> f64 {
    let humidity = (rh_pct - 50.0) * 2.0;
    let temperature = t_c * (t_c + 14.0) / -49.0;
    if humidity < 0.0 || temperature < 0.0 || !humidity.is_finite() || !temperature.is_finite() {
        return 0.0;
    }
    humidity * temperature
}

/// Potential temperature theta = T_K (1000 / p)^0.2857 (kelvin).
pub fn potential_temperature(t_k: f64, p_hpa: f64) -> f64 {
    t_k * (1000.0 / p_hpa).powf(KAPPA)
}

/// One pressure level of a column, as the Richardson number needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelSample {
    pub p_hpa: f64,
    pub gh_m: f64,
    pub t_k: f64,
    pub u_ms: f64,
    pub v_ms: f64,
}

/// Richardson number, formula (10), from two levels by finite differences:
/// `(g / theta) (dtheta/dz) / ((du/dz)^2 + (dv/dz)^2)` with theta the mean
/// of the two levels. Zero shear gives +infinity for a stable or neutral layer
/// and -infinity for an unstable one. Returns NaN if the levels have the
/// same height.
pub fn richardson(lower: &LevelSample, upper: &LevelSample) -> f64 {
    let dz = upper.gh_m - lower.gh_m;
    if dz.abs() < 1e-9 || !dz.is_finite() {
        return f64::NAN;
    }
    let th_lo = potential_temperature(lower.t_k, lower.p_hpa);
    let th_up = potential_temperature(upper.t_k, upper.p_hpa);
    let theta = 0.5 * (th_lo + th_up);
    let dtheta_dz = (th_up - th_lo) / dz;
    let du = (upper.u_ms - lower.u_ms) / dz;
    let dv = (upper.v_ms - lower.v_ms) / dz;
    let shear2 = du * du + dv * dv;
    let num = G / theta * dtheta_dz;
    if shear2 == 0.0 {
        return if num >= 0.0 { f64::INFINITY } else { f64::NEG_INFINITY };
    }
    num / shear2
}

/// Degree of the Richardson number, formula (11):
///
/// | DoR | Ri |
/// |---|---|
/// | 0 | 0.5 < Ri |
/// | 1 | -0.25 < Ri <= 0.5 |
/// | 2 | -1 <= Ri <= -0.25 (the paper leaves -0.25 itself out; it counts as 2) |
/// | 3 | -2 <= Ri < -1 |
/// | 4 | Ri < -2 |
///
/// A NaN Richardson number (no data) is treated as the worst class, 4, so a
/// cell without data is never flown through by accident.
pub fn degree_of_richardson(ri: f64) -> u8 {
    if ri.is_nan() {
        4
    } else if ri > 0.5 {
        0
    } else if ri > -0.25 {
        1
    } else if ri >= -1.0 {
        2
    } else if ri >= -2.0 {
        3
    } else {
        4
    }
}

/// How the icing index enters the risk degree D of formula (18).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RiskReading {
    /// Ic/100 in every case (the default: matches the paper's colour bar and
    /// the size of Table 2's risk degrees).
    #[default]
    Fraction,
    /// Formula (18) literally: Ic (0..100) alone when DoR = 0.
    Literal,
}

/// Risk degree D of a cell, formula (18).
pub fn risk_degree(ic: f64, dor: u8, reading: RiskReading) -> f64 {
    let ic_term = match reading {
        RiskReading::Fraction => ic / 100.0,
        RiskReading::Literal => ic,
    };
    match (ic == 0.0, dor == 0) {
        (true, true) => 0.0,
        (false, true) => ic_term,
        (true, false) => f64::from(dor),
        (false, false) => (1.0 + ic / 100.0) * (1.0 + f64::from(dor)),
    }
}

/// Difficulty h of a move, formula (17): `[1 + exp(-1/D)] d`; D = 0 gives d.
pub fn difficulty(d_km: f64, risk: f64) -> f64 {
    difficulty_factor(risk) * d_km
}

/// The factor `1 + exp(-1/D)` of formula (17) for the risk D of the cell a
/// move enters: 1 where D is 0 (or unknown: a cell with no data). The grid
/// keeps it per cell, so that an edge's difficulty is one product.
pub fn difficulty_factor(risk: f64) -> f64 {
    if risk.is_finite() && risk > 0.0 {
        1.0 + (-1.0 / risk).exp()
    } else {
        1.0
    }
}

/// How the wind turns airspeed into ground speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WindModel {
    /// Formula (12): V + u cos(theta) + v sin(theta).
    #[default]
    Paper,
    /// The exact wind triangle: the UAV crabs into the cross wind so that its
    /// track is theta; ground speed = w_along + sqrt(V^2 - w_cross^2).
    Triangle,
}

/// Ground speed (km/h) of a UAV with airspeed `airspeed_kmh` flying the track
/// `theta` (radians, counter-clockwise from due east) in the wind (u, v) m/s.
/// Returns a non-positive value (or NaN under the triangle model when the
/// cross wind exceeds the airspeed) when the move cannot be flown.
pub fn ground_speed(airspeed_kmh: f64, u_ms: f64, v_ms: f64, theta: f64, model: WindModel) -> f64 {
    let u = u_ms * MS_TO_KMH;
    let v = v_ms * MS_TO_KMH;
    let (s, c) = theta.sin_cos();
    match model {
        WindModel::Paper => airspeed_kmh + u * c + v * s,
        WindModel::Triangle => {
            let along = u * c + v * s;
            let cross = -u * s + v * c;
            let rem = airspeed_kmh * airspeed_kmh - cross * cross;
            if rem < 0.0 { f64::NAN } else { along + rem.sqrt() }
        }
    }
}

/// Why a cell cannot be flown through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Infeasible {
    /// C4: Ic/100 > 0.5.
    Icing,
    /// C5: DoR > 2.
    Convection,
    /// Both C4 and C5.
    IcingAndConvection,
    /// The flight altitude lies below the ground here.
    BelowGround,
    /// The source has no data at this altitude (its levels do not reach it).
    NoData,
    /// The operator marked the cell as a hazard.
    Hazard,
}

impl Infeasible {
    pub fn describe(self) -> &'static str {
        match self {
            Infeasible::Icing => "icing (C4: Ic/100 > 0.5)",
            Infeasible::Convection => "convection (C5: DoR > 2)",
            Infeasible::IcingAndConvection => "icing and convection (C4 and C5)",
            Infeasible::BelowGround => "below the ground at this altitude",
            Infeasible::NoData => "no data at this altitude",
            Infeasible::Hazard => "hazard marked by the operator",
        }
    }
}

/// C4 and C5 for one cell: `None` when the cell may be flown through.
pub fn feasibility(ic: f64, dor: u8) -> Option<Infeasible> {
    let icing = ic / 100.0 > 0.5;
    let convection = dor > 2;
    match (icing, convection) {
        (false, false) => None,
        (true, false) => Some(Infeasible::Icing),
        (false, true) => Some(Infeasible::Convection),
        (true, true) => Some(Infeasible::IcingAndConvection),
    }
}

/// Relative humidity (%) from specific humidity (kg/kg), temperature (K)
/// and pressure (hPa), over water (Bolton 1980), clamped to 0..100.
pub fn rh_from_q(q: f64, t_k: f64, p_hpa: f64) -> f64 {
    let e = q * p_hpa / (0.622 + 0.378 * q);
    let tc = t_k - T0_K;
    let es = 6.112 * (17.67 * tc / (tc + 243.5)).exp();
    (100.0 * e / es).clamp(0.0, 100.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn icing_index_known_points() {
        assert!(close(icing_index(-7.0, 100.0), 100.0, 1e-12));
        assert_eq!(icing_index(2.0, 100.0), 0.0);
        assert_eq!(icing_index(-7.0, 40.0), 0.0);
        assert_eq!(icing_index(-20.0, 100.0), 0.0);
        assert_eq!(icing_index(0.0, 100.0), 0.0);
        assert_eq!(icing_index(-14.0, 100.0), 0.0);
        assert_eq!(icing_index(-7.0, 50.0), 0.0);
        // RH 75 % halves the humidity factor.
        assert!(close(icing_index(-7.0, 75.0), 50.0, 1e-12));
        // T = -3.5: -3.5 * 10.5 / -49 = 0.75
        assert!(close(icing_index(-3.5, 100.0), 75.0, 1e-12));
    }

    #[test]
    fn potential_temperature_at_reference_pressure_is_temperature() {
        assert!(close(potential_temperature(288.0, 1000.0), 288.0, 1e-12));
        let th = potential_temperature(250.0, 500.0);
        assert!(close(th, 250.0 * 2f64.powf(0.2857), 1e-9));
        assert!(th > 300.0 && th < 310.0);
    }

    fn level(p: f64, z: f64, t: f64, u: f64, v: f64) -> LevelSample {
        LevelSample {
            p_hpa: p,
            gh_m: z,
            t_k: t,
            u_ms: u,
            v_ms: v,
        }
    }

    #[test]
    fn richardson_without_shear_is_infinite() {
        let lo = level(850.0, 1500.0, 285.0, 5.0, 1.0);
        let up = level(700.0, 3000.0, 275.0, 5.0, 1.0);
        assert_eq!(richardson(&lo, &up), f64::INFINITY);
        // A super-adiabatic layer with no shear is -infinity.
        let up = level(700.0, 3000.0, 268.0, 5.0, 1.0);
        assert_eq!(richardson(&lo, &up), f64::NEG_INFINITY);
    }

    #[test]
    fn richardson_value_by_hand() {
        let lo = level(850.0, 1500.0, 285.0, 0.0, 0.0);
        let up = level(700.0, 3000.0, 275.0, 15.0, 0.0);
        let th_lo = 285.0 * (1000.0f64 / 850.0).powf(KAPPA);
        let th_up = 275.0 * (1000.0f64 / 700.0).powf(KAPPA);
        let expect = G / (0.5 * (th_lo + th_up)) * ((th_up - th_lo) / 1500.0) / (0.01f64 * 0.01);
        assert!(close(richardson(&lo, &up), expect, 1e-9));
        assert!(richardson(&lo, &up) > 0.5);
    }

    #[test]
    fn dor_bands_and_edges() {
        assert_eq!(degree_of_richardson(f64::INFINITY), 0);
        assert_eq!(degree_of_richardson(10.0), 0);
        assert_eq!(degree_of_richardson(0.500001), 0);
        assert_eq!(degree_of_richardson(0.5), 1);
        assert_eq!(degree_of_richardson(0.0), 1);
        assert_eq!(degree_of_richardson(-0.249999), 1);
        assert_eq!(degree_of_richardson(-0.25), 2);
        assert_eq!(degree_of_richardson(-0.5), 2);
        assert_eq!(degree_of_richardson(-1.0), 2);
        assert_eq!(degree_of_richardson(-1.000001), 3);
        assert_eq!(degree_of_richardson(-2.0), 3);
        assert_eq!(degree_of_richardson(-2.000001), 4);
        assert_eq!(degree_of_richardson(f64::NEG_INFINITY), 4);
        assert_eq!(degree_of_richardson(f64::NAN), 4);
    }

    #[test]
    fn risk_degree_cases() {
        let r = RiskReading::Fraction;
        assert_eq!(risk_degree(0.0, 0, r), 0.0);
        assert!(close(risk_degree(40.0, 0, r), 0.4, 1e-12));
        assert_eq!(risk_degree(0.0, 2, r), 2.0);
        assert!(close(risk_degree(40.0, 2, r), 1.4 * 3.0, 1e-12));
        assert!(close(risk_degree(40.0, 0, RiskReading::Literal), 40.0, 1e-12));
    }

    #[test]
    fn difficulty_grows_with_risk() {
        assert_eq!(difficulty(20.0, 0.0), 20.0);
        assert!(close(difficulty(20.0, 1.0), 20.0 * (1.0 + (-1.0f64).exp()), 1e-12));
        assert!(difficulty(20.0, 0.1) < difficulty(20.0, 0.5));
        assert!(difficulty(20.0, 5.0) < 40.0);
    }

    #[test]
    fn ground_speed_paper_and_triangle() {
        // Tailwind of 10 m/s eastbound: 120 + 36.
        assert!(close(
            ground_speed(120.0, 10.0, 0.0, 0.0, WindModel::Paper),
            156.0,
            1e-9
        ));
        // Northbound, the same wind is pure cross wind: the paper ignores it.
        let north = std::f64::consts::FRAC_PI_2;
        assert!(close(
            ground_speed(120.0, 10.0, 0.0, north, WindModel::Paper),
            120.0,
            1e-9
        ));
        // The triangle loses speed to the crab angle.
        let tri = ground_speed(120.0, 10.0, 0.0, north, WindModel::Triangle);
        assert!(close(tri, (120.0f64 * 120.0 - 36.0 * 36.0).sqrt(), 1e-9));
        // Headwind stronger than the airspeed: not flyable.
        assert!(ground_speed(120.0, -40.0, 0.0, 0.0, WindModel::Paper) <= 0.0);
    }

    #[test]
    fn feasibility_thresholds() {
        assert_eq!(feasibility(50.0, 2), None);
        assert_eq!(feasibility(50.1, 0), Some(Infeasible::Icing));
        assert_eq!(feasibility(0.0, 3), Some(Infeasible::Convection));
        assert_eq!(feasibility(80.0, 4), Some(Infeasible::IcingAndConvection));
    }
}
