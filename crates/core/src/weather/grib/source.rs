//! [`GribSource`]: the forecast products assembled from the decoded fields
//! of one or several files (grouped by valid time, cropped to a region),
//! and the columns of pressure levels it gives the planning grid.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use chrono::{DateTime, SecondsFormat, Utc};

use super::super::{Column, LevelValues, SourceInfo, WeatherSource};
use super::geometry::SourceGrid;
use super::message::{DecodeWhat, Decoded, Raw, read_bytes, read_messages};
use super::product::completeness;
use super::projected::turn_winds;
use super::{GribError, Need, Var, trim_num};
use crate::geo::Bounds;
use crate::meteo::rh_from_q;

/// A decoded field on one of the source's grids.
struct Field {
    grid: usize,
    values: Vec<f32>,
}

enum Humidity {
    Rh(Field),
    Q(Field),
}

struct Level {
    p_hpa: f64,
    gh: Field,
    t: Field,
    hum: Humidity,
    u: Field,
    v: Field,
}

struct Product {
    /// Usable levels, bottom up (pressure decreasing).
    levels: Vec<Level>,
    ps: Option<Field>,
    zs: Option<Field>,
}

/// Forecast products read from GRIB2 files.
pub struct GribSource {
    files: Vec<String>,
    centre: String,
    reference_time: Option<DateTime<Utc>>,
    times: Vec<DateTime<Utc>>,
    products: Vec<Product>,
    grids: Vec<SourceGrid>,
}

impl std::fmt::Debug for GribSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GribSource")
            .field("files", &self.files)
            .field("centre", &self.centre)
            .field("valid_times", &self.times)
            .field("grids", &self.grids)
            .finish_non_exhaustive()
    }
}

impl GribSource {
    /// Opens one or several GRIB2 files: every message with a valid time
    /// joins the product of that time. Refuses a file that is not GRIB2, is
    /// corrupt, holds needed fields on a grid it does not read (docs/grib.md), or
    /// a product lacking a required field.
    pub fn open(paths: &[PathBuf]) -> Result<GribSource, GribError> {
        GribSource::open_region(paths, None)
    }

    /// As [`GribSource::open`], keeping only the part of each grid that
    /// covers `region` (with a grid point to spare): a global 0.25 degree
    /// product then costs memory for the mission's box alone. Refuses a
    /// product whose grid does not cover the region.
    pub fn open_region(paths: &[PathBuf], region: Option<Bounds>) -> Result<GribSource, GribError> {
        if paths.is_empty() {
            return Err(GribError::Missing {
                path: "weather.files".into(),
                detail: "no GRIB2 file given".into(),
            });
        }
        let mut raws = Vec::new();
        let mut names = Vec::new();
        let mut centre = String::new();
        for p in paths {
            let name = p.display().to_string();
            let bytes = read_bytes(p)?;
            let (c, r) = read_messages(&name, &bytes, DecodeWhat::Needed(region))?;
            if centre.is_empty() {
                centre = c;
            }
            raws.extend(r.into_iter().map(|raw| (name.clone(), raw)));
            names.push(name);
        }
        let mut src = assemble_named(&names, raws, region)?;
        src.centre = centre;
        Ok(src)
    }

    /// Opens GRIB2 bytes held in memory (for tests and fuzzing).
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<GribSource, GribError> {
        let (centre, raws) = read_messages(name, bytes, DecodeWhat::Needed(None))?;
        let mut src = assemble(&[name.to_string()], raws)?;
        src.centre = centre;
        Ok(src)
    }

    /// Checks that every product's grid covers the box; the error gives the
    /// file's box and the mission's.
    pub fn covers(&self, b: Bounds) -> Result<(), GribError> {
        for g in &self.grids {
            if !g.covers(b) {
                return Err(GribError::NotCovered {
                    path: self.files.join(", "),
                    file_box: g.box_text(),
                    mission_box: b.to_string(),
                });
            }
        }
        Ok(())
    }

    /// The files the products come from.
    pub fn files(&self) -> &[String] {
        &self.files
    }

    /// Pressure levels (hPa, bottom up) of a product.
    pub fn levels_hpa(&self, product: usize) -> Vec<f64> {
        self.products
            .get(product)
            .map(|p| p.levels.iter().map(|l| l.p_hpa).collect())
            .unwrap_or_default()
    }

    /// The grids the fields lie on.
    pub fn grids(&self) -> &[SourceGrid] {
        &self.grids
    }
}

/// The source of one file's (or several files' joined) submessages.
pub(super) fn assemble(names: &[String], raws: Vec<Raw>) -> Result<GribSource, GribError> {
    let name = names.join(", ");
    assemble_named(names, raws.into_iter().map(|r| (name.clone(), r)).collect(), None)
}

/// Assembles the products from every file's submessages, cropping each
/// field to `region` when given.
fn assemble_named(names: &[String], raws: Vec<(String, Raw)>, region: Option<Bounds>) -> Result<GribSource, GribError> {
    let all = names.join(", ");
    let (pool, refs) = pool_fields(raws)?;
    // Products: valid times with pressure-level fields.
    let mut by_time: BTreeMap<DateTime<Utc>, BTreeMap<Need, Decoded>> = BTreeMap::new();
    for ((vt, need), (_, d)) in pool {
        by_time.entry(vt).or_default().insert(need, d);
    }
    by_time.retain(|_, m| m.keys().any(|n| matches!(n, Need::Level(..))));
    if by_time.is_empty() {
        return Err(GribError::Missing {
            path: all,
            detail: "no temperature, humidity, wind or geopotential height on pressure levels (expected gh, t, r or q, u and v on isobaric surfaces)".into(),
        });
    }
    let mut grids: Vec<SourceGrid> = Vec::new();
    let mut times = Vec::new();
    let mut products = Vec::new();
    for (vt, fields) in by_time {
        if let Some(b) = region {
            for d in fields.values() {
                if !d.file_grid.covers(b) {
                    return Err(GribError::NotCovered {
                        path: all,
                        file_box: d.file_grid.box_text(),
                        mission_box: b.to_string(),
                    });
                }
            }
        }
        let usable_hpa = plannable_levels(&all, vt, &fields)?;
        times.push(vt);
        products.push(product(fields, &usable_hpa, &mut grids));
    }
    Ok(GribSource {
        files: names.to_vec(),
        centre: String::new(),
        reference_time: refs.iter().next_back().copied(),
        times,
        products,
        grids,
    })
}

/// The needed fields by (valid time, quantity), each with its reference time.
type Pool = BTreeMap<(DateTime<Utc>, Need), (Option<DateTime<Utc>>, Decoded)>;

/// The needed fields of the files, and their reference times. Refuses
/// needed fields the source cannot place or decode; of duplicates the
/// latest reference time wins, else the first seen.
fn pool_fields(raws: Vec<(String, Raw)>) -> Result<(Pool, BTreeSet<DateTime<Utc>>), GribError> {
    let mut pool = Pool::new();
    let mut refs = BTreeSet::new();
    for (file, raw) in raws {
        let Some(need) = raw.info.need else { continue };
        if let Some(e) = raw.grid_error(&file) {
            return Err(e);
        }
        let Some(vt) = raw.info.valid_time else {
            return Err(raw.bad_field(
                &file,
                "no valid time (reference time or forecast step unreadable)".into(),
            ));
        };
        let what = format!("{} (message {})", raw.field_text(), raw.info.message_text());
        let decoded = match raw.values {
            Some(Ok(d)) => d,
            Some(Err(why)) => {
                return Err(GribError::corrupt(&file, format!("{what} cannot be decoded: {why}")));
            }
            None => continue,
        };
        if let Some(r) = raw.info.reference_time {
            refs.insert(r);
        }
        let key = (vt, need);
        let replace = match pool.get(&key) {
            None => true,
            Some((r, _)) => raw.info.reference_time > *r,
        };
        if replace {
            pool.insert(key, (raw.info.reference_time, decoded));
        }
    }
    Ok((pool, refs))
}

/// The levels of valid time `vt` that hold all five quantities; an error
/// naming what is missing unless planning has at least two.
fn plannable_levels(all: &str, vt: DateTime<Utc>, fields: &BTreeMap<Need, Decoded>) -> Result<Vec<f64>, GribError> {
    let needs: BTreeSet<Need> = fields.keys().copied().collect();
    let check = completeness(vt, &needs);
    if check.plannable() {
        return Ok(check.usable_hpa);
    }
    Err(GribError::Missing {
        path: all.to_string(),
        detail: format!(
            "valid {}: missing {}; planning needs gh, t, r (or q), u and v together on at least 2 pressure levels{}",
            vt.to_rfc3339_opts(SecondsFormat::Secs, true),
            check.missing_text(),
            if check.usable_hpa.is_empty() {
                String::new()
            } else {
                format!(
                    " (complete only at {} hPa)",
                    check
                        .usable_hpa
                        .iter()
                        .map(|h| trim_num(*h))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        ),
    })
}

/// Turns a level's u and v east/north where the grid resolves them along
/// its own axes (flag table 3.3 bit 5), and both lie on that grid.
pub(super) fn earth_relative(u: &mut Decoded, v: &mut Decoded) {
    if let (Some(g), true) = (u.grid.projected(), u.grid == v.grid) {
        turn_winds(g, &mut u.values, &mut v.values);
    }
}

/// One product from its fields: the usable levels (humidity as RH where
/// given, else as q) and the surface fields. Each field refers to its grid
/// in `grids`, added there when new; the values were cropped to the region
/// as they were decoded.
fn product(mut fields: BTreeMap<Need, Decoded>, usable_hpa: &[f64], grids: &mut Vec<SourceGrid>) -> Product {
    let mut field = |d: Decoded| -> Field {
        let (g, values) = (d.grid, d.values);
        let k = match grids.iter().position(|x| *x == g) {
            Some(k) => k,
            None => {
                grids.push(g);
                grids.len() - 1
            }
        };
        Field { grid: k, values }
    };
    let mut levels = Vec::new();
    for &p_hpa in usable_hpa {
        let pa = (p_hpa * 100.0).round() as i64;
        let mut take = |v: Var| fields.remove(&Need::Level(v, pa));
        let (Some(gh), Some(t), Some(mut u), Some(mut v)) = (take(Var::Gh), take(Var::T), take(Var::U), take(Var::V))
        else {
            continue;
        };
        earth_relative(&mut u, &mut v);
        let (rh, q) = (take(Var::Rh), take(Var::Q));
        let hum = match (rh, q) {
            (Some(rh), _) => Humidity::Rh(field(rh)),
            (None, Some(q)) => Humidity::Q(field(q)),
            (None, None) => continue,
        };
        levels.push(Level {
            p_hpa,
            gh: field(gh),
            t: field(t),
            hum,
            u: field(u),
            v: field(v),
        });
    }
    let ps = fields.remove(&Need::SurfacePressure).map(&mut field);
    let zs = fields.remove(&Need::SurfaceHeight).map(&mut field);
    Product { levels, ps, zs }
}

impl WeatherSource for GribSource {
    fn info(&self) -> SourceInfo {
        SourceInfo {
            kind: "grib2".into(),
            // File names, not paths: the status line and reports name the
            // product, and a long checkout path would push the source out.
            description: format!("{} from {}", self.centre, file_names(&self.files)),
            reference_time: self.reference_time,
        }
    }

    fn valid_times(&self) -> &[DateTime<Utc>] {
        &self.times
    }

    fn column(&self, product: usize, lat: f64, lon: f64) -> Column {
        let Some(p) = self.products.get(product.min(self.products.len().saturating_sub(1))) else {
            return Column::default();
        };
        let weights: Vec<Option<[(usize, f64); 4]>> = self.grids.iter().map(|g| g.weights(lat, lon)).collect();
        let sample = |f: &Field| -> f64 {
            match weights.get(f.grid).copied().flatten() {
                None => f64::NAN,
                Some(w) => {
                    let mut s = 0.0;
                    for (i, wt) in w {
                        let v = f.values.get(i).copied().map(f64::from).unwrap_or(f64::NAN);
                        // A missing point with no weight does not count.
                        if wt != 0.0 {
                            s += wt * v;
                        }
                    }
                    s
                }
            }
        };
        let ps_hpa = p.ps.as_ref().map(|f| sample(f) / 100.0).filter(|x| x.is_finite());
        let zs = p.zs.as_ref().map(sample).filter(|x| x.is_finite());
        let mut all = Vec::with_capacity(p.levels.len());
        for l in &p.levels {
            let gh = sample(&l.gh);
            let t_k = sample(&l.t);
            let rh = match &l.hum {
                Humidity::Rh(f) => sample(f),
                Humidity::Q(f) => rh_from_q(sample(f), t_k, l.p_hpa),
            };
            let lv = LevelValues {
                p_hpa: l.p_hpa,
                gh_m: gh,
                t_k,
                rh_pct: rh,
                u_ms: sample(&l.u),
                v_ms: sample(&l.v),
            };
            all.push(lv);
        }
        let surface_m = zs.or_else(|| ps_hpa.and_then(|ps| height_of_pressure(&all, ps)));
        let levels = all
            .into_iter()
            .filter(|lv| {
                [lv.gh_m, lv.t_k, lv.rh_pct, lv.u_ms, lv.v_ms]
                    .iter()
                    .all(|x| x.is_finite())
                    && ps_hpa.is_none_or(|ps| lv.p_hpa <= ps)
                    && zs.is_none_or(|z| lv.gh_m >= z)
            })
            .collect();
        Column { levels, surface_m }
    }
}

/// Height (gpm) of the pressure `p_hpa`, interpolated in log-pressure
/// between the levels around it (their values below the ground being the
/// model's extrapolation); `None` outside the levels.
fn height_of_pressure(levels: &[LevelValues], p_hpa: f64) -> Option<f64> {
    levels.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        if a.p_hpa >= p_hpa && p_hpa >= b.p_hpa && a.gh_m.is_finite() && b.gh_m.is_finite() && a.p_hpa > b.p_hpa {
            let x = (a.p_hpa / p_hpa).ln() / (a.p_hpa / b.p_hpa).ln();
            Some(a.gh_m + (b.gh_m - a.gh_m) * x)
        } else {
            None
        }
    })
}

/// The files' names without their folders, comma-separated.
fn file_names(files: &[String]) -> String {
    let names: Vec<&str> = files
        .iter()
        .map(|f| {
            std::path::Path::new(f)
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or(f.as_str())
        })
        .collect();
    names.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_description_names_files_not_their_folders() {
        let long = format!("/{}/missions/../../shared/data/gfs.t12z.grib2", "x".repeat(150));
        assert_eq!(file_names(&[long, "b/c.grib2".into()]), "gfs.t12z.grib2, c.grib2");
    }

    #[test]
    fn rh_from_specific_humidity() {
        // Saturation at 20 C and 1000 hPa.
        let es = 6.112 * (17.67 * 20.0f64 / (20.0 + 243.5)).exp();
        let qs = 0.622 * es / (1000.0 - 0.378 * es);
        assert!((rh_from_q(qs, 293.15, 1000.0) - 100.0).abs() < 1e-9);
        assert!((rh_from_q(qs / 2.0, 293.15, 1000.0) - 50.0).abs() < 0.5);
        assert_eq!(rh_from_q(0.0, 250.0, 500.0), 0.0);
        assert_eq!(rh_from_q(0.5, 250.0, 500.0), 100.0);
    }
}
