//! The one place a plan becomes autopilot mission items: what `wxplan
//! upload` and the console's `u` send.

use super::{Plan, relative_items, wrap_lon};
use crate::link::{AltFrame, Autopilot, UploadItem};

/// The mission items of an exported plan, line for line as its WPL file
/// has them: for ArduPilot line 0, the home position (AMSL; ArduPilot
/// keeps item 0 for home), then the route's waypoints, each at the altitude
/// the plan flies it (AMSL, or relative to home as the mission's `[export]`
/// says); for other autopilots the waypoints alone.
pub fn route_items(plan: &Plan, autopilot: Autopilot) -> Vec<UploadItem> {
    let frame = if relative_items(plan) {
        AltFrame::RelativeHome
    } else {
        AltFrame::Amsl
    };
    let home = UploadItem::new(plan.home.0, wrap_lon(plan.home.1), plan.home.2, AltFrame::Amsl);
    let waypoints = plan
        .waypoints
        .items
        .iter()
        .map(|w| UploadItem::new(w.lat, wrap_lon(w.lon), w.alt_m, frame));
    match autopilot {
        Autopilot::ArduPilot => std::iter::once(home).chain(waypoints).collect(),
        _ => waypoints.collect(),
    }
}
