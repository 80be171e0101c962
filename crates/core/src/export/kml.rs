//! KML 2.2 (OGC 07-147r2), valid against the OGC schema: a Document with
//! the route as a LineString at absolute altitude, the grid path, a Folder of
//! waypoint Placemarks (time of arrival as a TimeStamp, speed in the
//! description), and with `--fence` a Folder of the blocked regions as
//! Polygons. Elements follow the schema's order (name, description,
//! TimeStamp, styleUrl, then the geometry).

use std::fmt::Write as _;

use super::{Plan, wrap_lon};

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn coords(pts: impl Iterator<Item = (f64, f64)>, alt: Option<f64>) -> String {
    coords_at(pts.map(|(la, lo)| (la, lo, alt)))
}

/// Coordinates with an altitude per point (none for a column's outline).
fn coords_at(pts: impl Iterator<Item = (f64, f64, Option<f64>)>) -> String {
    let mut s = String::new();
    for (la, lo, alt) in pts {
        if !s.is_empty() {
            s.push(' ');
        }
        match alt {
            Some(a) => {
                let _ = write!(s, "{:.7},{:.7},{:.2}", wrap_lon(lo), la, a);
            }
            None => {
                let _ = write!(s, "{:.7},{:.7}", wrap_lon(lo), la);
            }
        }
    }
    s
}

/// The KML text.
pub fn render(plan: &Plan) -> String {
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s.push_str("<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n");
    let _ = writeln!(s, "<name>{}</name>", esc(&plan.name));
    let m = &plan.route.metrics;
    let _ = writeln!(
        s,
        "<description>{} ({}, seed {}): route {:.1} km, {:.2} h, risk degree {:.2}; {} waypoints; altitudes AMSL</description>",
        esc(&plan.description),
        esc(&plan.algorithm),
        plan.seed,
        m.distance_km,
        m.flight_time_h,
        m.risk_degree,
        plan.waypoints.items.len()
    );
    s.push_str("<Style id=\"route\"><LineStyle><color>ffff7f00</color><width>3</width></LineStyle></Style>\n");
    s.push_str("<Style id=\"grid-path\"><LineStyle><color>7fffffff</color><width>1</width></LineStyle></Style>\n");
    s.push_str("<Style id=\"blocked\"><LineStyle><color>ff0000ff</color><width>1</width></LineStyle><PolyStyle><color>400000ff</color></PolyStyle></Style>\n");
    let _ = writeln!(
        s,
        "<Placemark><name>Route</name><styleUrl>#route</styleUrl><LineString><altitudeMode>absolute</altitudeMode><coordinates>{}</coordinates></LineString></Placemark>",
        coords_at(
            plan.route
                .points
                .iter()
                .zip(&plan.route_alt_m)
                .map(|(p, &a)| (p.lat, p.lon, Some(a)))
        )
    );
    let _ = writeln!(
        s,
        "<Placemark><name>Grid path</name><styleUrl>#grid-path</styleUrl><LineString><altitudeMode>absolute</altitudeMode><coordinates>{}</coordinates></LineString></Placemark>",
        coords_at(
            plan.grid_path
                .iter()
                .zip(&plan.grid_path_alt_m)
                .map(|(&(la, lo), &a)| (la, lo, Some(a)))
        )
    );
    s.push_str("<Folder>\n<name>Waypoints</name>\n");
    for w in &plan.waypoints.items {
        let _ = writeln!(
            s,
            "<Placemark><name>WP{}</name><description>ETA {} ({:.2} h), ground speed {:.1} km/h, altitude {:.0} m AMSL</description><TimeStamp><when>{}</when></TimeStamp><Point><altitudeMode>absolute</altitudeMode><coordinates>{}</coordinates></Point></Placemark>",
            w.seq,
            w.eta.format("%Y-%m-%d %H:%MZ"),
            w.eta_h,
            w.ground_speed_kmh,
            w.amsl_m,
            w.eta.to_rfc3339_opts(chrono::SecondsFormat::Secs, true),
            coords(std::iter::once((w.lat, w.lon)), Some(w.amsl_m))
        );
    }
    s.push_str("</Folder>\n");
    if let Some(regions) = &plan.fence {
        s.push_str("<Folder>\n<name>Blocked regions</name>\n");
        for (k, r) in regions.iter().enumerate() {
            let _ = write!(
                s,
                "<Placemark><name>Blocked {}</name><description>{} cells</description><styleUrl>#blocked</styleUrl><Polygon><outerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></outerBoundaryIs>",
                k + 1,
                r.cells,
                coords(r.outer.iter().copied(), None)
            );
            for h in &r.holes {
                let _ = write!(
                    s,
                    "<innerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></innerBoundaryIs>",
                    coords(h.iter().copied(), None)
                );
            }
            s.push_str("</Polygon></Placemark>\n");
        }
        s.push_str("</Folder>\n");
    }
    s.push_str("</Document>\n</kml>\n");
    s
}
