//! `wxplan export`: each format's structure, QGroundControl's loader rules
//! for `.plan` checked field by field (MAVSDK, in tests/export_interop.rs,
//! is more lenient than QGroundControl), and the bad inputs: an unknown
//! format, an unwritable path, an existing file, a link, a plan with no
//! path, more waypoints than the maximum. Every error is one line.

mod cli;

use cli::{scratch, wxplan};

use std::path::Path;

use serde_json::Value;

/// jgn-foc.toml with extra TOML appended, written to `dir`.
fn mission_with(dir: &Path, extra: &str) -> String {
    let base =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/jgn-foc.toml")).expect("mission");
    let p = dir.join("mission.toml");
    std::fs::write(&p, format!("{base}\n{extra}\n")).expect("write mission");
    p.display().to_string()
}

fn export(format: &str, extra: &[&str]) -> String {
    let mut args = vec![
        "export",
        "missions/jgn-foc.toml",
        "--algo",
        "optimal",
        "--format",
        format,
    ];
    args.extend_from_slice(extra);
    let (code, out, err) = wxplan(&args);
    assert_eq!(code, 0, "{err}");
    out
}

fn is_double(v: &Value) -> bool {
    v.is_number()
}

/// QGroundControl's rules for one JSON key (JsonHelper::validateKeys):
/// present when required, and of the type.
fn key(obj: &Value, k: &str, ty: &str, required: bool) {
    match obj.get(k) {
        None => assert!(!required, "required key {k} missing"),
        Some(v) => {
            let ok = match ty {
                "Double" => is_double(v) || v.is_null(),
                "String" => v.is_string(),
                "Bool" => v.is_boolean(),
                "Array" => v.is_array(),
                "Object" => v.is_object(),
                _ => false,
            };
            assert!(ok, "{k} must be a {ty}, is {v}");
        }
    }
}

fn check_plan(plan: &Value, frame: u64, mode: u64, firmware: u64) {
    // PlanMasterController::loadFromFile.
    assert_eq!(plan["fileType"], "Plan");
    assert_eq!(plan["version"], 1);
    key(plan, "groundStation", "String", true);
    for k in ["mission", "geoFence", "rallyPoints"] {
        key(plan, k, "Object", true);
    }
    // MissionController::_loadJsonMissionFileV2.
    let m = &plan["mission"];
    assert_eq!(m["version"], 2);
    key(m, "plannedHomePosition", "Array", true);
    key(m, "items", "Array", true);
    key(m, "firmwareType", "Double", true);
    key(m, "vehicleType", "Double", false);
    key(m, "cruiseSpeed", "Double", false);
    key(m, "hoverSpeed", "Double", false);
    key(m, "globalPlanAltitudeMode", "Double", false);
    assert_eq!(m["firmwareType"], firmware);
    assert_eq!(m["vehicleType"], 1, "MAV_TYPE_FIXED_WING");
    assert!((m["cruiseSpeed"].as_f64().expect("cruise") - 120.0 / 3.6).abs() < 0.01);
    // JsonHelper::loadGeoCoordinate: [lat, lon, alt], altitude required.
    let home = m["plannedHomePosition"].as_array().expect("home");
    assert_eq!(home.len(), 3);
    assert!(home.iter().all(Value::is_number));
    assert_eq!(home[0], 39.75);
    assert_eq!(home[1], 98.25);
    assert_eq!(home[2], 6000.0);
    let items = m["items"].as_array().expect("items");
    assert!(items.len() >= 2);
    for (k, it) in items.iter().enumerate() {
        // VisualMissionItem type, then MissionItem::load.
        key(it, "type", "String", true);
        assert_eq!(it["type"], "SimpleItem");
        key(it, "frame", "Double", true);
        key(it, "command", "Double", true);
        key(it, "params", "Array", true);
        key(it, "autoContinue", "Bool", true);
        key(it, "doJumpId", "Double", false);
        assert_eq!(it["command"], 16, "MAV_CMD_NAV_WAYPOINT");
        assert_eq!(it["frame"], frame);
        assert_eq!(it["autoContinue"], true);
        assert_eq!(it["doJumpId"], k as u64 + 1);
        let params = it["params"].as_array().expect("params");
        assert_eq!(params.len(), 7, "exactly 7 params");
        assert!(params.iter().all(|p| p.is_number() || p.is_null()));
        let (lat, lon) = (params[4].as_f64().expect("lat"), params[5].as_f64().expect("lon"));
        assert!((-90.0..=90.0).contains(&lat) && (-180.0..=180.0).contains(&lon));
        // SimpleMissionItem::load: Altitude, AltitudeMode and
        // AMSLAltAboveTerrain all three or none, each a Double.
        let alt_keys = ["Altitude", "AltitudeMode", "AMSLAltAboveTerrain"];
        let present = alt_keys.iter().filter(|k| it.get(**k).is_some()).count();
        assert!(present == 0 || present == 3, "item {k}: {present} of the altitude keys");
        for a in alt_keys {
            key(it, a, "Double", present == 3);
        }
        assert_eq!(it["AltitudeMode"], mode);
        assert_eq!(it["Altitude"], params[6]);
    }
    assert_eq!(items[0]["params"][4], home[0]);
    assert_eq!(items[0]["params"][5], home[1]);
    // GeoFenceController::load, version 2.
    let f = &plan["geoFence"];
    assert_eq!(f["version"], 2);
    key(f, "circles", "Array", true);
    key(f, "polygons", "Array", true);
    for p in f["polygons"].as_array().expect("polygons") {
        // QGCFencePolygon::loadFromJson, QGCMapPolygon::loadFromJson.
        assert_eq!(p["version"], 1);
        key(p, "inclusion", "Bool", true);
        assert_eq!(p["inclusion"], false);
        let pts = p["polygon"].as_array().expect("polygon");
        assert!(pts.len() >= 3);
        for q in pts {
            let q = q.as_array().expect("[lat, lon]");
            assert_eq!(q.len(), 2);
        }
        assert_ne!(pts.first(), pts.last(), "QGC polygons are open");
    }
    // RallyPointController::load, version 2.
    let r = &plan["rallyPoints"];
    assert_eq!(r["version"], 2);
    key(r, "points", "Array", true);
}

#[test]
fn qgc_plan_follows_qgroundcontrols_loader() {
    let plan: Value = serde_json::from_str(&export("qgc-plan", &["--fence"])).expect("JSON");
    check_plan(&plan, 0, 2, 3);
    let polygons = plan["geoFence"]["polygons"].as_array().expect("polygons");
    assert!(
        !polygons.is_empty(),
        "JGN-FOC passes an icing band: --fence has polygons"
    );
    // Without --fence, no polygons.
    let plain: Value = serde_json::from_str(&export("qgc-plan", &[])).expect("JSON");
    assert_eq!(plain["geoFence"]["polygons"].as_array().map(Vec::len), Some(0));
    assert_eq!(plain["mission"]["items"], plan["mission"]["items"]);
}

#[test]
fn relative_altitudes_and_px4() {
    let d = scratch("relative");
    let m = mission_with(
        &d,
        "[export]\nfirmware = \"px4\"\naltitude = \"relative\"\nhome_elevation_m = 1560.0",
    );
    let (code, out, err) = wxplan(&["export", &m, "--algo", "optimal", "--format", "qgc-plan"]);
    assert_eq!(code, 0, "{err}");
    let plan: Value = serde_json::from_str(&out).expect("JSON");
    check_plan(&plan, 3, 1, 12);
    assert_eq!(plan["mission"]["items"][0]["params"][6], 6000.0 - 1560.0);
    let (code, out, err) = wxplan(&["export", &m, "--algo", "optimal", "--format", "wpl"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    // Home stays AMSL, the waypoints are relative (frame 3).
    assert!(lines[1].starts_with("0\t1\t0\t16\t"));
    assert!(
        lines[2].starts_with("1\t0\t3\t16\t") && lines[2].contains("\t4440.00\t"),
        "{}",
        lines[2]
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn wpl_is_qgc_wpl_110_tab_separated() {
    let out = export("wpl", &[]);
    let plan: Value = serde_json::from_str(&export("qgc-plan", &[])).expect("JSON");
    let items = plan["mission"]["items"].as_array().expect("items");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "QGC WPL 110");
    assert_eq!(lines.len(), items.len() + 2, "header, home, then one line per waypoint");
    for (seq, line) in lines[1..].iter().enumerate() {
        let f: Vec<&str> = line.split('\t').collect();
        assert_eq!(f.len(), 12, "{line}");
        assert!(!line.contains(' '));
        assert_eq!(f[0], seq.to_string());
        assert_eq!(f[1], if seq == 0 { "1" } else { "0" });
        assert_eq!(f[3], "16");
        assert_eq!(f[11], "1");
        if seq > 0 {
            let lat: f64 = f[8].parse().expect("lat");
            let lon: f64 = f[9].parse().expect("lon");
            let p = &items[seq - 1]["params"];
            assert!((lat - p[4].as_f64().expect("lat")).abs() < 1e-7);
            assert!((lon - p[5].as_f64().expect("lon")).abs() < 1e-7);
        }
    }
}

fn ring_area(ring: &[Value]) -> f64 {
    ring.windows(2)
        .map(|w| {
            let (a, b) = (&w[0], &w[1]);
            a[0].as_f64().unwrap_or(0.0) * b[1].as_f64().unwrap_or(0.0)
                - b[0].as_f64().unwrap_or(0.0) * a[1].as_f64().unwrap_or(0.0)
        })
        .sum::<f64>()
        / 2.0
}

#[test]
fn geojson_is_rfc7946() {
    let g: Value = serde_json::from_str(&export("geojson", &["--fence"])).expect("JSON");
    assert_eq!(g["type"], "FeatureCollection");
    let feats = g["features"].as_array().expect("features");
    let kind = |k: &str| feats.iter().filter(|f| f["properties"]["kind"] == k).count();
    assert_eq!(kind("route"), 1);
    assert_eq!(kind("grid-path"), 1);
    assert!(kind("waypoint") >= 2);
    assert!(kind("blocked") >= 1);
    let route = feats
        .iter()
        .find(|f| f["properties"]["kind"] == "route")
        .expect("route");
    assert_eq!(route["geometry"]["type"], "LineString");
    // Longitude first: JGN is 98.25E 39.75N.
    assert_eq!(
        route["geometry"]["coordinates"][0],
        serde_json::json!([98.25, 39.75, 6000.0])
    );
    for f in feats {
        assert_eq!(f["type"], "Feature");
        let geom = &f["geometry"];
        match geom["type"].as_str() {
            Some("Point") => {
                assert!(f["properties"]["eta"].is_string());
                assert!(f["properties"]["ground_speed_kmh"].as_f64().expect("speed") > 0.0);
            }
            Some("LineString") => assert!(geom["coordinates"].as_array().map(Vec::len).unwrap_or(0) >= 2),
            Some("Polygon") => {
                for (k, ring) in geom["coordinates"].as_array().expect("rings").iter().enumerate() {
                    let ring = ring.as_array().expect("ring");
                    assert!(ring.len() >= 4);
                    assert_eq!(ring.first(), ring.last(), "closed");
                    let a = ring_area(ring);
                    assert!(if k == 0 { a > 0.0 } else { a < 0.0 }, "right-hand rule");
                }
            }
            other => panic!("unexpected geometry {other:?}"),
        }
    }
}

#[test]
fn kml_has_the_route_waypoints_and_regions() {
    let k = export("kml", &["--fence"]);
    assert!(
        k.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">")
    );
    assert!(k.contains("<LineString><altitudeMode>absolute</altitudeMode><coordinates>98.2500000,39.7500000,6000.00 "));
    let plan: Value = serde_json::from_str(&export("qgc-plan", &[])).expect("JSON");
    let n = plan["mission"]["items"].as_array().map(Vec::len).unwrap_or(0);
    assert_eq!(k.matches("<Point>").count(), n);
    assert!(k.matches("<Polygon>").count() >= 1);
    assert_eq!(k.matches("<Placemark>").count(), k.matches("</Placemark>").count());
    assert!(k.trim_end().ends_with("</kml>"));
}

fn one_line(err: &str) {
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
}

#[test]
fn bad_input_is_one_line_and_writes_nothing() {
    let d = scratch("bad");
    // An unknown format lists the formats.
    let (code, _, err) = wxplan(&["export", "missions/jgn-foc.toml", "--format", "gpx"]);
    assert_ne!(code, 0);
    one_line(&err);
    assert!(err.contains("qgc-plan, wpl, geojson, kml"), "{err}");
    // An unwritable path.
    let bad = d.join("no/such/folder/x.plan");
    let (code, _, err) = wxplan(&[
        "export",
        "missions/jgn-foc.toml",
        "--format",
        "wpl",
        "-o",
        &bad.display().to_string(),
    ]);
    assert_ne!(code, 0);
    one_line(&err);
    assert!(err.contains("x.plan"), "{err}");
    // An existing file without --force is left alone; with it, replaced.
    let out = d.join("x.waypoints");
    std::fs::write(&out, "keep").expect("file");
    let o = out.display().to_string();
    let (code, _, err) = wxplan(&[
        "export",
        "missions/jgn-foc.toml",
        "--algo",
        "optimal",
        "--format",
        "wpl",
        "-o",
        &o,
    ]);
    assert_ne!(code, 0);
    one_line(&err);
    assert!(err.contains("--force"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).expect("read"), "keep");
    let (code, _, err) = wxplan(&[
        "export",
        "missions/jgn-foc.toml",
        "--algo",
        "optimal",
        "--format",
        "wpl",
        "-o",
        &o,
        "--force",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::read_to_string(&out)
            .expect("read")
            .starts_with("QGC WPL 110\n")
    );
    // A link is never followed.
    #[cfg(unix)]
    {
        let target = d.join("target.txt");
        std::fs::write(&target, "keep").expect("file");
        let link = d.join("link.plan");
        std::os::unix::fs::symlink(&target, &link).expect("link");
        let (code, _, err) = wxplan(&[
            "export",
            "missions/jgn-foc.toml",
            "--format",
            "qgc-plan",
            "-o",
            &link.display().to_string(),
            "--force",
        ]);
        assert_ne!(code, 0);
        one_line(&err);
        assert!(err.contains("link"), "{err}");
        assert_eq!(std::fs::read_to_string(&target).expect("read"), "keep");
    }
    // A plan with no path: exit 2, nothing written.
    let m = mission_with(&d, "").replace("mission.toml", "short.toml");
    let text = std::fs::read_to_string(d.join("mission.toml"))
        .expect("mission")
        .replace("l_max_km = 4000.0", "l_max_km = 500.0");
    std::fs::write(&m, text).expect("mission");
    let none = d.join("none.plan");
    let (code, _, err) = wxplan(&[
        "export",
        &m,
        "--algo",
        "optimal",
        "--format",
        "qgc-plan",
        "-o",
        &none.display().to_string(),
    ]);
    assert_eq!(code, 2, "{err}");
    one_line(&err);
    assert!(!none.exists());
    // More waypoints than the maximum.
    let m = mission_with(&d, "[export]\nmax_waypoints = 3");
    let many = d.join("many.plan");
    let (code, _, err) = wxplan(&[
        "export",
        &m,
        "--algo",
        "optimal",
        "--format",
        "qgc-plan",
        "-o",
        &many.display().to_string(),
    ]);
    assert_eq!(code, 1, "{err}");
    one_line(&err);
    assert!(err.contains("more than the maximum of 3"), "{err}");
    assert!(!many.exists());
    // A bad [export] value names the field.
    let m = mission_with(&d, "[export]\nmax_waypoints = 1");
    let (code, _, err) = wxplan(&["export", &m, "--format", "wpl"]);
    assert_ne!(code, 0);
    one_line(&err);
    assert!(err.contains("export.max_waypoints"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn plan_json_gains_route_and_waypoints() {
    let (code, out, err) = wxplan(&["plan", "missions/jgn-foc.toml", "--algo", "optimal", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).expect("JSON");
    // The keys of DESIGN section 5 come first, unchanged; route and
    // waypoints follow the rest.
    let keys: Vec<&String> = v.as_object().expect("object").keys().collect();
    assert_eq!(keys.last().map(|s| s.as_str()), Some("waypoints"));
    let r = &v["route"];
    assert_eq!(r["clear"], true);
    assert_eq!(r["within_turn_limit"], true);
    assert_eq!(r["within_range"], true);
    assert!(r["fallback"].is_null());
    assert!(r["max_turn_deg"].as_f64().expect("turn") <= 45.0);
    assert_eq!(r["grid_path"], v["metrics"]);
    let d = r["metrics"]["distance_km"].as_f64().expect("distance");
    assert!(d > 0.0 && d <= v["metrics"]["distance_km"].as_f64().expect("grid"));
    let w = &v["waypoints"];
    let items = w["items"].as_array().expect("items");
    assert!(items.len() >= 2 && items.len() <= 100);
    assert_eq!(w["altitude_reference"], "amsl");
    for it in items {
        for k in ["lat", "lon", "alt_m", "eta", "eta_h", "ground_speed_kmh"] {
            assert!(!it[k].is_null(), "{k}");
        }
    }
}

#[test]
fn the_console_export_writes_every_format_under_a_new_name() {
    use wxplan::planner::{Algorithm, run};
    let d = scratch("console");
    let setup = wxplan::report::Setup::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/jgn-foc.toml"))
        .expect("mission");
    let path = run(Algorithm::Optimal.planner(&setup.mission).as_mut(), &setup.grid, 0)
        .best
        .expect("a path")
        .path;
    let current = wxplan::export::Current {
        mission: &setup.mission,
        grid: &setup.grid,
        path: &path,
        algorithm: "optimal",
        seed: 0,
        departure: setup.mission.route.takeoff,
        ground_m: None,
        folder: &d.join("out"),
    };
    let first = wxplan::export::write_current(&current).expect("export");
    let second = wxplan::export::write_current(&current).expect("export");
    assert_eq!(first.len(), 4);
    assert_eq!(second.len(), 4);
    for (a, b) in first.iter().zip(&second) {
        assert_ne!(a, b, "a new name, nothing overwritten");
        assert_eq!(std::fs::read(a).expect("read"), std::fs::read(b).expect("read"));
    }
    assert!(
        first[0].display().to_string().ends_with("JGN-FOC-optimal-seed0.plan"),
        "{first:?}"
    );
    assert!(
        second[0]
            .display()
            .to_string()
            .ends_with("JGN-FOC-optimal-seed0-2.plan"),
        "{second:?}"
    );
    // In fly mode: the remaining plan from a later cell, departing at the
    // simulated time now; the first waypoint is that cell at that time.
    let later = setup.mission.route.takeoff + chrono::Duration::minutes(90);
    let rest = &path[path.len() / 2..];
    let fly = wxplan::export::Current {
        path: rest,
        departure: later,
        ..current
    };
    let third = wxplan::export::write_current(&fly).expect("export");
    let g: Value = serde_json::from_str(&std::fs::read_to_string(&third[2]).expect("geojson")).expect("JSON");
    let wp0 = g["features"]
        .as_array()
        .expect("features")
        .iter()
        .find(|f| f["properties"]["kind"] == "waypoint")
        .expect("a waypoint");
    let (la, lo) = setup.grid.latlon(rest[0]);
    let at = |k: usize| wp0["geometry"]["coordinates"][k].as_f64().expect("coordinate");
    assert!((at(0) - lo).abs() < 1e-7 && (at(1) - la).abs() < 1e-7, "{wp0}");
    let eta = chrono::DateTime::parse_from_rfc3339(wp0["properties"]["eta"].as_str().expect("eta")).expect("time");
    assert_eq!(eta, later);
    let _ = std::fs::remove_dir_all(&d);
}
