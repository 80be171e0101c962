//! Weather sources: forecast products as columns of pressure levels.
//!
//! A source holds a series of forecast products (valid every 3 hours for the
//! synthetic source, whatever the files hold for GRIB). The planning grid asks
//! a source for the column of pressure levels at a point and a product, then
//! interpolates it to the flight altitude by geopotential height.

pub mod grib;
pub mod synthetic;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use chrono::{DateTime, Utc};

use crate::geo::Bounds;
use crate::mission::{SourceKind, WeatherSpec};

/// The values of one pressure level at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelValues {
    pub p_hpa: f64,
    /// Geopotential height (gpm).
    pub gh_m: f64,
    pub t_k: f64,
    pub rh_pct: f64,
    /// Zonal wind, positive toward the east (m/s).
    pub u_ms: f64,
    /// Meridional wind, positive toward the north (m/s).
    pub v_ms: f64,
}

/// A vertical column at one point and one valid time: the pressure levels of
/// free air, ordered from the lowest (highest pressure) up.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Column {
    pub levels: Vec<LevelValues>,
    /// Height of the ground (gpm) where the source knows it. Levels below it
    /// are not free air and are already left out of `levels`.
    pub surface_m: Option<f64>,
}

/// What a source says about itself, for status lines and JSON.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceInfo {
    /// Short kind: "synthetic" or "grib2".
    pub kind: String,
    /// Human description: the seed, or the files and the centre.
    pub description: String,
    /// Reference (analysis) time of the products, where known.
    pub reference_time: Option<DateTime<Utc>>,
}

/// A series of forecast products.
pub trait WeatherSource: Send + Sync {
    fn info(&self) -> SourceInfo;
    /// Valid times of the products, in increasing order; never empty.
    fn valid_times(&self) -> &[DateTime<Utc>];
    /// The column at (lat, lon) in the product with index `product`.
    fn column(&self, product: usize, lat: f64, lon: f64) -> Column;
    /// Index of the product valid at or just before `t` (the product in force
    /// at that time); the first product when `t` is before all of them.
    fn product_at(&self, t: DateTime<Utc>) -> usize {
        let times = self.valid_times();
        times.iter().rposition(|vt| *vt <= t).unwrap_or_default()
    }
    /// The same products as forecast at `issue` (the synthetic source models
    /// a forecast error that grows with lead time, so a later issue revises
    /// them); `None` when the products do not depend on when they were
    /// issued (a GRIB file is one issue: it stands for itself). See
    /// [`reissue`].
    fn reissued(&self, _issue: DateTime<Utc>) -> Option<Arc<dyn WeatherSource>> {
        None
    }
}

/// A source as issued at `issue`: its reissue, or the source itself.
pub fn reissue(source: &Arc<dyn WeatherSource>, issue: DateTime<Utc>) -> Arc<dyn WeatherSource> {
    source.reissued(issue).unwrap_or_else(|| source.clone())
}

/// What a source is opened for: where, when and at which altitude it will
/// be asked for columns.
#[derive(Debug, Clone, Copy)]
pub struct Needs<'a> {
    /// The grid's box: a GRIB product must cover it.
    pub bounds: Bounds,
    /// The take-off: the synthetic products start here; a GRIB file's
    /// product in force then is checked.
    pub takeoff: DateTime<Utc>,
    /// The flight altitude: a GRIB file's levels must reach it at one of
    /// `points` at least.
    pub altitude_m: f64,
    /// The route's endpoints (lat, lon).
    pub points: [(f64, f64); 2],
    /// What to name in errors (the mission file).
    pub origin: &'a str,
}

/// Opens the weather source a spec names; GRIB paths relative to
/// `base_dir`.
pub fn open(spec: &WeatherSpec, base_dir: Option<&Path>, needs: &Needs<'_>) -> anyhow::Result<Arc<dyn WeatherSource>> {
    match spec.source {
        SourceKind::Synthetic => Ok(Arc::new(synthetic::Synthetic::new(spec.seed, needs.takeoff))),
        SourceKind::Grib => Ok(Arc::new(open_grib(spec, base_dir, needs)?)),
    }
}

/// Checks a source opened for other needs against `needs` (a GRIB file's
/// levels must reach the altitude).
pub fn check(spec: &WeatherSpec, source: &dyn WeatherSource, needs: &Needs<'_>) -> anyhow::Result<()> {
    match spec.source {
        SourceKind::Synthetic => Ok(()),
        SourceKind::Grib => {
            let levels = |product: usize| {
                let (la, lo) = needs.points[0];
                let col = source.column(product, la, lo);
                col.levels.iter().map(|l| l.p_hpa).collect()
            };
            check_levels(source, needs, &source.info().description, &levels)
        }
    }
}

/// Opens GRIB2 files (paths relative to `base_dir`), keeping the grid's box,
/// and refuses a product that does not cover the grid or whose levels do not
/// reach the flight altitude.
fn open_grib(spec: &WeatherSpec, base_dir: Option<&Path>, needs: &Needs<'_>) -> anyhow::Result<grib::GribSource> {
    let paths: Vec<PathBuf> = spec
        .files
        .iter()
        .map(|p| match base_dir {
            Some(dir) if p.is_relative() => dir.join(p),
            _ => p.to_path_buf(),
        })
        .collect();
    let b = needs.bounds;
    let src = grib::GribSource::open_region(&paths, Some(b))?;
    src.covers(b)?;
    check_levels(&src, needs, &src.files().join(", "), &|p| src.levels_hpa(p))?;
    Ok(src)
}

/// The levels must reach the flight altitude somewhere on the route; the
/// error names `files` and the product's pressure levels, `levels(product)`.
fn check_levels(
    src: &dyn WeatherSource,
    needs: &Needs<'_>,
    files: &str,
    levels: &dyn Fn(usize) -> Vec<f64>,
) -> anyhow::Result<()> {
    let z = needs.altitude_m;
    let product = src.product_at(needs.takeoff);
    let reached = needs.points.iter().any(|&(la, lo)| {
        let col = src.column(product, la, lo);
        col.at_altitude(z) != Err(NoValue::OutOfRange) || col.surface_m.is_some_and(|g| z < g)
    });
    if !reached {
        let (la, lo) = needs.points[0];
        let col = src.column(product, la, lo);
        let top = col.levels.last().map(|l| l.gh_m).unwrap_or(f64::NAN);
        let bottom = col.levels.first().map(|l| l.gh_m).unwrap_or(f64::NAN);
        let levels: Vec<String> = levels(product).iter().map(|p| p.to_string()).collect();
        anyhow::bail!(
            "{}: route.altitude_m: {z} m lies outside the levels of {files} ({bottom:.0}..{top:.0} gpm at the start, levels {} hPa)",
            needs.origin,
            levels.join(", ")
        );
    }
    Ok(())
}

/// The fields of a column interpolated to one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtAltitude {
    pub t_c: f64,
    pub rh_pct: f64,
    pub u_ms: f64,
    pub v_ms: f64,
    /// Pressure (hPa), interpolated in log-pressure.
    pub p_hpa: f64,
    /// Richardson number between the two levels around the altitude.
    pub ri: f64,
}

/// Why a column gives no values at an altitude.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoValue {
    /// The altitude is below the ground at this point.
    BelowGround,
    /// The column's levels do not bracket the altitude.
    OutOfRange,
}

impl Column {
    /// Interpolates the column linearly in geopotential height to `z_m`, and
    /// computes the Richardson number from the two levels around it.
    pub fn at_altitude(&self, z_m: f64) -> Result<AtAltitude, NoValue> {
        if let Some(s) = self.surface_m
            && z_m < s
        {
            return Err(NoValue::BelowGround);
        }
        let lv = &self.levels;
        let k = lv
            .windows(2)
            .position(|w| w[0].gh_m <= z_m && z_m <= w[1].gh_m)
            .ok_or(NoValue::OutOfRange)?;
        let (a, b) = (&lv[k], &lv[k + 1]);
        let span = b.gh_m - a.gh_m;
        if span <= 0.0 {
            return Err(NoValue::OutOfRange);
        }
        let w = (z_m - a.gh_m) / span;
        let lerp = |x: f64, y: f64| x + (y - x) * w;
        let ri = crate::meteo::richardson(&sample(a), &sample(b));
        Ok(AtAltitude {
            t_c: lerp(a.t_k, b.t_k) - crate::meteo::T0_K,
            rh_pct: lerp(a.rh_pct, b.rh_pct),
            u_ms: lerp(a.u_ms, b.u_ms),
            v_ms: lerp(a.v_ms, b.v_ms),
            p_hpa: (lerp(a.p_hpa.ln(), b.p_hpa.ln())).exp(),
            ri,
        })
    }
}

fn sample(l: &LevelValues) -> crate::meteo::LevelSample {
    crate::meteo::LevelSample {
        p_hpa: l.p_hpa,
        gh_m: l.gh_m,
        t_k: l.t_k,
        u_ms: l.u_ms,
        v_ms: l.v_ms,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lv(p: f64, z: f64, t: f64, rh: f64, u: f64) -> LevelValues {
        LevelValues {
            p_hpa: p,
            gh_m: z,
            t_k: t,
            rh_pct: rh,
            u_ms: u,
            v_ms: 0.0,
        }
    }

    #[test]
    fn interpolates_between_the_levels_around_the_altitude() {
        let col = Column {
            levels: vec![
                lv(850.0, 1500.0, 285.0, 80.0, 5.0),
                lv(700.0, 3000.0, 275.0, 60.0, 10.0),
                lv(500.0, 5600.0, 258.0, 40.0, 20.0),
            ],
            surface_m: None,
        };
        let a = col.at_altitude(2250.0).expect("bracketed");
        assert!((a.t_c - (280.0 - 273.15)).abs() < 1e-9);
        assert!((a.rh_pct - 70.0).abs() < 1e-9);
        assert!((a.u_ms - 7.5).abs() < 1e-9);
        assert!(a.p_hpa < 850.0 && a.p_hpa > 700.0);
        assert!(a.ri > 0.5);
        assert_eq!(col.at_altitude(1000.0), Err(NoValue::OutOfRange));
        assert_eq!(col.at_altitude(6000.0), Err(NoValue::OutOfRange));
        let ground = Column {
            surface_m: Some(2500.0),
            ..col
        };
        assert_eq!(ground.at_altitude(2250.0), Err(NoValue::BelowGround));
    }
}
