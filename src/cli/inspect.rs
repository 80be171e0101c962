//! `wxplan inspect FILE [--at LAT,LON] [--json]`: what a GRIB2 file holds,
//! what the planner can use, and the values at a grid point.

use std::path::PathBuf;

use chrono::SecondsFormat;
use clap::Args;
use serde_json::{Value, json};

use crate::weather::grib::{self, FieldInfo, Inventory, PointValues};

#[derive(Debug, Clone, Args)]
pub struct InspectArgs {
    /// The GRIB2 file.
    pub file: PathBuf,
    /// Print gh, t, r, u, v on every pressure level at the grid point
    /// nearest LAT,LON (degrees north, degrees east), e.g. `--at 30,110`.
    #[arg(long, value_name = "LAT,LON", value_parser = parse_at, allow_hyphen_values = true)]
    pub at: Option<(f64, f64)>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Parses `LAT,LON`.
pub fn parse_at(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("expected LAT,LON in degrees such as 30,110 or -33.5,151.25, got `{s}`");
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let lat: f64 = a.trim().parse().map_err(|_| bad())?;
    let lon: f64 = b.trim().parse().map_err(|_| bad())?;
    if !(lat.is_finite() && (-90.0..=90.0).contains(&lat)) {
        return Err(format!("expected a latitude in -90..90, got {lat}"));
    }
    if !(lon.is_finite() && (-180.0..=360.0).contains(&lon)) {
        return Err(format!("expected a longitude in -180..360, got {lon}"));
    }
    Ok((lat, lon))
}

pub fn run(args: &InspectArgs) -> anyhow::Result<()> {
    use std::io::Write;
    let out = render(args)?;
    let mut stdout = std::io::stdout().lock();
    match writeln!(stdout, "{out}").and_then(|()| stdout.flush()) {
        // A closed pipe (`| head`) is not an error of the file.
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(anyhow::anyhow!("cannot write the output: {e}")),
        _ => Ok(()),
    }
}

/// What `run` prints.
pub fn render(args: &InspectArgs) -> anyhow::Result<String> {
    match args.at {
        Some((lat, lon)) => {
            let pv = grib::point_values(&args.file, lat, lon)?;
            Ok(if args.json {
                serde_json::to_string_pretty(&point_json(&pv))?
            } else {
                point_text(&args.file.display().to_string(), lat, lon, &pv)
            })
        }
        None => {
            let inv = grib::inventory(&args.file)?;
            Ok(if args.json {
                serde_json::to_string_pretty(&inventory_json(&inv))?
            } else {
                inventory_text(&inv)
            })
        }
    }
}

fn time_text(t: Option<chrono::DateTime<chrono::Utc>>) -> String {
    t.map(|t| t.to_rfc3339_opts(SecondsFormat::Secs, true))
        .unwrap_or_else(|| "unknown".into())
}

fn status_text(f: &FieldInfo) -> String {
    match &f.decoded {
        None => "not decoded".into(),
        Some(Ok(())) => "decoded".into(),
        Some(Err(e)) => format!("not decoded: {e}"),
    }
}

fn hpa_list(levels: &[f64]) -> String {
    levels.iter().map(|h| format!("{h}")).collect::<Vec<_>>().join(", ")
}

pub fn inventory_text(inv: &Inventory) -> String {
    let mut s = String::new();
    let refs: std::collections::BTreeSet<String> = inv.fields.iter().map(|f| time_text(f.reference_time)).collect();
    s.push_str(&format!(
        "{}: GRIB edition {}, {}, {} fields, reference time {}\n",
        inv.path,
        inv.edition,
        inv.centre,
        inv.fields.len(),
        refs.into_iter().collect::<Vec<_>>().join(", ")
    ));
    s.push_str(&format!(
        "{:<7} {:<6} {:<36} {:<22} {:<21} {:<7} {:<50} {}\n",
        "message", "name", "parameter", "level", "valid time", "packing", "grid", "status"
    ));
    for f in &inv.fields {
        let mut param = f.parameter.clone();
        if param.chars().count() > 36 {
            param = param.chars().take(35).collect::<String>() + "~";
        }
        s.push_str(&format!(
            "{:<7} {:<6} {:<36} {:<22} {:<21} {:<7} {:<50} {}{}\n",
            f.message_text(),
            f.short_name,
            param,
            f.level,
            time_text(f.valid_time),
            f.packing,
            f.grid,
            status_text(f),
            if f.need.is_some() { " (used for planning)" } else { "" }
        ));
    }
    if inv.products.is_empty() {
        s.push_str("planning: no gh, t, r (or q), u or v on pressure levels\n");
    }
    for p in &inv.products {
        s.push_str(&format!(
            "planning, valid {}: {} complete levels{}; surface pressure {}, surface height {}\n",
            time_text(Some(p.valid_time)),
            p.usable_hpa.len(),
            if p.usable_hpa.is_empty() {
                String::new()
            } else {
                format!(" ({} hPa)", hpa_list(&p.usable_hpa))
            },
            if p.surface_pressure { "present" } else { "absent" },
            if p.surface_height { "present" } else { "absent" },
        ));
        if !p.missing.is_empty() {
            s.push_str(&format!(
                "  missing: {}{}\n",
                p.missing_text(),
                if p.plannable() {
                    " (those levels are not used)"
                } else {
                    ""
                }
            ));
        }
    }
    match &inv.refusal {
        None => s.push_str("planning: usable\n"),
        Some(r) => s.push_str(&format!("planning: refused: {r}\n")),
    }
    s.trim_end().to_string()
}

pub fn inventory_json(inv: &Inventory) -> Value {
    let fields: Vec<Value> = inv
        .fields
        .iter()
        .map(|f| {
            json!({
                "message": f.message_text(),
                "discipline": f.discipline,
                "category": f.category,
                "number": f.number,
                "short_name": f.short_name,
                "parameter": f.parameter,
                "level": f.level,
                "level_hpa": f.level_hpa,
                "reference_time": f.reference_time.map(|t| t.to_rfc3339_opts(SecondsFormat::Secs, true)),
                "valid_time": f.valid_time.map(|t| t.to_rfc3339_opts(SecondsFormat::Secs, true)),
                "grid": f.grid,
                "packing": f.packing,
                "used_for_planning": f.need.is_some(),
                "decoded": matches!(f.decoded, Some(Ok(()))),
                "error": match &f.decoded { Some(Err(e)) => Some(e.clone()), _ => None },
            })
        })
        .collect();
    let products: Vec<Value> = inv
        .products
        .iter()
        .map(|p| {
            json!({
                "valid_time": p.valid_time.to_rfc3339_opts(SecondsFormat::Secs, true),
                "usable_levels_hpa": p.usable_hpa,
                "missing": p.missing.iter().map(|(n, l)| json!({"field": n, "levels_hpa": l})).collect::<Vec<_>>(),
                "surface_pressure": p.surface_pressure,
                "surface_height": p.surface_height,
                "plannable": p.plannable(),
            })
        })
        .collect();
    json!({
        "file": inv.path,
        "edition": inv.edition,
        "centre": inv.centre,
        "fields": fields,
        "products": products,
        "plannable": inv.refusal.is_none(),
        "refusal": inv.refusal,
    })
}

pub fn point_json(pv: &PointValues) -> Value {
    // Values as decoded (f32) widened to f64 print with spurious digits;
    // round to the f32's shortest representation.
    let r = |x: Option<f64>| x.map(|v| (v as f32).to_string().parse::<f64>().unwrap_or(v));
    json!({
        "lat": pv.lat,
        "lon": pv.lon,
        "valid_time": pv.valid_time,
        "grid": pv.grid,
        "winds": wind_text(pv),
        "wind_turn_deg": pv.wind_turn_deg,
        "levels": pv.levels.iter().map(|l| json!({
            "level_hpa": l.level_hpa,
            "gh_m": r(l.gh_m),
            "t_k": r(l.t_k),
            "rh_pct": r(l.rh_pct),
            "u_ms": r(l.u_ms),
            "v_ms": r(l.v_ms),
        })).collect::<Vec<_>>(),
    })
}

/// Which way u and v were turned, in words.
pub fn wind_text(pv: &PointValues) -> String {
    match pv.wind_turn_deg {
        None => "u and v east/north as in the file".into(),
        Some(a) => format!(
            "u and v turned from the grid's x/y to east/north: the grid's y axis points {:.3} deg {} of north here",
            a.abs(),
            if a < 0.0 { "west" } else { "east" }
        ),
    }
}

pub fn point_text(file: &str, lat: f64, lon: f64, pv: &PointValues) -> String {
    let mut s = format!(
        "{file}: grid point {:.4}N {:.4}E (nearest to {lat}N {lon}E), valid {}\n",
        pv.lat,
        pv.lon,
        pv.valid_time.as_deref().unwrap_or("unknown")
    );
    s.push_str(&format!("grid: {}\nwinds: {}\n", pv.grid, wind_text(pv)));
    s.push_str(&format!(
        "{:>9} {:>10} {:>8} {:>7} {:>8} {:>8}\n",
        "level hPa", "gh (gpm)", "t (K)", "r (%)", "u (m/s)", "v (m/s)"
    ));
    let f = |x: Option<f64>, d: usize| x.map(|v| format!("{v:.d$}")).unwrap_or_else(|| "-".into());
    for l in &pv.levels {
        s.push_str(&format!(
            "{:>9} {:>10} {:>8} {:>7} {:>8} {:>8}\n",
            l.level_hpa,
            f(l.gh_m, 2),
            f(l.t_k, 2),
            f(l.rh_pct, 1),
            f(l.u_ms, 2),
            f(l.v_ms, 2)
        ));
    }
    s.trim_end().to_string()
}
