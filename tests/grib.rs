//! GRIB2 ingest on the real files of `../shared/data/` (beside the checkout,
//! as in CI). Every test skips, saying so, when the folder is absent.

mod cli;

use cli::{scratch, wxplan};

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use wxplan::cli::inspect::{self, InspectArgs};
use wxplan::geo::Bounds;
use wxplan::grid::PlanningGrid;
use wxplan::meteo::Infeasible;
use wxplan::mission::Mission;
use wxplan::weather::WeatherSource;
use wxplan::weather::grib::{self, GribError, GribSource};
use wxplan::world;

const GFS: &str = "gfs.t12z.pgrbf120.2p5deg.grib2";
const ECMWF: &str = "ecmwf-ifs-20240101-0h-extract.grib2";
const MISSION: &str = "missions/gfs-2011-01-15-china.toml";

/// The shared data folder: `../shared/data` beside the checkout, else
/// `/work/shared/data`.
fn data_dir() -> Option<PathBuf> {
    let beside = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    [beside, PathBuf::from("/work/shared/data")]
        .into_iter()
        .find(|d| d.join(GFS).is_file())
}

macro_rules! data_or_skip {
    () => {
        match data_dir() {
            Some(d) => d,
            None => {
                eprintln!(
                    "SKIPPED: the GRIB test files are not in ../shared/data beside {} (nor /work/shared/data)",
                    env!("CARGO_MANIFEST_DIR")
                );
                return;
            }
        }
    };
}

/// The GFS mission, pointed at the data folder found (the mission's own
/// relative path works when the checkout lies beside `shared/`).
fn gfs_mission(data: &Path) -> Mission {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(MISSION);
    let mut m = Mission::load(&path).expect("the shipped GFS mission parses");
    let f = m.resolve(&m.weather.files[0]);
    if !f.is_file() {
        m.weather.files = vec![data.join(GFS)];
    }
    m
}

#[test]
fn inspect_at_reproduces_the_eccodes_reference_values() {
    let data = data_or_skip!();
    // README.md of the data: ecCodes at grid points. Each value is compared
    // to the printed precision (half a unit of its last digit).
    type Row = (
        f64,
        f64,
        f64,
        &'static str,
        &'static str,
        &'static str,
        &'static str,
        &'static str,
    );
    let table: [Row; 8] = [
        (30.0, 110.0, 850.0, "1532.90", "268.9", "41", "-1.8", "2.16"),
        (30.0, 110.0, 700.0, "3044.17", "264.5", "83", "3.95", "-0.11"),
        (30.0, 110.0, 500.0, "5616.78", "258.2", "47", "14.72", "0.42"),
        (30.0, 110.0, 300.0, "9331.59", "242.4", "6", "66.4", "5.8"),
        (35.0, 115.0, 500.0, "5480.65", "245.8", "6", "24.05", "-10.18"),
        (40.0, 117.5, 500.0, "5319.06", "237.3", "92", "25.06", "-16.58"),
        (25.0, 102.5, 700.0, "3070.57", "275.7", "79", "12.78", "9.61"),
        (25.0, 102.5, 500.0, "5732.34", "264.1", "15", "36.04", "-2.87"),
    ];
    for (lat, lon, level, gh, t, r, u, v) in table {
        let args = InspectArgs {
            file: data.join(GFS),
            at: Some((lat, lon)),
            json: true,
        };
        let out = inspect::render(&args).expect("inspect --at");
        let j: serde_json::Value = serde_json::from_str(&out).expect("JSON");
        assert_eq!(j["lat"].as_f64(), Some(lat), "{out}");
        assert_eq!(j["lon"].as_f64(), Some(lon), "{out}");
        let levels = j["levels"].as_array().expect("levels");
        assert_eq!(levels.len(), 26, "26 pressure levels 10..1000 hPa");
        let lv = levels
            .iter()
            .find(|l| l["level_hpa"].as_f64() == Some(level))
            .unwrap_or_else(|| panic!("level {level} in {out}"));
        for (key, want) in [("gh_m", gh), ("t_k", t), ("rh_pct", r), ("u_ms", u), ("v_ms", v)] {
            let decimals = want.split('.').nth(1).map_or(0, str::len);
            let tol = 0.5 * 10f64.powi(-(decimals as i32)) + 1e-9;
            let want: f64 = want.parse().expect("reference");
            let got = lv[key]
                .as_f64()
                .unwrap_or_else(|| panic!("{key} at {lat},{lon} {level}"));
            assert!(
                (got - want).abs() <= tol,
                "{key} at {lat}N {lon}E {level} hPa: got {got}, ecCodes {want}"
            );
        }
    }
    // r is absent at 20 hPa: null there, present at 10 hPa.
    let out = inspect::render(&InspectArgs {
        file: data.join(GFS),
        at: Some((30.0, 110.0)),
        json: true,
    })
    .expect("inspect");
    let j: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    let l20 = j["levels"]
        .as_array()
        .and_then(|l| l.iter().find(|l| l["level_hpa"].as_f64() == Some(20.0)))
        .expect("20 hPa");
    assert!(l20["rh_pct"].is_null() && l20["t_k"].is_number(), "{l20}");
}

#[test]
fn inspect_lists_fields_and_what_planning_misses() {
    let data = data_or_skip!();
    let inv = grib::inventory(&data.join(GFS)).expect("inventory");
    assert_eq!(inv.edition, 2);
    assert!(inv.centre.contains("NCEP"), "{}", inv.centre);
    assert!(inv.fields.len() > 300, "{}", inv.fields.len());
    // The v fields at fixed heights reuse a bitmap (254) and do not decode;
    // the planner does not need them, so the file stays usable.
    let undecoded: Vec<_> = inv
        .fields
        .iter()
        .filter(|f| matches!(f.decoded, Some(Err(_))))
        .collect();
    assert!(!undecoded.is_empty());
    assert!(
        undecoded.iter().all(|f| f.need.is_none() && f.short_name == "v"),
        "{undecoded:?}"
    );
    assert_eq!(inv.refusal, None);
    assert_eq!(inv.products.len(), 1);
    let p = &inv.products[0];
    assert_eq!(p.usable_hpa.len(), 25);
    assert_eq!(p.missing, vec![("r".to_string(), vec![20.0])]);
    assert!(p.surface_pressure && p.surface_height);
    let text = inspect::inventory_text(&inv);
    assert!(text.contains("GRIB edition 2"), "{text}");
    assert!(text.contains("r (relative humidity) at 20 hPa"), "{text}");
    let json = inspect::inventory_json(&inv);
    assert_eq!(json["edition"], 2);
    assert_eq!(json["plannable"], true);
    assert_eq!(json["fields"][0]["valid_time"], "2011-01-15T12:00:00Z");
}

#[test]
fn jpeg_and_png_gfs_files_decode_to_identical_values() {
    let data = data_or_skip!();
    let jpeg = grib::read_fields(&data.join("gfs.jpeg.grib2")).expect("jpeg");
    let png = grib::read_fields(&data.join("gfs.png.grib2")).expect("png");
    assert_eq!((jpeg.len(), png.len()), (1, 1));
    let (a, b) = (&jpeg[0], &png[0]);
    assert_eq!(a.info.packing, "5.40");
    assert_eq!(b.info.packing, "5.41");
    assert_eq!(a.grid, b.grid);
    assert_eq!((a.grid.ni(), a.grid.nj()), (1440, 721));
    assert_eq!(a.values.len(), 1440 * 721);
    let same = a.values.iter().zip(&b.values).all(|(x, y)| x.to_bits() == y.to_bits());
    assert!(same, "jpeg and png values differ");
    // And they are a plausible 500 hPa height field.
    let (lo, hi) = a
        .values
        .iter()
        .fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    assert!(lo > 4500.0 && hi < 6200.0, "{lo}..{hi}");
    // The complex-packed file (another date) decodes as well.
    let c = grib::read_fields(&data.join("gfs.complex.grib2")).expect("complex");
    assert_eq!(c[0].info.packing, "5.3");
    assert!(c[0].values.iter().all(|v| (4500.0..6200.0).contains(v)));
}

#[test]
fn ccsds_ecmwf_file_decodes_and_is_refused_for_planning() {
    let data = data_or_skip!();
    let path = data.join(ECMWF);
    let inv = grib::inventory(&path).expect("inventory");
    assert_eq!(inv.fields.len(), 10);
    assert!(inv.fields.iter().all(|f| f.decoded == Some(Ok(()))), "{:?}", inv.fields);
    assert!(inv.fields.iter().all(|f| f.packing == "5.42"));
    let err = GribSource::open(std::slice::from_ref(&path))
        .expect_err("refused")
        .to_string();
    assert!(err.starts_with(&path.display().to_string()), "{err}");
    assert!(!err.contains('\n'), "{err}");
    for needle in [
        "t (temperature) at every level",
        "u (u wind) at every level",
        "v (v wind) at every level",
        "gh (geopotential height) at 850, 500 hPa",
        "r (relative humidity) at 700, 300, 250, 200 hPa",
    ] {
        assert!(err.contains(needle), "`{needle}` not in: {err}");
    }
    // Longitudes from -180: the grid point at 180E is the first column, and
    // 0E / 360E are the same point.
    let f = grib::read_fields(&path).expect("fields");
    let g = f[0].grid.lat_lon().expect("a regular lat/lon grid");
    assert_eq!(g.lon_w, -180.0);
    assert!(g.global);
    let a = grib::point_values(&path, 45.0, 0.0).expect("0E");
    let b = grib::point_values(&path, 45.0, 360.0).expect("360E");
    assert_eq!(a, b);
    let c = grib::point_values(&path, 45.0, -180.0).expect("180W");
    let d = grib::point_values(&path, 45.0, 180.0).expect("180E");
    assert_eq!(c, d);
    assert_eq!(c.lon, -180.0);
    // Interpolating across the date line (179.6E .. 180) stays between the
    // two columns' values.
    let w = g.weights(45.0, 179.8).expect("inside a global grid");
    let cols: Vec<usize> = w.iter().map(|(i, _)| i % g.ni).collect();
    assert!(cols.contains(&0) && cols.contains(&(g.ni - 1)), "{cols:?}");
}

#[test]
fn grib1_is_refused_with_how_to_convert() {
    let data = data_or_skip!();
    let path = data.join("ecmwf-pl-regular-ll.grib1");
    let err = GribSource::open(std::slice::from_ref(&path)).expect_err("refused");
    assert!(matches!(err, GribError::Edition1 { .. }), "{err}");
    let msg = err.to_string();
    assert!(msg.starts_with(&path.display().to_string()), "{msg}");
    assert!(
        msg.contains("GRIB edition 1") && msg.contains("grib_set -s edition=2"),
        "{msg}"
    );
    assert!(msg.contains("cdo -f grb2 copy"), "{msg}");
    assert!(!msg.contains('\n'));
    let e2 = inspect::render(&InspectArgs {
        file: path,
        at: None,
        json: false,
    })
    .expect_err("inspect refuses too");
    assert!(e2.to_string().contains("GRIB edition 1"));
}

#[test]
fn lambert_nam_is_read_and_other_templates_are_refused() {
    let data = data_or_skip!();
    let path = data.join("nam.t00z.awp21100.tm00.grib2");
    // NAM's Lambert conformal grid is read (tests/grib_projected.rs checks
    // its values against ecCodes).
    let src = GribSource::open(std::slice::from_ref(&path)).expect("NAM is read");
    assert_eq!(src.levels_hpa(0).len(), 19);
    // The same file claiming Albers equal area (template 3.31) is refused
    // in one line naming the template.
    let mut bytes = std::fs::read(&path).expect("NAM bytes");
    let mut at = 0;
    while at + 16 <= bytes.len() && &bytes[at..at + 4] == b"GRIB" {
        let len = u64::from_be_bytes(bytes[at + 8..at + 16].try_into().expect("8 bytes")) as usize;
        let mut s = at + 16;
        while s + 5 <= at + len && &bytes[s..s + 4] != b"7777" {
            let l = u32::from_be_bytes(bytes[s..s + 4].try_into().expect("4 bytes")) as usize;
            if bytes[s + 4] == 3 {
                bytes[s + 12..s + 14].copy_from_slice(&31u16.to_be_bytes());
            }
            s += l;
        }
        at += len;
    }
    let err = GribSource::from_bytes("albers.grib2", &bytes).expect_err("refused");
    assert!(matches!(err, GribError::UnsupportedGrid { template: 31, .. }), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("Albers equal area") && msg.contains("3.31"), "{msg}");
    assert!(msg.contains("Lambert conformal (3.30)") && !msg.contains('\n'), "{msg}");
    // inspect still lists its fields and says why planning is refused.
    let inv = grib::inventory_bytes("albers.grib2", &bytes).expect("inventory");
    assert!(inv.fields.len() > 100);
    assert!(inv.refusal.as_deref().is_some_and(|r| r.contains("Albers")));
}

#[test]
fn regional_grid_not_covering_the_mission_gives_both_boxes() {
    let data = data_or_skip!();
    let mut m = gfs_mission(&data);
    m.weather.files = vec![data.join("jma-meps-20190605-pall.grib2")];
    let Err(err) = world::open_weather(&m) else {
        panic!("the JMA grid does not cover the mission, yet it opened");
    };
    let err = err.to_string();
    assert!(err.contains("22.40..47.60N, 120.00..150.00E"), "{err}");
    assert!(err.contains("22.00..42.00N, 99.50..124.75E"), "{err}");
    assert!(!err.contains('\n'));
    // The GFS grid is global; a cropped source no longer covers elsewhere.
    let src = GribSource::open_region(&[data.join(GFS)], Some(Bounds::new(20.0, 40.0, 100.0, 120.0))).expect("open");
    assert!(src.covers(Bounds::new(20.0, 40.0, 100.0, 120.0)).is_ok());
    let e = src
        .covers(Bounds::new(-10.0, 10.0, -20.0, 0.0))
        .expect_err("not covered")
        .to_string();
    assert!(e.contains("-10.00..10.00N, -20.00..0.00E"), "{e}");
}

#[test]
fn a_mission_needing_absent_levels_is_refused() {
    let data = data_or_skip!();
    // gh alone at 500 hPa, valid on another day: that product lacks t, r, u, v.
    let err = GribSource::open(&[data.join(GFS), data.join("gfs.png.grib2")])
        .expect_err("refused")
        .to_string();
    assert!(err.contains("valid 2022-02-11T00:00:00Z"), "{err}");
    assert!(err.contains("t (temperature) at every level (500 hPa)"), "{err}");
}

#[test]
fn not_grib_and_truncated_bytes_are_refused() {
    let data = data_or_skip!();
    let readme = std::fs::read(data.join("README.md")).expect("readme");
    let e = GribSource::from_bytes("README.md", &readme).expect_err("refused");
    assert!(matches!(e, GribError::NotGrib { .. }), "{e}");
    assert!(e.to_string().starts_with("README.md: not a GRIB file"), "{e}");
    let e = GribSource::from_bytes("empty", &[]).expect_err("refused");
    assert!(matches!(e, GribError::NotGrib { .. }), "{e}");
    let gfs = std::fs::read(data.join(GFS)).expect("gfs");
    for cut in [10, 100, gfs.len() / 2, gfs.len() - 1] {
        let e = GribSource::from_bytes("cut.grib2", &gfs[..cut]).expect_err("refused");
        assert!(matches!(e, GribError::Corrupt { .. }), "{e}");
        assert!(e.to_string().starts_with("cut.grib2: corrupt or truncated"), "{e}");
        assert!(!e.to_string().contains('\n'), "{e}");
    }
    let e = GribSource::open(&[data.join("no-such-file.grib2")]).expect_err("refused");
    assert!(matches!(e, GribError::Io { .. }), "{e}");
}

#[test]
fn gfs_columns_leave_out_levels_below_the_ground() {
    let data = data_or_skip!();
    let src = GribSource::open(&[data.join(GFS)]).expect("open");
    assert_eq!(src.valid_times().len(), 1);
    assert_eq!(src.valid_times()[0].to_rfc3339(), "2011-01-15T12:00:00+00:00");
    assert_eq!(
        src.info().reference_time.map(|t| t.to_rfc3339()),
        Some("2011-01-10T12:00:00+00:00".into())
    );
    // KMG: surface pressure ~792 hPa (README), so 850 hPa and below are out.
    let col = src.column(0, 25.0, 102.5);
    let ground = col.surface_m.expect("surface height known");
    assert!((1500.0..2600.0).contains(&ground), "{ground}");
    assert!(col.levels.iter().all(|l| l.p_hpa < 800.0), "{:?}", col.levels[0]);
    assert!(col.levels.iter().all(|l| l.gh_m >= ground));
    assert_eq!(col.levels[0].p_hpa, 750.0);
    assert!(col.at_altitude(ground - 100.0).is_err());
    // At a grid point the column holds the file's values.
    let col = src.column(0, 30.0, 110.0);
    let l700 = col.levels.iter().find(|l| l.p_hpa == 700.0).expect("700");
    assert!((l700.gh_m - 3044.17).abs() < 0.01 && (l700.t_k - 264.5).abs() < 0.05);
    // Halfway between grid points it is the mean of the neighbours (bilinear).
    let mid = src.column(0, 31.25, 111.25);
    let corners: Vec<f64> = [(30.0, 110.0), (30.0, 112.5), (32.5, 110.0), (32.5, 112.5)]
        .iter()
        .map(|&(la, lo)| {
            let c = src.column(0, la, lo);
            c.levels.iter().find(|l| l.p_hpa == 500.0).expect("500").t_k
        })
        .collect();
    let mean = corners.iter().sum::<f64>() / 4.0;
    let m500 = mid.levels.iter().find(|l| l.p_hpa == 500.0).expect("500").t_k;
    assert!((m500 - mean).abs() < 1e-4, "{m500} vs {mean}");
    // Longitudes either way round give the same column.
    assert_eq!(src.column(0, 40.0, -80.0), src.column(0, 40.0, 280.0));
    // Interpolation across the prime meridian (357.5E .. 0E) is continuous.
    let west = src.column(0, 50.0, 357.5);
    let east = src.column(0, 50.0, 0.0);
    let across = src.column(0, 50.0, -1.25);
    let t = |c: &wxplan::weather::Column| c.levels.iter().find(|l| l.p_hpa == 500.0).expect("500").t_k;
    assert!((t(&across) - 0.5 * (t(&west) + t(&east))).abs() < 1e-4);
}

#[test]
fn gfs_mission_grid_builds_with_below_ground_cells_in_the_west() {
    let data = data_or_skip!();
    let m = gfs_mission(&data);
    assert_eq!(m.route.altitude_m, 4000.0);
    let src = world::open_weather(&m).expect("the GFS mission's weather opens");
    assert_eq!(src.info().kind, "grib2");
    let product = src.product_at(m.route.takeoff);
    assert_eq!(src.valid_times()[product], m.route.takeoff);
    let g = PlanningGrid::from_source(&m, src.as_ref(), product).expect("grid builds");
    let below: Vec<usize> = (0..g.n_cells())
        .filter(|&i| g.cells[i].blocked == Some(Infeasible::BelowGround))
        .collect();
    let count = |r: Infeasible| g.cells.iter().filter(|c| c.blocked == Some(r)).count();
    eprintln!(
        "GFS mission grid {} x {}: {} below ground, {} icing, {} convection, {} icing and convection, {} no data",
        g.rows,
        g.cols,
        below.len(),
        count(Infeasible::Icing),
        count(Infeasible::Convection),
        count(Infeasible::IcingAndConvection),
        count(Infeasible::NoData)
    );
    assert!(!below.is_empty(), "Tibet at 4000 m is partly below ground");
    let nodata: Vec<(f64, f64)> = (0..g.n_cells())
        .filter(|&i| g.cells[i].blocked == Some(Infeasible::NoData))
        .map(|i| g.latlon(i))
        .collect();
    // Cells above the ground but below the lowest free-air level (on the
    // plateau's slopes) have no data: they too lie in the west only.
    assert!(nodata.iter().all(|&(_, lon)| lon < 106.0), "{nodata:?}");
    // Below-ground cells lie on the plateau's eastern edge, west of 105E and
    // north of the start, and none in the east of the grid.
    for &i in &below {
        let (lat, lon) = g.latlon(i);
        assert!(lon < 106.0, "below ground at {lat}N {lon}E");
    }
    let east_free = (0..g.n_cells())
        .filter(|&i| g.latlon(i).1 > 110.0)
        .all(|i| g.cells[i].blocked != Some(Infeasible::BelowGround));
    assert!(east_free);
    // Most of the grid is flown on real values.
    let with_data = g.cells.iter().filter(|c| c.t_c.is_finite()).count();
    assert!(with_data > g.n_cells() * 3 / 4, "{with_data} of {}", g.n_cells());
    assert!(
        g.cells
            .iter()
            .filter(|c| c.t_c.is_finite())
            .all(|c| (-60.0..30.0).contains(&c.t_c))
    );
}

/// A mutation of a shared file's bytes.
#[derive(Debug, Clone)]
enum Mutation {
    Truncate(usize),
    Flip(Vec<(usize, u8)>),
    Splice { from: usize, to: usize, len: usize },
}

fn mutate(bytes: &[u8], m: &Mutation) -> Vec<u8> {
    let n = bytes.len().max(1);
    match m {
        Mutation::Truncate(k) => bytes[..k % n.min(bytes.len() + 1)].to_vec(),
        Mutation::Flip(flips) => {
            let mut b = bytes.to_vec();
            for &(at, x) in flips {
                if let Some(v) = b.get_mut(at % n) {
                    *v ^= x.max(1);
                }
            }
            b
        }
        Mutation::Splice { from, to, len } => {
            let mut b = bytes.to_vec();
            let (from, to) = (from % n, to % n);
            let len = (*len).min(bytes.len() - from).min(bytes.len() - to);
            let chunk = bytes[from..from + len].to_vec();
            b.splice(to..to, chunk);
            b
        }
    }
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::Truncate),
        prop::collection::vec((any::<usize>(), any::<u8>()), 1..16).prop_map(Mutation::Flip),
        (any::<usize>(), any::<usize>(), 0usize..5000).prop_map(|(from, to, len)| Mutation::Splice { from, to, len }),
    ]
}

fn fuzz_cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(48)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: fuzz_cases(), failure_persistence: None, ..ProptestConfig::default() })]

    /// The reader never panics on mutated bytes of the shared files: every
    /// input is read, or refused with a one-line error.
    #[test]
    fn reader_never_panics_on_mutated_files(file in 0usize..8, m in mutation()) {
        let Some(data) = data_dir() else {
            eprintln!("SKIPPED: no shared data for the fuzz test");
            return Ok(());
        };
        let names = [
            GFS,
            ECMWF,
            "gfs.jpeg.grib2",
            "gfs.png.grib2",
            "gfs.complex.grib2",
            "jma-meps-20190605-pall.grib2",
            "nam.t00z.awp21100.tm00.grib2",
            "ecmwf-pl-regular-ll.grib1",
        ];
        let bytes = std::fs::read(data.join(names[file])).expect("shared file");
        let input = mutate(&bytes, &m);
        let outcome = std::panic::catch_unwind(|| {
            let a = GribSource::from_bytes("fuzz", &input).map(|s| {
                // Columns of whatever was read stay panic-free too.
                let _ = s.column(0, 30.0, 110.0);
            });
            let b = grib::inventory_bytes("fuzz", &input).map(|_| ());
            let c = grib::point_values_bytes("fuzz", &input, 30.0, 110.0).map(|_| ());
            [a, b, c].into_iter().filter_map(Result::err).map(|e| e.to_string()).collect::<Vec<_>>()
        });
        match outcome {
            Ok(errors) => {
                for e in errors {
                    prop_assert!(!e.contains('\n'), "multi-line error: {}", e);
                    prop_assert!(e.starts_with("fuzz: "), "error not naming the input: {}", e);
                }
            }
            Err(_) => prop_assert!(false, "the reader panicked on {:?} of {}", m, names[file]),
        }
    }
}

// ---- Issue 12: bounded work, no panics, safe files ----------------------

#[path = "../fuzz/grib2_build.rs"]
mod grib2_build;

/// The sections of the first message of `b`: (number, start, length).
fn sections(b: &[u8]) -> Vec<(u8, usize, usize)> {
    let mut out = Vec::new();
    let mut at = 16;
    while at + 5 <= b.len() && &b[at..at + 4] != b"7777" {
        let len = u32::from_be_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]) as usize;
        out.push((b[at + 4], at, len));
        at += len;
    }
    out
}

fn section_start(b: &[u8], num: u8) -> usize {
    sections(b)
        .iter()
        .find(|s| s.0 == num)
        .map(|s| s.1)
        .expect("the section is in the message")
}

/// Raising section 5's "true length of the last group" (octets 43-46) of
/// gfs.complex.grib2 made `inspect` and `grid` use 2.1 GB (268435456),
/// abort on 8 GB (1073741824) or 34 GB (4294967295): each is refused before
/// decoding, naming the octets.
#[test]
fn a_raised_last_group_length_is_refused_before_decoding() {
    let data = data_or_skip!();
    let bytes = std::fs::read(data.join("gfs.complex.grib2")).expect("shared file");
    let s5 = section_start(&bytes, 5);
    for raised in [268_435_456u32, 1_073_741_824, 4_294_967_295] {
        let mut b = bytes.clone();
        b[s5 + 42..s5 + 46].copy_from_slice(&raised.to_be_bytes());
        let inv = grib::inventory_bytes("raised.grib2", &b).expect("the file is still listed");
        let Some(Err(why)) = &inv.fields[0].decoded else {
            panic!("the field should not decode: {:?}", inv.fields[0].decoded);
        };
        assert!(
            why.contains(&format!("the last group declares {raised}, section 5 octets 43-46")),
            "{why}"
        );
        assert!(why.contains("but section 5 declares 1038240 packed values"), "{why}");
        let e = GribSource::from_bytes("raised.grib2", &b)
            .expect_err("refused")
            .to_string();
        assert!(e.starts_with("raised.grib2: corrupt or truncated GRIB2 file: gh at 500 hPa (message 0.0) cannot be decoded: the group lengths add up to"), "{e}");
    }
}

/// A file of 307 messages each declaring 5477 x 5477 points (a constant
/// field: no data bytes) took 60 s; the whole-file budget refuses it before
/// the first field is decoded.
#[test]
fn many_messages_declaring_huge_grids_are_refused_by_the_budget() {
    let f = grib2_build::Field::grid((0, 0), 50_000, 2, 2, 0.0, 0.0, |_, _| 250.0);
    let (mut m, off) = grib2_build::message(&grib2_build::Field { bits: 0, ..f });
    let n = 5477u32;
    let s3 = off.sections[3];
    m[s3 + 6..s3 + 10].copy_from_slice(&(n * n).to_be_bytes());
    m[s3 + 30..s3 + 34].copy_from_slice(&n.to_be_bytes());
    m[s3 + 34..s3 + 38].copy_from_slice(&n.to_be_bytes());
    let s5 = off.sections[5];
    m[s5 + 5..s5 + 9].copy_from_slice(&(n * n).to_be_bytes());
    let one = grib::inventory_bytes("one.grib2", &m).expect("one such field is read");
    assert_eq!(one.fields[0].decoded, Some(Ok(())), "{:?}", one.fields[0]);
    let file: Vec<u8> = m.iter().copied().cycle().take(m.len() * 307).collect();
    let total = 307u64 * u64::from(n * n);
    for e in [
        grib::inventory_bytes("huge.grib2", &file)
            .map(|_| ())
            .expect_err("refused"),
        GribSource::from_bytes("huge.grib2", &file)
            .map(|_| ())
            .expect_err("refused"),
        grib::point_values_bytes("huge.grib2", &file, 1.0, 1.0)
            .map(|_| ())
            .expect_err("refused"),
    ] {
        let e = e.to_string();
        assert!(
            e.starts_with(&format!("huge.grib2: too much to decode: its 307 fields to decode declare {total} grid points together, more than the 1000000000 one file may have")),
            "{e}"
        );
        assert!(!e.contains('\n'));
    }
}

/// Fields within the point budget whose values would take more than 1 GiB
/// to keep (ten needed fields of 5477 x 5477 points, no region to crop to)
/// are refused before decoding too.
#[test]
fn fields_too_large_to_keep_are_refused_before_decoding() {
    let n = 5477u32;
    let mut file = Vec::new();
    for k in 0..10u32 {
        let f = grib2_build::Field::grid((0, 0), 100_000 - 5_000 * k, 2, 2, 0.0, 0.0, |_, _| 250.0);
        let (mut m, off) = grib2_build::message(&grib2_build::Field { bits: 0, ..f });
        let s3 = off.sections[3];
        m[s3 + 6..s3 + 10].copy_from_slice(&(n * n).to_be_bytes());
        m[s3 + 30..s3 + 34].copy_from_slice(&n.to_be_bytes());
        m[s3 + 34..s3 + 38].copy_from_slice(&n.to_be_bytes());
        let s5 = off.sections[5];
        m[s5 + 5..s5 + 9].copy_from_slice(&(n * n).to_be_bytes());
        file.extend(m);
    }
    let e = GribSource::from_bytes("keep.grib2", &file)
        .expect_err("refused")
        .to_string();
    assert!(
        e.starts_with("keep.grib2: too much to decode: the values of its 10 fields to keep take 1145 MiB, more than the 1024 MiB one file may keep"),
        "{e}"
    );
}

/// A section 6 cut to its 5-byte header exited with a `capacity overflow`
/// panic message and a backtrace note before the error: now one line.
#[test]
fn a_section_6_cut_to_its_header_gives_one_line() {
    let data = data_or_skip!();
    let bytes = std::fs::read(data.join("gfs.complex.grib2")).expect("shared file");
    let (_, s6, len6) = sections(&bytes).into_iter().find(|s| s.0 == 6).expect("section 6");
    let mut b = bytes[..s6].to_vec();
    b.extend_from_slice(&[0, 0, 0, 5, 6]);
    b.extend_from_slice(&bytes[s6 + len6..]);
    grib2_build::fix_total(&mut b);
    let d = scratch("cut6");
    let p = d.join("cut6.grib2");
    std::fs::write(&p, &b).expect("write");
    let (code, out, err) = wxplan(&["inspect", p.to_str().expect("utf-8 path")]);
    assert_eq!(code, 1, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        !err.contains("panicked") && !err.contains("backtrace") && !err.contains("capacity overflow"),
        "{err}"
    );
    assert!(err.contains("section 6 at byte"), "{err}");
    assert!(
        err.contains("has 5 bytes, fewer than the 6 every section 6 has"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// `/dev/zero` as a weather file was read until memory ran out, a FIFO
/// blocked forever: only regular files are read.
#[test]
fn devices_and_fifos_are_refused_as_weather_files() {
    let zero = Path::new("/dev/zero");
    if zero.exists() {
        let e = GribSource::open(&[zero.to_path_buf()])
            .expect_err("a device")
            .to_string();
        assert_eq!(
            e,
            "/dev/zero: the GRIB file is a character device, expected a regular file"
        );
        let (code, _, err) = wxplan(&["inspect", "/dev/zero"]);
        assert_eq!((code, err.trim_end()), (1, format!("wxplan: {e}").as_str()));
    }
    let d = scratch("fifo");
    let fifo = d.join("weather.grib2");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    if !made {
        eprintln!("SKIPPED (FIFO part): mkfifo is not available");
        return;
    }
    // No writer: opening it for reading would block forever.
    let e = GribSource::open(std::slice::from_ref(&fifo))
        .expect_err("a FIFO")
        .to_string();
    assert!(
        e.ends_with("weather.grib2: the GRIB file is a FIFO (named pipe), expected a regular file"),
        "{e}"
    );
    // A mission naming it refuses it the same way.
    let m = d.join("m.toml");
    std::fs::write(
        &m,
        "name = \"fifo\"\n[route]\nstart = { lat = 30.0, lon = 110.0 }\ndest = { lat = 31.0, lon = 111.0 }\naltitude_m = 3000.0\n[weather]\nsource = \"grib\"\nfiles = [\"weather.grib2\"]\n",
    )
    .expect("write");
    let (code, _, err) = wxplan(&["grid", m.to_str().expect("utf-8 path")]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("is a FIFO (named pipe), expected a regular file"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// `UnclassifiedError("inconsistent bitmap")` and `LengthMismatch` were
/// printed by `inspect`: the errors now say what is wrong in plain words.
#[test]
fn bitmap_and_length_errors_say_what_is_wrong() {
    let mut f = grib2_build::Field::grid((0, 0), 50_000, 4, 3, 30.0, 110.0, |i, j| {
        if (i + j) % 3 == 0 {
            f64::NAN
        } else {
            250.0 + f64::from(i + j)
        }
    });
    f.bits = 12;
    let (m, off) = grib2_build::message(&f);
    let inv = grib::inventory_bytes("ok.grib2", &m).expect("read");
    assert_eq!(inv.fields[0].decoded, Some(Ok(())), "the writer's bitmap decodes");
    // One more point marked present than section 5 has values.
    let mut b = m.clone();
    b[off.sections[6] + 6] |= 0x80;
    let inv = grib::inventory_bytes("bitmap.grib2", &b).expect("listed");
    let Some(Err(why)) = &inv.fields[0].decoded else {
        panic!("{:?}", inv.fields[0].decoded)
    };
    assert_eq!(
        why,
        "the bitmap (section 6) marks 9 of the 12 grid points present, but section 5 declares 8 packed values"
    );
    // The data cut short by two bytes.
    let s7 = off.sections[7];
    let mut b = m[..s7].to_vec();
    let data_len = m.len() - 4 - s7 - 5;
    b.extend_from_slice(&((data_len - 2 + 5) as u32).to_be_bytes());
    b.push(7);
    b.extend_from_slice(&m[s7 + 5..s7 + 5 + data_len - 2]);
    b.extend_from_slice(b"7777");
    grib2_build::fix_total(&mut b);
    let inv = grib::inventory_bytes("short.grib2", &b).expect("listed");
    let Some(Err(why)) = &inv.fields[0].decoded else {
        panic!("{:?}", inv.fields[0].decoded)
    };
    assert_eq!(why, "8 values of 12 bits need 12 bytes of data, section 7 holds 10");
    let (code, out, _) = {
        let d = scratch("plain");
        let p = d.join("short.grib2");
        std::fs::write(&p, &b).expect("write");
        let r = wxplan(&["inspect", p.to_str().expect("utf-8 path")]);
        let _ = std::fs::remove_dir_all(&d);
        r
    };
    assert_eq!(code, 0);
    assert!(out.contains("section 7 holds 10"), "{out}");
    assert!(
        !out.contains("UnclassifiedError") && !out.contains("LengthMismatch"),
        "{out}"
    );
}

/// The writer the fuzzer uses makes products the source reads back: values
/// at grid points, in every scanning order.
#[test]
fn generated_products_read_back_in_every_scanning_order() {
    let b = grib2_build::product(&[850, 500], 4, 3, 30.0, 110.0);
    let src = GribSource::from_bytes("gen.grib2", &b).expect("a plannable product");
    assert_eq!(src.levels_hpa(0), vec![850.0, 500.0]);
    let reference = grib::point_values_bytes("gen.grib2", &b, 31.0, 112.0).expect("inside");
    for scanning in [0x00u8, 0x80, 0xc0, 0x40] {
        let f = grib2_build::Field::grid((0, 0), 50_000, 4, 3, 30.0, 110.0, |i, j| 250.0 + f64::from(i * 10 + j));
        let (m, _) = grib2_build::message(&grib2_build::Field { scanning, ..f });
        let fields = grib::inventory_bytes("scan.grib2", &m).expect("read");
        assert_eq!(fields.fields[0].decoded, Some(Ok(())), "scanning {scanning:#x}");
        let pv = grib::point_values_bytes("scan.grib2", &m, 31.0, 112.0).expect("inside");
        assert_eq!((pv.lat, pv.lon), (31.0, 112.0), "scanning {scanning:#x}");
        let t = pv.levels[0].t_k.expect("t at the point");
        // The writer keeps 2 decimals; column 2, row 1.
        assert!((t - 271.0).abs() < 0.01, "scanning {scanning:#x}: {t}");
    }
    assert_eq!(reference.levels.len(), 2);
}

/// The GFS file's v fields that reuse an earlier bitmap (indicator 254)
/// say so in words, not as the crate's `NotSupported(..)` enum.
#[test]
fn a_reused_bitmap_is_named_in_words() {
    let data = data_or_skip!();
    let inv = grib::inventory(&data.join(GFS)).expect("inventory");
    let reused: Vec<_> = inv
        .fields
        .iter()
        .filter_map(|f| match &f.decoded {
            Some(Err(e)) => Some((f.message_text(), e.clone())),
            _ => None,
        })
        .collect();
    assert_eq!(reused.len(), 5, "{reused:?}");
    for (m, e) in &reused {
        assert_eq!(
            e, "it reuses the bitmap of an earlier field (section 6 bitmap indicator 254), which is not supported",
            "message {m}"
        );
    }
}

/// The README's "Limits" states the GRIB2 budgets the code applies.
#[test]
fn the_readme_states_the_grib_budgets() {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).expect("README.md");
    let with_commas = |n: u64| {
        let s = n.to_string();
        let mut out = String::new();
        for (k, c) in s.chars().enumerate() {
            if k > 0 && (s.len() - k).is_multiple_of(3) {
                out.push(',');
            }
            out.push(c);
        }
        out
    };
    let text = readme.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(text.contains(&format!(
        "at most {} points a field",
        with_commas(grib::MAX_POINTS as u64)
    )));
    assert!(text.contains(&format!("at most {} points in all", with_commas(grib::MAX_FILE_POINTS))));
    assert_eq!(grib::MAX_KEPT_BYTES, 1 << 30);
    assert!(text.contains("keep at most 1 GiB of values"));
    assert_eq!(wxplan::files::read::MAX_GRIB_BYTES, 2 << 30);
    assert!(text.contains("2 GiB for a GRIB file"));
}
