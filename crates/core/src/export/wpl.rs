//! QGC WPL 110 waypoint files (MAVProxy `wp load`, Mission Planner,
//! QGroundControl's text import).
//!
//! The header line `QGC WPL 110`, then one line per item with 12
//! tab-separated fields: index, current (1 for the home line), frame,
//! command, param1-param4, latitude, longitude, altitude, autocontinue.
//! Line 0 is the home position (frame 0, AMSL); the waypoints follow as
//! MAV_CMD_NAV_WAYPOINT (16) in frame 0 (AMSL) or 3 (relative to home).

use super::{Plan, relative_items, wrap_lon};

/// The WPL text.
pub fn render(plan: &Plan) -> String {
    let relative = relative_items(plan);
    let frame = if relative { 3 } else { 0 };
    let mut s = String::from("QGC WPL 110\n");
    let line = |s: &mut String, seq: usize, current: u8, frame: u8, lat: f64, lon: f64, alt: f64| {
        let fields = [
            seq.to_string(),
            current.to_string(),
            frame.to_string(),
            "16".to_string(),
            "0".to_string(),
            "0".to_string(),
            "0".to_string(),
            "0".to_string(),
            format!("{lat:.8}"),
            format!("{:.8}", wrap_lon(lon)),
            format!("{alt:.2}"),
            "1".to_string(),
        ];
        s.push_str(&fields.join("\t"));
        s.push('\n');
    };
    line(&mut s, 0, 1, 0, plan.home.0, plan.home.1, plan.home.2);
    for (k, w) in plan.waypoints.items.iter().enumerate() {
        line(&mut s, k + 1, 0, frame, w.lat, w.lon, w.alt_m);
    }
    s
}
