//! QGroundControl `.plan` files, as QGroundControl's loader
//! (PlanMasterController, MissionController, SimpleMissionItem,
//! GeoFenceController, RallyPointController) requires them:
//!
//! - top level: `fileType` "Plan", `version` 1, `groundStation`, and the
//!   objects `mission`, `geoFence`, `rallyPoints`;
//! - `mission`: `version` 2, `firmwareType` (MAV_AUTOPILOT: 3 ArduPilot, 12
//!   PX4), `vehicleType` 1 (fixed wing), `cruiseSpeed` (the airspeed, m/s),
//!   `hoverSpeed`, `globalPlanAltitudeMode`, `plannedHomePosition`
//!   [lat, lon, alt AMSL] and `items`;
//! - each item: `type` "SimpleItem", `command` 16 (MAV_CMD_NAV_WAYPOINT),
//!   `frame` (0 MAV_FRAME_GLOBAL for AMSL, 3 MAV_FRAME_GLOBAL_RELATIVE_ALT),
//!   `autoContinue` true, `doJumpId` (1, 2, ...), exactly 7 `params`
//!   (hold, acceptance radius, pass radius, yaw, lat, lon, alt), and the
//!   three altitude keys together: `Altitude`, `AltitudeMode` (2 absolute,
//!   1 relative, QGroundControl's AltMode), `AMSLAltAboveTerrain`;
//! - `geoFence`: `version` 2, `circles`, `polygons` (each `version` 1,
//!   `inclusion` false for an exclusion zone, `polygon` [[lat, lon], ...]
//!   open, at least 3 points); `rallyPoints`: `version` 2, `points`.
//!
//! The first item is the start (home) at the flight altitude. Fence
//! polygons are the blocked regions' outer rings (QGroundControl's polygons
//! have no holes); a region whose outline encloses part of the route (the
//! route flies through a hole in it) is left out rather than fence the
//! route in.

use serde_json::{Value, json};

use super::fence::ring_contains;
use super::{Plan, relative_items, wrap_lon};

/// The `.plan` JSON text.
pub fn render(plan: &Plan) -> String {
    let relative = relative_items(plan);
    let (frame, mode) = if relative { (3, 1) } else { (0, 2) };
    let items: Vec<Value> = plan
        .waypoints
        .items
        .iter()
        .enumerate()
        .map(|(k, w)| {
            json!({
                "type": "SimpleItem",
                "command": 16,
                "frame": frame,
                "autoContinue": true,
                "doJumpId": k + 1,
                "params": [0, 0, 0, 0, round7(w.lat), round7(wrap_lon(w.lon)), round2(w.alt_m)],
                "Altitude": round2(w.alt_m),
                "AltitudeMode": mode,
                "AMSLAltAboveTerrain": round2(w.amsl_m),
            })
        })
        .collect();
    let polygons: Vec<Value> = plan
        .fence
        .iter()
        .flatten()
        .filter(|r| !plan.route.points.iter().any(|p| ring_contains(&r.outer, p.lat, p.lon)))
        .map(|r| {
            let ring = &r.outer[..r.outer.len().saturating_sub(1)];
            json!({
                "version": 1,
                "inclusion": false,
                "polygon": ring.iter().map(|&(la, lo)| json!([round7(la), round7(wrap_lon(lo))])).collect::<Vec<_>>(),
            })
        })
        .collect();
    let doc = json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "wxplan",
        "mission": {
            "version": 2,
            "firmwareType": plan.params.firmware.mav_autopilot(),
            "vehicleType": 1,
            "cruiseSpeed": round2(plan.airspeed_kmh / 3.6),
            "hoverSpeed": plan.params.hover_speed_ms,
            "globalPlanAltitudeMode": mode,
            "plannedHomePosition": [round7(plan.home.0), round7(wrap_lon(plan.home.1)), round2(plan.home.2)],
            "items": items,
        },
        "geoFence": {
            "version": 2,
            "circles": [],
            "polygons": polygons,
        },
        "rallyPoints": {
            "version": 2,
            "points": [],
        },
    });
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}

pub(crate) fn round7(x: f64) -> f64 {
    (x * 1e7).round() / 1e7
}

pub(crate) fn round2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}
