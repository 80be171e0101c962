//! What `wxplan inspect` prints: every field of a file with whether it
//! decodes, each valid time's completeness for planning and why a file
//! cannot be planned on ([`Inventory`]), the decoded fields themselves
//! ([`read_fields`]), and the values on every level at the grid point
//! nearest a location ([`point_values`]).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use chrono::{DateTime, SecondsFormat, Utc};

use super::geometry::SourceGrid;
use super::message::{DecodeWhat, FieldInfo, read_bytes, read_messages};
pub use super::product::ProductCheck;
use super::product::completeness;
use super::projected::turn;
use super::source::assemble;
use super::{GribError, Need, Var};

/// What a file holds: its edition, centre and messages.
#[derive(Debug, Clone, PartialEq)]
pub struct Inventory {
    pub path: String,
    pub edition: u8,
    pub centre: String,
    pub fields: Vec<FieldInfo>,
    /// For each valid time with pressure-level fields, what is usable and
    /// what is missing for planning.
    pub products: Vec<ProductCheck>,
    /// Why the file cannot be planned on as it is, one line, if it cannot.
    pub refusal: Option<String>,
}

/// Reads a file's inventory, decoding every message to report which decode.
pub fn inventory(path: &Path) -> Result<Inventory, GribError> {
    let name = path.display().to_string();
    let bytes = read_bytes(path)?;
    inventory_bytes(&name, &bytes)
}

/// [`inventory`] of bytes in memory; `name` names them in errors.
pub fn inventory_bytes(name: &str, bytes: &[u8]) -> Result<Inventory, GribError> {
    let (centre, raws) = read_messages(name, bytes, DecodeWhat::All)?;
    let fields: Vec<FieldInfo> = raws.iter().map(|r| r.info.clone()).collect();
    let products = check_products(raws.iter().map(|r| &r.info));
    let refusal = match assemble(&[name.to_string()], raws) {
        Ok(_) => None,
        Err(e) => Some(e.to_string()),
    };
    Ok(Inventory {
        path: name.to_string(),
        edition: 2,
        centre,
        fields,
        products,
        refusal,
    })
}

/// The completeness of each valid time with pressure-level fields.
fn check_products<'a>(infos: impl Iterator<Item = &'a FieldInfo>) -> Vec<ProductCheck> {
    let mut by_time: BTreeMap<DateTime<Utc>, BTreeSet<Need>> = BTreeMap::new();
    for info in infos {
        if let (Some(need), Some(vt)) = (info.need, info.valid_time) {
            by_time.entry(vt).or_default().insert(need);
        }
    }
    by_time
        .into_iter()
        .filter(|(_, needs)| needs.iter().any(|n| matches!(n, Need::Level(..))))
        .map(|(vt, needs)| completeness(vt, &needs))
        .collect()
}

/// A field the planner reads, decoded, south to north and west to east.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedField {
    pub info: FieldInfo,
    pub grid: SourceGrid,
    pub values: Vec<f32>,
}

/// Decodes the fields of a file the planner would read (those on a lat/lon
/// grid), whether or not they make a complete product.
pub fn read_fields(path: &Path) -> Result<Vec<DecodedField>, GribError> {
    let name = path.display().to_string();
    let bytes = read_bytes(path)?;
    let (_, raws) = read_messages(&name, &bytes, DecodeWhat::Needed(None))?;
    let mut out = Vec::new();
    for raw in raws {
        if let Some(Ok(d)) = raw.values {
            out.push(DecodedField {
                info: raw.info,
                grid: d.grid,
                values: d.values,
            });
        }
    }
    Ok(out)
}

/// The values of one pressure level at one grid point (None where absent).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PointLevel {
    pub level_hpa: f64,
    pub gh_m: Option<f64>,
    pub t_k: Option<f64>,
    pub rh_pct: Option<f64>,
    pub u_ms: Option<f64>,
    pub v_ms: Option<f64>,
}

/// gh, t, r, u, v at the grid point nearest a location, on every level.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PointValues {
    /// The grid point's coordinates.
    pub lat: f64,
    pub lon: f64,
    pub valid_time: Option<String>,
    /// Bottom up (pressure decreasing).
    pub levels: Vec<PointLevel>,
    /// How u and v were turned to east/north: the angle (degrees, the grid's
    /// y axis east of north at the point) when the file gives them relative
    /// to its grid; `None` when the file gives them east/north already.
    pub wind_turn_deg: Option<f64>,
    /// The grid of the point, as `inspect` describes it.
    pub grid: String,
}

/// The values of gh, t, r, u and v on every pressure level at the grid point
/// nearest (lat, lon), for the file's first valid time; no interpolation.
/// RH comes from r, or from q where the file has no r at that level.
pub fn point_values(path: &Path, lat: f64, lon: f64) -> Result<PointValues, GribError> {
    let name = path.display().to_string();
    let bytes = read_bytes(path)?;
    point_values_bytes(&name, &bytes, lat, lon)
}

/// [`point_values`] of bytes in memory.
pub fn point_values_bytes(name: &str, bytes: &[u8], lat: f64, lon: f64) -> Result<PointValues, GribError> {
    let (_, raws) = read_messages(name, bytes, DecodeWhat::Needed(None))?;
    let first_time = raws
        .iter()
        .filter(|r| matches!(r.info.need, Some(Need::Level(..))))
        .filter_map(|r| r.info.valid_time)
        .min();
    let mut at: BTreeMap<(i64, Var), f64> = BTreeMap::new();
    // The turn of u and v to east/north at the point, by level and
    // component (None: earth-relative already).
    let mut turns: BTreeMap<(i64, Var), Option<f64>> = BTreeMap::new();
    let mut point: Option<(f64, f64)> = None;
    let mut grid_text = String::new();
    let mut any_level = false;
    for raw in &raws {
        let Some(Need::Level(var, pa)) = raw.info.need else {
            continue;
        };
        if raw.info.valid_time != first_time {
            continue;
        }
        any_level = true;
        if let Some(e) = raw.unsupported_grid(name) {
            return Err(e);
        }
        let Some(Ok(d)) = &raw.values else {
            continue;
        };
        let Some((idx, la, lo)) = d.grid.nearest(lat, lon) else {
            return Err(GribError::PointOutside {
                path: name.to_string(),
                file_box: d.grid.box_text(),
                lat,
                lon,
            });
        };
        point.get_or_insert((la, lo));
        if grid_text.is_empty() {
            grid_text = d.grid.describe();
        }
        if let Some(v) = d.values.get(idx).copied().map(f64::from).filter(|v| v.is_finite()) {
            at.insert((pa, var), v);
            turns.insert((pa, var), d.grid.projected().and_then(|g| g.wind_angle(idx)));
        }
    }
    if !any_level {
        return Err(GribError::Missing {
            path: name.to_string(),
            detail: "no gh, t, r, q, u or v on pressure levels".into(),
        });
    }
    let (la, lo) = point.unwrap_or((lat, lon));
    let pas: BTreeSet<i64> = at.keys().map(|k| k.0).collect();
    // Grid-relative winds turned east/north, level by level; a level with
    // one component alone, or the two turned differently, keeps neither.
    let mut wind_turn = None;
    for &pa in &pas {
        let (tu, tv) = (turns.get(&(pa, Var::U)), turns.get(&(pa, Var::V)));
        match (tu, tv, at.get(&(pa, Var::U)), at.get(&(pa, Var::V))) {
            (Some(None), Some(None), ..) | (None, None, ..) => {}
            (Some(Some(a)), Some(Some(b)), Some(&u), Some(&v)) if a == b => {
                let (ue, ve) = turn(*a, u, v);
                at.insert((pa, Var::U), ue);
                at.insert((pa, Var::V), ve);
                wind_turn = Some(a.to_degrees());
            }
            _ => {
                at.remove(&(pa, Var::U));
                at.remove(&(pa, Var::V));
            }
        }
    }
    let levels = pas
        .iter()
        .rev()
        .map(|&pa| {
            let get = |v: Var| at.get(&(pa, v)).copied();
            let p_hpa = pa as f64 / 100.0;
            let rh = get(Var::Rh).or_else(|| match (get(Var::Q), get(Var::T)) {
                (Some(q), Some(t)) => Some(crate::meteo::rh_from_q(q, t, p_hpa)),
                _ => None,
            });
            PointLevel {
                level_hpa: p_hpa,
                gh_m: get(Var::Gh),
                t_k: get(Var::T),
                rh_pct: rh,
                u_ms: get(Var::U),
                v_ms: get(Var::V),
            }
        })
        .collect();
    Ok(PointValues {
        lat: la,
        lon: lo,
        valid_time: first_time.map(|t| t.to_rfc3339_opts(SecondsFormat::Secs, true)),
        levels,
        wind_turn_deg: wind_turn,
        grid: grid_text,
    })
}
