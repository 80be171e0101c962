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
