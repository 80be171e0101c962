//! The synthetic column at a point: the fields of [`Params`] and [`State`]
//! evaluated at one latitude and longitude, then integrated up the pressure
//! levels. Each step is one feature of the model (see the parent module's
//! documentation); the steps share the point ([`Point`]) and hand their
//! results on in small structs, so nothing allocates but the column.

use std::f64::consts::TAU;

use super::{
    Column, EARTH_RADIUS_M, GAMMA_DRY, H_SCALE, LEVELS_HPA, LevelValues, Mode, N_BL, N_CELL, N_LAPSE, N_LEVELS,
    N_MOIST, N_PERR, N_TERR, OMEGA, P_SFC_MEAN, PHI_C, Params, R_OVER_G, RHO_SFC, State, Synthetic, T_MEAN, logistic,
    norm, soft_clamp, soft_max8, soft_min, step_down, tropopause_floor, wrap_deg,
};
use crate::meteo::G;

impl Synthetic {
    pub(super) fn column_at(&self, s: &State, lat_deg: f64, lon_deg: f64) -> Column {
        let p = &self.p;
        let pt = Point::new(lat_deg, lon_deg);
        let zonal = Zonal::at(p, s, &pt);
        let moist = Moisture::at(p, s, &pt);
        let fields = Fields {
            prof: profile(p, s, &pt, &zonal, &moist),
            waves: Waves::at(p, s, &pt),
            wind_err: wind_error(p, s, &pt),
            pt,
            zonal,
            moist,
        };
        Column {
            levels: self.march(&fields),
            surface_m: None,
        }
    }

    /// March up the levels with the hypsometric equation.
    fn march(&self, fl: &Fields) -> Vec<LevelValues> {
        let p = &self.p;
        let (pt, w, hi, mo, prof) = (&fl.pt, &fl.waves, &fl.moist.high, &fl.moist, &fl.prof);
        let (pe_l, pe_p) = fl.wind_err;
        // Surface pressure from the geostrophic streamfunction at z* = 0,
        // and the thermal-wind temperature anomaly at the surface.
        let psi_0 = p.wave_a0 * w.pc + p.wpsh.a0 * hi.psi_h;
        let p_s = P_SFC_MEAN + RHO_SFC * pt.f * psi_0 / 100.0;
        let tw_fac = pt.f * T_MEAN / G;
        let tw_sfc = tw_fac * (p.wave_a1 * w.pc - p.wave_a0 * p.tilt * w.ps + p.wpsh.a1 * hi.psi_h);
        let thermal_wind = G / (T_MEAN * EARTH_RADIUS_M);
        let top_n = 2500.0 + 6000.0 * mo.m_n;
        let top_c = prof.cell.top + 1000.0;

        let mut levels = Vec::with_capacity(N_LEVELS);
        let mut z_prev = 0.0;
        let mut t_prev = tropopause_floor(prof.t_at(0.0) + tw_sfc);
        for (k, lc) in self.levels.iter().enumerate() {
            let ln = if k == 0 { (p_s / lc.p).ln() } else { lc.ln_below };
            let tw = tw_fac
                * (lc.da * (lc.cos * w.pc - lc.sin * w.ps) - lc.a * p.tilt * (lc.sin * w.pc + lc.cos * w.ps)
                    + lc.dah * hi.psi_h);
            let mut z = z_prev + R_OVER_G * t_prev * ln;
            let mut t = t_prev;
            for _ in 0..2 {
                t = tropopause_floor(prof.t_at(z) + tw);
                z = z_prev + R_OVER_G * 0.5 * (t_prev + t) * ln;
            }
            let rh_b = mo.rh0 * (-z / p.rh_scale).exp();
            let v_f = step_down((z - p.meiyu.top) / 1000.0);
            let v_n = step_down((z - top_n) / 1000.0);
            let v_c = step_down((z - top_c) / 1000.0);
            let moist = 1.0 - (1.0 - mo.m_f * v_f) * (1.0 - mo.m_n * v_n) * (1.0 - mo.m_c * v_c);
            let rh = rh_b + (100.0 - rh_b) * moist;
            let zs = lc.zs;
            let u_mean = fl.zonal.u_sfc - thermal_wind * (fl.zonal.tq * zs - 0.5 * fl.zonal.gq * zs * zs);
            let psi_l = lc.a * (lc.cos * w.pc_l - lc.sin * w.ps_l + pe_l) + lc.ah * hi.psi_h_l;
            let psi_p = lc.a * (lc.cos * w.pc_p - lc.sin * w.ps_p + pe_p) + lc.ah * hi.psi_h_p;
            levels.push(LevelValues {
                p_hpa: lc.p,
                gh_m: z,
                t_k: t,
                rh_pct: rh,
                u_ms: u_mean - psi_p / EARTH_RADIUS_M,
                v_ms: psi_l / (EARTH_RADIUS_M * pt.cos_phi),
            });
            z_prev = z;
            t_prev = t;
        }
        levels
    }
}

/// Everything the level march reads, evaluated once per column.
struct Fields {
    pt: Point,
    zonal: Zonal,
    waves: Waves,
    moist: Moisture,
    prof: Profile,
    /// The forecast wind error's streamfunction derivatives (lambda, phi).
    wind_err: (f64, f64),
}

/// The point of a column: latitude (clamped short of the poles) and
/// longitude in degrees and radians, and the Coriolis parameter.
struct Point {
    lat_deg: f64,
    lon_deg: f64,
    phi: f64,
    lam: f64,
    sin_phi: f64,
    cos_phi: f64,
    f: f64,
}

impl Point {
    fn new(lat_deg: f64, lon_deg: f64) -> Point {
        let lat_deg = lat_deg.clamp(-89.5, 89.5);
        let phi = lat_deg.to_radians();
        let (sin_phi, cos_phi) = phi.sin_cos();
        Point {
            lat_deg,
            lon_deg,
            phi,
            lam: lon_deg.to_radians(),
            sin_phi,
            cos_phi,
            f: 2.0 * OMEGA * sin_phi,
        }
    }
}

/// A random-phase field: the sum of its modes at the point (not normalised).
#[inline]
fn field(modes: &[Mode], phases: &[f64], pt: &Point) -> f64 {
    let mut n = 0.0;
    for (m, ph) in modes.iter().zip(phases) {
        n += m.value(pt.lam, pt.phi, *ph);
    }
    n
}

/// Zonal-mean temperature, its thermal wind, and the local lapse rate.
struct Zonal {
    t_ref: f64,
    /// (dT/dphi) / f of the reference temperature and of the lapse rate.
    tq: f64,
    gq: f64,
    u_sfc: f64,
    lapse: f64,
}

impl Zonal {
    fn at(p: &Params, s: &State, pt: &Point) -> Zonal {
        let (phi, sin_phi, cos_phi) = (pt.phi, pt.sin_phi, pt.cos_phi);
        let phi_a = (phi * phi + PHI_C * PHI_C).sqrt();
        let th = ((phi_a - s.zone_lat) / p.zone_width).tanh();
        let s_zone = 0.5 * (1.0 + th);
        let ds_zone = 0.5 * (1.0 - th * th) / p.zone_width;
        let sin2 = sin_phi * sin_phi;
        let t_ref = p.t_trop - p.dt_zone * s_zone - p.polar * sin2 * sin2;
        // (d phi_a / d phi) / f, finite at the equator.
        let dphia_over_f = if phi.abs() < 1e-9 {
            1.0 / (2.0 * OMEGA * phi_a)
        } else {
            phi / (phi_a * pt.f)
        };
        let tq = -p.dt_zone * ds_zone * dphia_over_f - p.polar * 4.0 * sin2 * cos_phi / (2.0 * OMEGA);
        let gq = p.dlapse * ds_zone * dphia_over_f;
        let lat_a_deg = phi_a.to_degrees();
        let u_sfc = -4.0 + 3.0 * (1.0 + ((lat_a_deg - 18.0) / 5.0).tanh());
        let n_lapse = field(&p.lapse_modes, &s.lapse, pt);
        let lapse = p.lapse_trop + p.dlapse * s_zone + p.lapse_noise * n_lapse * norm(N_LAPSE);
        Zonal {
            t_ref,
            tq,
            gq,
            u_sfc,
            lapse,
        }
    }
}

/// The synoptic waves' streamfunction sums (cos and sin parts) and their
/// derivatives in lambda (`_l`) and phi (`_p`).
struct Waves {
    pc: f64,
    ps: f64,
    pc_l: f64,
    ps_l: f64,
    pc_p: f64,
    ps_p: f64,
}

impl Waves {
    /// psi = A(z*) sum a E(phi) C(phi) cos(theta + tilt z*).
    fn at(p: &Params, s: &State, pt: &Point) -> Waves {
        let (phi, lam) = (pt.phi, pt.lam);
        let d1 = phi - s.track_lat;
        let d2 = phi + s.track_lat;
        let w2 = p.track_width * p.track_width;
        let g1 = (-d1 * d1 / w2).exp();
        let g2 = (-d2 * d2 / w2).exp();
        let gsum = g1 + g2;
        let dg = -2.0 * (d1 * g1 + d2 * g2) / w2;
        let env = pt.cos_phi * gsum;
        let denv = -pt.sin_phi * gsum + pt.cos_phi * dg;
        let (mut pc, mut ps, mut pc_l, mut ps_l, mut pc_p, mut ps_p) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for (k, w) in p.syn.iter().enumerate() {
            let (st, ct) = (w.m * lam + s.syn_phase[k]).sin_cos();
            let (sc, cc) = (w.n * phi + w.gamma).sin_cos();
            let a = s.syn_amp[k];
            let aec = a * env * cc;
            let dphi = a * (denv * cc - env * w.n * sc);
            pc += aec * ct;
            ps += aec * st;
            pc_l -= aec * w.m * st;
            ps_l += aec * w.m * ct;
            pc_p += dphi * ct;
            ps_p += dphi * st;
        }
        Waves {
            pc,
            ps,
            pc_l,
            ps_l,
            pc_p,
            ps_p,
        }
    }
}

/// The subtropical high: its normalised shape and its streamfunction with
/// the derivatives in lambda and phi.
struct High {
    hn: f64,
    psi_h: f64,
    psi_h_l: f64,
    psi_h_p: f64,
}

impl High {
    fn at(p: &Params, s: &State, pt: &Point) -> High {
        let dl_h = wrap_deg(pt.lon_deg - s.wpsh_lon).to_radians();
        let xh = dl_h * s.wpsh_coslat / p.wpsh.w_lon;
        let yh = (pt.phi - s.wpsh_lat) / p.wpsh.w_lat;
        let hn = (-(xh * xh + yh * yh)).exp();
        let psi_h = s.wpsh_amp * hn;
        High {
            hn,
            psi_h,
            psi_h_l: psi_h * (-2.0 * xh * s.wpsh_coslat / p.wpsh.w_lon),
            psi_h_p: psi_h * (-2.0 * yh / p.wpsh.w_lat),
        }
    }
}

/// Moisture at the point: the rain band, the moist features and the deep
/// cells (which all lie outside the subtropical high), the diurnal cycle
/// that triggers the cells, and the background relative humidity.
struct Moisture {
    high: High,
    /// Moist fractions of the rain band, the moist features and the cells.
    m_f: f64,
    m_n: f64,
    m_c: f64,
    /// Low-level moisture without and with the cells.
    m_low0: f64,
    m_low: f64,
    /// Strength of a deep cell (0..1).
    s_c: f64,
    /// Diurnal cycle by local solar time: 1 at 14:30, 0 at 02:30.
    day: f64,
    /// Background relative humidity at the ground (%).
    rh0: f64,
}

impl Moisture {
    fn at(p: &Params, s: &State, pt: &Point) -> Moisture {
        let high = High::at(p, s, pt);
        let hn = high.hn;
        let lam = pt.lam;
        let n_moist = field(&p.moist, &s.moist, pt) * norm(N_MOIST);
        let me = &p.meiyu;
        let dl_m = wrap_deg(pt.lon_deg - me.lon_c);
        let axis = s.meiyu_lat + me.slope * dl_m + me.meander_amp * (me.meander_m * lam + s.meiyu_meander).sin();
        let across = (pt.lat_deg - axis) / me.width;
        let along = 0.7 + 0.3 * (me.along_m * lam + s.meiyu_along).cos();
        let band_env = (-(dl_m / me.half_width).powi(2)).exp();
        let m_f = me.intensity * band_env * (-across * across).exp() * along * (1.0 - 0.8 * hn);
        let m_n = logistic((n_moist - p.moist_threshold) / 0.35) * (1.0 - 0.6 * hn);
        let m_low0 = 1.0 - (1.0 - m_f) * (1.0 - m_n);

        let lst = s.hour_utc + pt.lon_deg / 15.0;
        let day = (0.5 * (1.0 + (TAU * (lst - 14.5) / 24.0).cos())).powi(3);

        let n_cell = field(&p.cell, &s.cell, pt) * norm(N_CELL);
        // Cells trigger more easily in moist air in the afternoon, hardly at
        // night, in dry air or under the subtropical high.
        let trigger = p.cell_threshold + 0.8 * (1.0 - day) + 0.8 * (1.0 - m_low0) + 1.0 * hn;
        let s_c = logistic((n_cell - trigger) / 0.45);
        let m_c = 0.95 * s_c;
        let m_low = 1.0 - (1.0 - m_low0) * (1.0 - m_c);

        let rh0 = soft_clamp(62.0 + 7.0 * n_moist - 20.0 * hn, 20.0, 92.0);
        Moisture {
            high,
            m_f,
            m_n,
            m_c,
            m_low0,
            m_low,
            s_c,
            day,
            rh0,
        }
    }
}

/// The temperature profile at the point: the zonal mean plus the forecast
/// temperature error, the dry boundary layer, the moist convective layer
/// and a deep cell's layer.
fn profile(p: &Params, s: &State, pt: &Point, zonal: &Zonal, mo: &Moisture) -> Profile {
    let (lapse, day, m_low, m_low0, s_c) = (zonal.lapse, mo.day, mo.m_low, mo.m_low0, mo.s_c);
    // The dry boundary layer: heated from the ground by day (depth in
    // km), deeper where the air is dry, shallow under clouds and rain.
    let n_bl = field(&p.bl, &s.bl, pt) * norm(N_BL);
    let h_day = soft_clamp(p.bl_depth + 0.7 * n_bl + 3.0 * (0.6 - mo.rh0 / 100.0), 0.6, 4.8);
    let h = 1000.0 * (0.2 + (h_day - 0.2) * day * (1.0 - 0.7 * m_low));
    let excess = 1e-3 * (0.25 + 0.35 * day);
    let warm_total = ((GAMMA_DRY + excess - lapse) * h).max(0.0);
    let warm_sfc = soft_min(warm_total, 8.0);
    // Moist convection: from cloud base (900 m) to a top that rises with
    // the moisture and the cells (to about 4 km), night and day.
    let moist_top = 1000.0 * soft_max8(m_low0 * m_low0.sqrt() * (4.0 + 0.6 * day), 3.5 * s_c);
    let moist_thick = (moist_top - MOIST_BASE).max(0.0);
    let moist_excess = 1e-3 * (0.3 + 0.3 * m_low0 + 0.4 * s_c);
    // A deep cell's elevated dry-adiabatic layer, from z_b to z_t.
    // Stronger cells reach higher: its middle rises from 3.2 km to about
    // 7 km and its depth grows to 3 km with the cell's strength.
    let cell_mid = 3200.0 + s_c * (p.cell_mid - 3200.0);
    let cell_thick = 3000.0 * s_c.sqrt();
    Profile {
        t_ref: zonal.t_ref + temperature_error(p, s, pt),
        lapse,
        h,
        warm_total,
        warm_sfc,
        cool_top: warm_total - warm_sfc,
        cap: 500.0 + 0.25 * h,
        noct: 3.5 * (1.0 - day).powi(3) * (1.0 - 0.6 * m_low),
        moist: Layer {
            bottom: MOIST_BASE,
            top: MOIST_BASE + moist_thick,
            warm: ((GAMMA_DRY + moist_excess - lapse) * moist_thick).max(0.0),
            ramp_below: MOIST_BASE - 100.0,
            ramp_above: 1000.0,
        },
        cell: Layer {
            bottom: cell_mid - 0.5 * cell_thick,
            top: cell_mid + 0.5 * cell_thick,
            warm: ((GAMMA_DRY + 0.7e-3 - lapse) * cell_thick).max(0.0),
            ramp_below: CELL_RAMP,
            ramp_above: CELL_RAMP,
        },
    }
}

/// Forecast wind error: a non-divergent streamfunction cos(phi) sum cos(..);
/// its derivatives in lambda and phi (zero for the analysis).
fn wind_error(p: &Params, s: &State, pt: &Point) -> (f64, f64) {
    if s.perr_amp > 0.0 {
        let (mut sum_c, mut sum_ml, mut sum_np) = (0.0, 0.0, 0.0);
        for (m, ph) in p.perr.iter().zip(&s.perr) {
            let (sn, cs) = (m.m * pt.lam + m.n * pt.phi + ph).sin_cos();
            sum_c += cs;
            sum_ml -= m.m * sn;
            sum_np -= m.n * sn;
        }
        let a = s.perr_amp * norm(N_PERR);
        (a * pt.cos_phi * sum_ml, a * (-pt.sin_phi * sum_c + pt.cos_phi * sum_np))
    } else {
        (0.0, 0.0)
    }
}

/// Forecast temperature error (K; zero for the analysis).
fn temperature_error(p: &Params, s: &State, pt: &Point) -> f64 {
    if s.terr_amp > 0.0 {
        s.terr_amp * field(&p.terr, &s.terr, pt) * norm(N_TERR)
    } else {
        0.0
    }
}

/// The temperature profile of a column as a function of height, before the
/// thermal-wind anomaly of the waves (which belongs to pressure levels).
struct Profile {
    t_ref: f64,
    /// Background lapse rate (K/m).
    lapse: f64,
    /// Convective layer depth (m).
    h: f64,
    /// Warming the convective lapse rate needs over the layer (K).
    warm_total: f64,
    /// The part of it that warms the ground (K).
    warm_sfc: f64,
    /// The rest, which cools the top of the layer (K).
    cool_top: f64,
    /// Depth of the stable cap above the layer (m).
    cap: f64,
    /// Nocturnal cooling at the ground (K).
    noct: f64,
    /// The moist convective layer above cloud base.
    moist: Layer,
    /// A deep cell's elevated layer.
    cell: Layer,
}

/// An elevated convective layer: between `bottom` and `top` the lapse rate
/// is slightly super-adiabatic, its bottom `warm / 2` warmer and its top
/// `warm / 2` colder than the background (heat is moved up, not added);
/// stable ramps below and above bring the anomaly back to zero.
struct Layer {
    bottom: f64,
    top: f64,
    warm: f64,
    ramp_below: f64,
    ramp_above: f64,
}

impl Layer {
    #[inline]
    fn anomaly(&self, z: f64) -> f64 {
        if self.warm <= 0.0 {
            return 0.0;
        }
        let half = 0.5 * self.warm;
        let (zb, zt) = (self.bottom, self.top);
        if z >= zb - self.ramp_below && z < zb {
            half * (z - (zb - self.ramp_below)) / self.ramp_below
        } else if z >= zb && z < zt {
            half - self.warm * (z - zb) / (zt - zb)
        } else if z >= zt && z < zt + self.ramp_above {
            -half * (1.0 - (z - zt) / self.ramp_above)
        } else {
            0.0
        }
    }
}

/// Depth of the stable ramps below and above a deep cell's layer (m).
const CELL_RAMP: f64 = 1200.0;
/// Cloud base of the moist convective layer (m).
const MOIST_BASE: f64 = 900.0;

impl Profile {
    fn t_at(&self, z: f64) -> f64 {
        let mut t = self.t_ref - self.lapse * z;
        if z < self.h {
            t += self.warm_sfc - self.warm_total * z / self.h;
        } else if z < self.h + self.cap {
            t -= self.cool_top * (1.0 - (z - self.h) / self.cap);
        }
        if z < 500.0 {
            t -= self.noct * (1.0 - z / 500.0);
        }
        t + self.moist.anomaly(z) + self.cell.anomaly(z)
    }
}

/// Per-level constants of the wave structure in log-pressure height.
#[derive(Clone, Copy, Default)]
pub(super) struct LevelConst {
    p: f64,
    /// ln(p_below / p) from the level below (0 for the lowest).
    ln_below: f64,
    /// Log-pressure height H ln(1000 / p) (m).
    zs: f64,
    /// Wave amplitude factor A(z*) and its derivative (1/m).
    a: f64,
    da: f64,
    /// cos and sin of the westward tilt phase at z*.
    cos: f64,
    sin: f64,
    /// Subtropical high amplitude factor and derivative.
    ah: f64,
    dah: f64,
}

pub(super) fn level_constants(p: &Params) -> [LevelConst; N_LEVELS] {
    let mut out = [LevelConst::default(); N_LEVELS];
    for (k, (lc, &pr)) in out.iter_mut().zip(LEVELS_HPA.iter()).enumerate() {
        let zs = H_SCALE * (1000.0 / pr).ln();
        let (sin, cos) = (p.tilt * zs).sin_cos();
        *lc = LevelConst {
            p: pr,
            ln_below: if k == 0 { 0.0 } else { (LEVELS_HPA[k - 1] / pr).ln() },
            zs,
            a: p.wave_a0 + p.wave_a1 * zs,
            da: p.wave_a1,
            cos,
            sin,
            ah: p.wpsh.a0 + p.wpsh.a1 * zs,
            dah: p.wpsh.a1,
        };
    }
    out
}
