//! A plan's mission items, as the vehicle is sent them: the one place that
//! turns an exported plan ([`wxplan_core::export::Plan`]) into the items of
//! the MAVLink mission protocol, for `wxplan upload` and the console's `u`
//! alike (and, line for line, what the plan's WPL file holds).

use wxplan_core::export;

use crate::{AltFrame, Autopilot, UploadItem};

/// The mission items of an exported plan, line for line as its WPL file
/// has them: for ArduPilot line 0, the home position (AMSL; ArduPilot
/// keeps item 0 for home), then the route's waypoints, each at the altitude
/// the plan flies it (AMSL, or relative to home as the mission's `[export]`
/// says); for other autopilots the waypoints alone.
pub fn route_items(plan: &export::Plan, autopilot: Autopilot) -> Vec<UploadItem> {
    let frame = if export::relative_items(plan) {
        AltFrame::RelativeHome
    } else {
        AltFrame::Amsl
    };
    let home = UploadItem::new(plan.home.0, export::wrap_lon(plan.home.1), plan.home.2, AltFrame::Amsl);
    let waypoints = plan
        .waypoints
        .items
        .iter()
        .map(|w| UploadItem::new(w.lat, export::wrap_lon(w.lon), w.alt_m, frame));
    match autopilot {
        Autopilot::ArduPilot => std::iter::once(home).chain(waypoints).collect(),
        _ => waypoints.collect(),
    }
}

/// Why the fence could not be taken from the plan.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FenceError {
    #[error("the plan has no fence: plan with the fence on (`--fence`)")]
    NoFence,
    #[error("the .plan's geoFence: {0}")]
    Malformed(String),
    #[error("the .plan's geoFence polygon {0} has {1} vertices: at least 3 expected, at most 65535")]
    Vertices(usize, usize),
}

/// The fence the plan's QGroundControl `.plan` carries (`geoFence.polygons`,
/// exclusion zones), as the items of MAV_MISSION_TYPE_FENCE: each vertex a
/// MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION with its polygon's vertex
/// count. Read from the `.plan` text itself, so the vehicle is sent exactly
/// the polygons the file holds.
pub fn fence_items(plan: &export::Plan) -> Result<Vec<UploadItem>, FenceError> {
    if plan.fence.is_none() {
        return Err(FenceError::NoFence);
    }
    let doc: serde_json::Value =
        serde_json::from_str(&export::qgc::render(plan)).map_err(|e| FenceError::Malformed(e.to_string()))?;
    let polygons = doc["geoFence"]["polygons"]
        .as_array()
        .ok_or_else(|| FenceError::Malformed("no polygons array".into()))?;
    let mut items = Vec::new();
    for (k, p) in polygons.iter().enumerate() {
        if p["inclusion"].as_bool() != Some(false) {
            return Err(FenceError::Malformed(format!("polygon {k} is not an exclusion zone")));
        }
        let ring = p["polygon"]
            .as_array()
            .ok_or_else(|| FenceError::Malformed(format!("polygon {k} has no vertices")))?;
        let n = u16::try_from(ring.len())
            .ok()
            .filter(|&n| n >= 3)
            .ok_or(FenceError::Vertices(k, ring.len()))?;
        for v in ring {
            let (Some(lat), Some(lon)) = (v[0].as_f64(), v[1].as_f64()) else {
                return Err(FenceError::Malformed(format!(
                    "polygon {k}: a vertex is not [lat, lon]"
                )));
            };
            items.push(UploadItem::fence_vertex(lat, lon, n));
        }
    }
    Ok(items)
}
