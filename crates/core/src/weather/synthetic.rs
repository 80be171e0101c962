//! The embedded synthetic weather: a seeded, physically plausible atmosphere.
//!
//! A [`Synthetic`] source holds 57 products, valid every 3 hours over 7 days
//! from its first time, on the pressure levels [`LEVELS_HPA`]. Every random
//! parameter is drawn once, when the source is made, from a `ChaCha8Rng` seeded
//! with the seed; the fields are then smooth analytic functions of latitude,
//! longitude and time, so the same seed gives the same weather bit for bit on
//! every machine, and a column costs a few microseconds to evaluate anywhere
//! on the globe. Time is counted from a fixed epoch (2020-05-26 00 UTC, the
//! paper's take-off): a seed is one atmosphere evolving in time, and `first`
//! only chooses which week of it the products cover.
//!
//! What is modelled (tuned to late spring over China, but defined everywhere):
//!
//! - **Temperature.** A zonal-mean profile falling with latitude through a
//!   baroclinic zone (tanh in latitude, centre about 35 deg, moving slowly)
//!   and towards the poles, with a lapse rate of about 5.6 K/km in the
//!   subtropics rising to about 6.8 K/km poleward of the zone (so the 0 and
//!   -14 deg C isotherms lie near 4.7 and 7.1 km at 25N and near 2.8 and
//!   4.9 km at 40N), plus a small travelling lapse-rate perturbation. Travelling
//!   waves and the subtropical high carry the temperature anomalies that
//!   thermal wind balance gives them (warm ridges, cold troughs). A smooth
//!   floor at 216.65 K stands for the tropopause.
//! - **Wind.** The zonal-mean wind is the thermal wind of the temperature
//!   field (westerlies strengthening with height into a jet above the
//!   baroclinic zone; weak easterlies in the deep tropics at low levels).
//!   Travelling synoptic waves (zonal wavenumbers 5-13, tilting westward with
//!   height) and a western-Pacific subtropical high are given as a
//!   streamfunction psi: u = -(1/a) dpsi/dphi, v = 1/(a cos phi) dpsi/dlambda,
//!   differentiated analytically, so the wind is smooth and non-divergent at
//!   every level. The surface pressure carries the geostrophic anomaly
//!   rho f psi, so heights, temperature and wind agree.
//! - **Humidity.** A background relative humidity falling with height
//!   (scale height about 9.5 km), drier under the subtropical high; a
//!   Meiyu-like rain band along the high's north-west flank (about 25-30N
//!   near 115E, WSW-ENE, drifting north, segmented, moist to about 9 km);
//!   travelling moist features from a random-phase field, deeper where
//!   stronger; and saturated deep convective cells. RH reaches 95-100 % in
//!   their cores; icing appears where such air is at -14..0 deg C.
//! - **Convection.** Layers with a slightly super-adiabatic lapse rate
//!   (g/c_p plus 0.25-1 K/km), of three kinds:
//!   - the dry boundary layer, from the ground to a depth that follows
//!     local solar time: about 0.2 km at night, in the afternoon usually
//!     1-3 km, deeper where the air is dry, shallower under clouds and rain.
//!     The sun warms it from below (encroachment, at most about 8 K at the
//!     ground); what that cannot supply cools its top, under a stable cap;
//!   - moist convection inside the moist features, from cloud base (0.9 km)
//!     to about 4 km, night and day;
//!   - rare deep convective cells (a random-phase field above a threshold
//!     that is lower in moist air in the afternoon), whose layer rises with
//!     their strength to about 5.5-8.5 km.
//!
//!   Moist and cell layers move heat up rather than add it (their bottoms
//!   warmer, their tops colder, by up to about 10 K), with stable layers
//!   below (rain-cooled air) and above. A nocturnal inversion cools the
//!   lowest 500 m at night. A Richardson number from two pressure levels is
//!   negative where such a layer spans both: for 2000 m (850-700 hPa) that
//!   is common, for 6000 m (500-400 hPa) it takes a strong cell.
//! - **No terrain.** The ground is at sea level everywhere (`surface_m` is
//!   `None`); levels with a pressure above the surface pressure get
//!   (slightly) negative heights, as reanalyses extrapolate them.
//!
//! Heights are geopotential and hydrostatic: integrated level by level from
//! the surface pressure with the hypsometric equation and the layer-mean
//! (dry, not virtual) temperature of the two reported levels.
//!
//! Forecast error: [`Synthetic::issued`] gives the products as forecast at
//! an issue time. Each feature of the atmosphere (wave phases and amplitudes,
//! the position of the jet, the high, the rain band, the moist features and
//! cells) is displaced by a seeded error that grows with the lead time
//! (valid time minus issue time) and varies smoothly with the issue time,
//! and smooth seeded error fields are added to the temperature (about 0.3 K
//! after a day, 2.5 K at most) and to the streamfunction (about 2 m/s of
//! wind after a day, 10 m/s at most); products valid at
//! or before the issue time are the analysis (no error). Forecasts issued a
//! few hours apart therefore disagree a little, more at long leads.
//!
//! Layout: this file holds the parameters the seed draws (`Params`) and
//! the state they give at a time (`State`); `synthetic/column.rs` evaluates
//! them at a point (`Synthetic::column_at`), one step per feature. The
//! column reads the private fields of both, which a child module may. The
//! tests are in `synthetic/tests.rs`.

use std::f64::consts::{PI, SQRT_2, TAU};

use chrono::{DateTime, Duration, Timelike, Utc};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Column, LevelValues, SourceInfo, WeatherSource};
use crate::meteo::{G, KAPPA, R_DRY};

mod column;
use column::{LevelConst, level_constants};

/// Pressure levels of the synthetic products (hPa), bottom up.
pub const LEVELS_HPA: [f64; 10] = [1000.0, 925.0, 850.0, 700.0, 600.0, 500.0, 400.0, 300.0, 250.0, 200.0];

const N_LEVELS: usize = LEVELS_HPA.len();
/// Products: every 3 hours over 7 days, both ends included.
const N_PRODUCTS: i64 = 57;
const STEP_HOURS: i64 = 3;

const EARTH_RADIUS_M: f64 = 6.371e6;
const OMEGA: f64 = 7.292e-5;
/// Dry adiabatic lapse rate g / c_p (K/m), with c_p = R / kappa.
const GAMMA_DRY: f64 = G * KAPPA / R_DRY;
/// R / g (m/K), the hypsometric factor.
const R_OVER_G: f64 = R_DRY / G;
/// Reference temperature of the thermal wind and the log-pressure height.
const T_MEAN: f64 = 260.0;
/// Scale height of the log-pressure height z* = H ln(1000 / p) (m).
const H_SCALE: f64 = R_DRY * T_MEAN / G;
const RHO_SFC: f64 = 1.2;
const P_SFC_MEAN: f64 = 1012.0;
const T_TROPOPAUSE: f64 = 216.65;
/// Cosine of the latitude at which the random-phase fields are isotropic.
const REF_COS: f64 = 0.819_152_044_288_991_8; // cos 35 deg
/// Smoothing of |latitude| near the equator (rad).
const PHI_C: f64 = 5.0 * PI / 180.0;

const N_SYN: usize = 6;
const N_MOIST: usize = 8;
const N_BL: usize = 4;
const N_CELL: usize = 10;
const N_LAPSE: usize = 3;
const N_TERR: usize = 4;
const N_PERR: usize = 4;

/// A seeded source of synthetic forecast products.
pub struct Synthetic {
    seed: u64,
    first: DateTime<Utc>,
    issue: DateTime<Utc>,
    times: Vec<DateTime<Utc>>,
    p: Params,
    levels: [LevelConst; N_LEVELS],
    /// The time-dependent state of every feature, per product.
    states: Vec<State>,
}

impl Synthetic {
    /// Products every 3 h for 7 days from `first` (57 products), as forecast
    /// at `first` (the first product is the analysis).
    pub fn new(seed: u64, first: DateTime<Utc>) -> Synthetic {
        Synthetic::issued(seed, first, first)
    }

    /// The same atmosphere as [`Synthetic::new`] (same seed, same `first`,
    /// same 57 valid times), as forecast at `issue`: each product valid
    /// after `issue` carries a forecast error that grows with its lead time;
    /// products valid at or before `issue` are the analysis. Forecasts
    /// issued a few hours apart differ a little.
    pub fn issued(seed: u64, first: DateTime<Utc>, issue: DateTime<Utc>) -> Synthetic {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let p = Params::draw(&mut rng);
        let levels = level_constants(&p);
        let mut times = Vec::with_capacity(N_PRODUCTS as usize);
        for i in 0..N_PRODUCTS {
            match first.checked_add_signed(Duration::hours(STEP_HOURS * i)) {
                Some(t) => times.push(t),
                None => break,
            }
        }
        let issue_h = hours_since_epoch(issue);
        let states = times
            .iter()
            .map(|&t| {
                let t_h = hours_since_epoch(t);
                let hour_utc = f64::from(t.hour()) + f64::from(t.minute()) / 60.0 + f64::from(t.second()) / 3600.0;
                p.state(t_h, issue_h, hour_utc)
            })
            .collect();
        Synthetic {
            seed,
            first,
            issue,
            times,
            p,
            levels,
            states,
        }
    }

    /// The time the products were forecast at.
    pub fn issue_time(&self) -> DateTime<Utc> {
        self.issue
    }
}

impl WeatherSource for Synthetic {
    fn info(&self) -> SourceInfo {
        let description = if self.issue == self.first {
            format!("synthetic weather, seed {}", self.seed)
        } else {
            format!(
                "synthetic weather, seed {}, issued {}",
                self.seed,
                self.issue.format("%Y-%m-%d %H:%MZ")
            )
        };
        SourceInfo {
            kind: "synthetic".into(),
            description,
            reference_time: Some(self.issue),
        }
    }

    fn valid_times(&self) -> &[DateTime<Utc>] {
        &self.times
    }

    /// The same atmosphere and valid times, as forecast at `issue` (see
    /// [`Synthetic::issued`]).
    fn reissued(&self, issue: DateTime<Utc>) -> Option<std::sync::Arc<dyn WeatherSource>> {
        Some(std::sync::Arc::new(Synthetic::issued(self.seed, self.first, issue)))
    }

    /// The column at (lat, lon); an empty column (no data) for a product
    /// index past the last product.
    fn column(&self, product: usize, lat: f64, lon: f64) -> Column {
        match self.states.get(product) {
            Some(s) => self.column_at(s, lat, lon),
            None => Column::default(),
        }
    }
}

/// A smooth random process of the issue time, of unit variance, that
/// decides the sign and size of one forecast error.
#[derive(Clone, Copy, Default)]
struct ErrProc {
    rate: f64,
    chi: f64,
}

impl ErrProc {
    fn draw(rng: &mut ChaCha8Rng) -> ErrProc {
        ErrProc {
            rate: TAU / rng.random_range(96.0..240.0),
            chi: rng.random_range(0.0..TAU),
        }
    }

    fn at(&self, issue_h: f64) -> f64 {
        SQRT_2 * (self.rate * issue_h + self.chi).cos()
    }
}

/// One travelling plane wave of a random-phase field: cos(m lambda + n phi +
/// phase), phase = phase0 - omega t.
#[derive(Clone, Copy, Default)]
struct Mode {
    /// Zonal wavenumber (an integer, so the field is periodic in longitude).
    m: f64,
    /// Meridional wavenumber (per radian).
    n: f64,
    /// rad per hour.
    omega: f64,
    phase0: f64,
    err: ErrProc,
}

impl Mode {
    /// A mode of wavelength `l_km` (at 35 deg) with a random direction,
    /// drifting with velocity (east, north) in m/s.
    fn draw(rng: &mut ChaCha8Rng, l_km: (f64, f64), east: (f64, f64), north: (f64, f64)) -> Mode {
        let l = 1e3 * rng.random_range(l_km.0..l_km.1);
        let dir = rng.random_range(0.0..TAU);
        let k = TAU / l;
        let m = (k * dir.cos() * EARTH_RADIUS_M * REF_COS).round();
        let n = k * dir.sin() * EARTH_RADIUS_M;
        let ce = rng.random_range(east.0..east.1);
        let cn = rng.random_range(north.0..north.1);
        let kx = m / (EARTH_RADIUS_M * REF_COS);
        let ky = n / EARTH_RADIUS_M;
        Mode {
            m,
            n,
            omega: (kx * ce + ky * cn) * 3600.0,
            phase0: rng.random_range(0.0..TAU),
            err: ErrProc::draw(rng),
        }
    }

    #[inline]
    fn value(&self, lam: f64, phi: f64, phase: f64) -> f64 {
        (self.m * lam + self.n * phi + phase).cos()
    }

    fn phase(&self, t_h: f64, issue_h: f64, err: f64) -> f64 {
        self.phase0 - self.omega * t_h + err * self.err.at(issue_h)
    }
}

/// A synoptic wave of the streamfunction.
#[derive(Clone, Copy, Default)]
struct SynWave {
    m: f64,
    n: f64,
    gamma: f64,
    /// Streamfunction amplitude at z* = 6 km (m^2/s).
    psi: f64,
    omega: f64,
    phase0: f64,
    /// Amplitude evolution: psi (1 + 0.35 sin(nu t + chi)).
    nu: f64,
    chi: f64,
    err_phase: ErrProc,
    err_amp: ErrProc,
}

impl SynWave {
    /// A long wave (zonal wavenumber 5-8) or a short one (9-13).
    fn draw(rng: &mut ChaCha8Rng, long: bool) -> SynWave {
        let deg = PI / 180.0;
        let m = if long {
            rng.random_range(5..=8)
        } else {
            rng.random_range(9..=13)
        };
        let m = f64::from(m);
        let vhat = if long {
            rng.random_range(6.0..10.0)
        } else {
            rng.random_range(3.5..6.0)
        };
        let c = if long {
            rng.random_range(4.0..9.0)
        } else {
            rng.random_range(8.0..14.0)
        };
        SynWave {
            m,
            n: rng.random_range(-6.0..6.0),
            gamma: rng.random_range(0.0..TAU),
            psi: vhat * EARTH_RADIUS_M * REF_COS / m,
            omega: c * m / (EARTH_RADIUS_M * (40.0 * deg).cos()) * 3600.0,
            phase0: rng.random_range(0.0..TAU),
            nu: TAU / rng.random_range(48.0..120.0),
            chi: rng.random_range(0.0..TAU),
            err_phase: ErrProc::draw(rng),
            err_amp: ErrProc::draw(rng),
        }
    }
}

struct Wpsh {
    lon0: f64,
    lat0: f64,
    lon_osc: f64,
    lon_rate: f64,
    lon_chi: f64,
    lat_drift: f64,
    psi: f64,
    w_lon: f64,
    w_lat: f64,
    /// Vertical structure A_H(z*) = a0 + a1 z*.
    a0: f64,
    a1: f64,
    err_lon: ErrProc,
    err_lat: ErrProc,
    err_amp: ErrProc,
}

impl Wpsh {
    fn draw(rng: &mut ChaCha8Rng) -> Wpsh {
        let deg = PI / 180.0;
        Wpsh {
            lon0: rng.random_range(127.0..137.0),
            lat0: rng.random_range(19.5..22.5),
            lon_osc: rng.random_range(2.0..5.0),
            lon_rate: TAU / rng.random_range(96.0..168.0),
            lon_chi: rng.random_range(0.0..TAU),
            lat_drift: rng.random_range(0.0..0.2) / 24.0,
            psi: rng.random_range(5.0..9.0) * (8.0 * deg * EARTH_RADIUS_M) / 0.858,
            w_lon: rng.random_range(16.0..24.0) * deg,
            w_lat: rng.random_range(7.0..9.0) * deg,
            a0: 0.6,
            a1: 0.4 / 6000.0,
            err_lon: ErrProc::draw(rng),
            err_lat: ErrProc::draw(rng),
            err_amp: ErrProc::draw(rng),
        }
    }
}

struct Meiyu {
    lon_c: f64,
    half_width: f64,
    lat0: f64,
    slope: f64,
    /// Northward drift (deg per hour).
    drift: f64,
    meander_amp: f64,
    meander_m: f64,
    meander_omega: f64,
    meander_chi: f64,
    along_m: f64,
    along_omega: f64,
    along_chi: f64,
    width: f64,
    intensity: f64,
    top: f64,
    err_lat: ErrProc,
    err_meander: ErrProc,
    err_along: ErrProc,
}

impl Meiyu {
    fn draw(rng: &mut ChaCha8Rng) -> Meiyu {
        let deg = PI / 180.0;
        let mut meiyu = Meiyu {
            lon_c: rng.random_range(111.0..119.0),
            half_width: rng.random_range(28.0..36.0),
            lat0: rng.random_range(25.5..28.5),
            slope: rng.random_range(0.1..0.22),
            drift: rng.random_range(0.05..0.25) / 24.0,
            meander_amp: rng.random_range(0.7..1.7),
            meander_m: f64::from(rng.random_range(14..=22)),
            meander_omega: 0.0,
            meander_chi: rng.random_range(0.0..TAU),
            along_m: f64::from(rng.random_range(24..=36)),
            along_omega: 0.0,
            along_chi: rng.random_range(0.0..TAU),
            width: rng.random_range(1.8..2.6),
            intensity: rng.random_range(0.92..0.98),
            top: rng.random_range(8000.0..10_000.0),
            err_lat: ErrProc::draw(rng),
            err_meander: ErrProc::draw(rng),
            err_along: ErrProc::draw(rng),
        };
        // Meander and rain segments travel east at 6-12 m/s along 28N.
        let lat_band = 28.0 * deg;
        meiyu.meander_omega =
            rng.random_range(6.0..10.0) * meiyu.meander_m / (EARTH_RADIUS_M * lat_band.cos()) * 3600.0;
        meiyu.along_omega = rng.random_range(8.0..12.0) * meiyu.along_m / (EARTH_RADIUS_M * lat_band.cos()) * 3600.0;
        meiyu
    }
}

/// Every random parameter of the atmosphere, drawn once per seed.
struct Params {
    t_trop: f64,
    dt_zone: f64,
    polar: f64,
    zone_lat0: f64,
    zone_width: f64,
    zone_osc: f64,
    zone_rate: f64,
    zone_chi: f64,
    zone_err: ErrProc,
    lapse_trop: f64,
    dlapse: f64,
    lapse_noise: f64,
    lapse_modes: [Mode; N_LAPSE],
    syn: [SynWave; N_SYN],
    track_offset: f64,
    track_width: f64,
    tilt: f64,
    wave_a0: f64,
    wave_a1: f64,
    wpsh: Wpsh,
    meiyu: Meiyu,
    moist: [Mode; N_MOIST],
    moist_threshold: f64,
    rh_scale: f64,
    bl: [Mode; N_BL],
    bl_depth: f64,
    cell: [Mode; N_CELL],
    cell_threshold: f64,
    cell_mid: f64,
    terr: [Mode; N_TERR],
    perr: [Mode; N_PERR],
}

/// The time-dependent state of the features at one valid time.
struct State {
    hour_utc: f64,
    zone_lat: f64,
    track_lat: f64,
    syn_phase: [f64; N_SYN],
    syn_amp: [f64; N_SYN],
    wpsh_lon: f64,
    wpsh_lat: f64,
    wpsh_coslat: f64,
    wpsh_amp: f64,
    meiyu_lat: f64,
    meiyu_meander: f64,
    meiyu_along: f64,
    moist: [f64; N_MOIST],
    bl: [f64; N_BL],
    cell: [f64; N_CELL],
    lapse: [f64; N_LAPSE],
    terr: [f64; N_TERR],
    terr_amp: f64,
    perr: [f64; N_PERR],
    /// Streamfunction amplitude of the wind error (m^2/s).
    perr_amp: f64,
}

fn modes<const N: usize>(rng: &mut ChaCha8Rng, l_km: (f64, f64), east: (f64, f64), north: (f64, f64)) -> [Mode; N] {
    let mut out = [Mode::default(); N];
    for m in out.iter_mut() {
        *m = Mode::draw(rng, l_km, east, north);
    }
    out
}

impl Params {
    fn draw(rng: &mut ChaCha8Rng) -> Params {
        let deg = PI / 180.0;
        let t_trop = rng.random_range(301.7..303.3);
        let dt_zone = rng.random_range(10.5..13.5);
        let polar = rng.random_range(10.0..14.0);
        let zone_lat0 = rng.random_range(33.5..36.5) * deg;
        let zone_width = rng.random_range(9.0..11.0) * deg;
        let zone_osc = rng.random_range(1.0..2.0) * deg;
        let zone_rate = TAU / rng.random_range(72.0..144.0);
        let zone_chi = rng.random_range(0.0..TAU);
        let zone_err = ErrProc::draw(rng);
        let lapse_trop = rng.random_range(5.45..5.75) * 1e-3;
        let dlapse = rng.random_range(1.05..1.35) * 1e-3;
        let lapse_noise = 0.25e-3;
        let lapse_modes = modes::<N_LAPSE>(rng, (2000.0, 4000.0), (2.0, 6.0), (-1.0, 1.0));

        let mut syn = [SynWave::default(); N_SYN];
        for (k, w) in syn.iter_mut().enumerate() {
            // The first three are the long waves.
            *w = SynWave::draw(rng, k < 3);
        }
        let track_offset = rng.random_range(3.0..7.0) * deg;
        let track_width = rng.random_range(12.0..16.0) * deg;
        let tilt = rng.random_range(0.6..1.0) * (PI / 2.0) / 10_000.0;

        let wpsh = Wpsh::draw(rng);
        let meiyu = Meiyu::draw(rng);

        let moist = modes::<N_MOIST>(rng, (900.0, 2200.0), (6.0, 10.0), (-2.0, 2.0));
        let moist_threshold = rng.random_range(1.15..1.35);
        let rh_scale = rng.random_range(9000.0..10_000.0);
        let bl = modes::<N_BL>(rng, (600.0, 1500.0), (2.0, 4.0), (-1.0, 1.0));
        let bl_depth = rng.random_range(2.3..2.6);
        let cell = modes::<N_CELL>(rng, (300.0, 600.0), (5.0, 12.0), (-3.0, 3.0));
        let cell_threshold = rng.random_range(1.45..1.65);
        let cell_mid = rng.random_range(6800.0..7200.0);
        let terr = modes::<N_TERR>(rng, (1500.0, 3000.0), (4.0, 8.0), (-1.0, 1.0));
        let perr = modes::<N_PERR>(rng, (1500.0, 3000.0), (4.0, 8.0), (-1.0, 1.0));
        Params {
            t_trop,
            dt_zone,
            polar,
            zone_lat0,
            zone_width,
            zone_osc,
            zone_rate,
            zone_chi,
            zone_err,
            lapse_trop,
            dlapse,
            lapse_noise,
            lapse_modes,
            syn,
            track_offset,
            track_width,
            tilt,
            wave_a0: 0.35,
            wave_a1: 0.65 / 6000.0,
            wpsh,
            meiyu,
            moist,
            moist_threshold,
            rh_scale,
            bl,
            bl_depth,
            cell,
            cell_threshold,
            cell_mid,
            terr,
            perr,
        }
    }

    /// The features at `t_h` hours after the epoch, as forecast at
    /// `issue_h` (hours after the epoch); `hour_utc` is the time of day.
    fn state(&self, t_h: f64, issue_h: f64, hour_utc: f64) -> State {
        let deg = PI / 180.0;
        let lead = (t_h - issue_h).max(0.0);
        // Error sizes: saturating growth s_inf (1 - exp(-lead / tau)).
        let grow = |s_inf: f64, tau_h: f64| s_inf * (1.0 - (-lead / tau_h).exp());
        let zone_lat = self.zone_lat0
            + self.zone_osc * (self.zone_rate * t_h + self.zone_chi).sin()
            + grow(1.5 * deg, 150.0) * self.zone_err.at(issue_h);
        let track_lat = zone_lat + self.track_offset;
        let (e_ph, e_amp) = (grow(1.2, 200.0), grow(0.4, 200.0));
        let mut syn_phase = [0.0; N_SYN];
        let mut syn_amp = [0.0; N_SYN];
        for (k, w) in self.syn.iter().enumerate() {
            syn_phase[k] = w.phase0 - w.omega * t_h + e_ph * w.err_phase.at(issue_h);
            let amp = 1.0 + 0.35 * (w.nu * t_h + w.chi).sin();
            syn_amp[k] = w.psi * amp * (1.0 + e_amp * w.err_amp.at(issue_h)).max(0.0);
        }
        let h = &self.wpsh;
        let wpsh_lon =
            h.lon0 + h.lon_osc * (h.lon_rate * t_h + h.lon_chi).sin() + grow(5.0, 150.0) * h.err_lon.at(issue_h);
        let wpsh_lat_deg = h.lat0 + slow_drift(h.lat_drift, t_h) + grow(1.5, 150.0) * h.err_lat.at(issue_h);
        let wpsh_lat = wpsh_lat_deg * deg;
        let wpsh_amp = h.psi * (1.0 + grow(0.25, 150.0) * h.err_amp.at(issue_h)).max(0.0);
        let me = &self.meiyu;
        let meiyu_lat = me.lat0 + slow_drift(me.drift, t_h) + grow(2.0, 120.0) * me.err_lat.at(issue_h);
        let meiyu_meander = me.meander_chi - me.meander_omega * t_h + grow(1.5, 96.0) * me.err_meander.at(issue_h);
        let meiyu_along = me.along_chi - me.along_omega * t_h + grow(2.0, 72.0) * me.err_along.at(issue_h);
        let phases = |ms: &[Mode], out: &mut [f64], err: f64| {
            for (o, m) in out.iter_mut().zip(ms) {
                *o = m.phase(t_h, issue_h, err);
            }
        };
        let mut moist = [0.0; N_MOIST];
        phases(&self.moist, &mut moist, grow(2.0, 96.0));
        let mut bl = [0.0; N_BL];
        phases(&self.bl, &mut bl, grow(1.5, 96.0));
        let mut cell = [0.0; N_CELL];
        phases(&self.cell, &mut cell, grow(PI, 24.0));
        let mut lapse = [0.0; N_LAPSE];
        phases(&self.lapse_modes, &mut lapse, grow(1.0, 120.0));
        // The temperature error pattern evolves with the issue time and is
        // carried along with valid time.
        let mut terr = [0.0; N_TERR];
        for (o, m) in terr.iter_mut().zip(&self.terr) {
            *o = m.phase0 - m.omega * t_h + m.err.rate * issue_h;
        }
        let mut perr = [0.0; N_PERR];
        for (o, m) in perr.iter_mut().zip(&self.perr) {
            *o = m.phase0 - m.omega * t_h + m.err.rate * issue_h;
        }
        State {
            hour_utc,
            zone_lat,
            track_lat,
            syn_phase,
            syn_amp,
            wpsh_lon,
            wpsh_lat,
            wpsh_coslat: wpsh_lat.cos(),
            wpsh_amp,
            meiyu_lat,
            meiyu_meander,
            meiyu_along,
            moist,
            bl,
            cell,
            lapse,
            terr,
            terr_amp: grow(2.5, 200.0),
            perr,
            // About 10 m/s of wind error at saturation (wavelength ~2000 km),
            // 2 m/s after a day.
            perr_amp: grow(10.0 * 2.0e6 / TAU, 150.0),
        }
    }
}

/// The synthetic atmosphere's time origin: 2020-05-26 00:00 UTC, the
/// paper's take-off. A seed is one atmosphere evolving in time; `first`
/// only chooses which week of it the products cover.
const EPOCH_UNIX_S: i64 = 1_590_451_200;

fn hours_since_epoch(t: DateTime<Utc>) -> f64 {
    (t.timestamp() - EPOCH_UNIX_S) as f64 / 3600.0
}

/// A drift at `rate` per hour near the epoch that stays bounded (a
/// 60-day oscillation), so any date gives a plausible state.
fn slow_drift(rate: f64, t_h: f64) -> f64 {
    const PERIOD_H: f64 = 60.0 * 24.0;
    rate * PERIOD_H / TAU * (TAU * t_h / PERIOD_H).sin()
}

/// Normalisation of a sum of `n` unit cosines to unit variance.
#[inline]
fn norm(n: usize) -> f64 {
    (2.0 / n as f64).sqrt()
}

#[inline]
fn logistic(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// Longitude difference wrapped to [-180, 180).
#[inline]
fn wrap_deg(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// A smooth min(x, cap) for x >= 0.
#[inline]
fn soft_min(x: f64, cap: f64) -> f64 {
    let r = x / cap;
    x / (1.0 + r * r * r * r).sqrt().sqrt()
}

/// A smooth max(a, b) of non-negative numbers: (a^8 + b^8)^(1/8).
#[inline]
fn soft_max8(a: f64, b: f64) -> f64 {
    let (a2, b2) = (a * a, b * b);
    let (a4, b4) = (a2 * a2, b2 * b2);
    (a4 * a4 + b4 * b4).sqrt().sqrt().sqrt()
}

/// A smooth clamp of x to about lo..hi.
#[inline]
fn soft_clamp(x: f64, lo: f64, hi: f64) -> f64 {
    let w = 0.1 * (hi - lo);
    let smax = |a: f64, b: f64| 0.5 * (a + b + ((a - b) * (a - b) + w * w).sqrt());
    let smin = |a: f64, b: f64| 0.5 * (a + b - ((a - b) * (a - b) + w * w).sqrt());
    smin(smax(x, lo), hi)
}

/// A smooth step from 1 (x << 0) to 0 (x >> 0), 0.5 at 0.
#[inline]
fn step_down(x: f64) -> f64 {
    0.5 * (1.0 - x / (1.0 + x * x).sqrt())
}

/// A smooth floor at the tropopause temperature.
#[inline]
fn tropopause_floor(t: f64) -> f64 {
    let d = t - T_TROPOPAUSE;
    T_TROPOPAUSE + 0.5 * (d + (d * d + 4.0).sqrt())
}

#[cfg(test)]
mod tests;
