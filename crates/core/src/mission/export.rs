//! The mission's `[export]` section: how plans are written for ground
//! stations and autopilots (the formats themselves are `crate::export`).

use serde::{Deserialize, Serialize};

/// The mission's `[export]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExportParams {
    /// `ardupilot` (default) or `px4`: the `.plan`'s firmwareType.
    pub firmware: Firmware,
    /// `amsl` (default) or `relative` (to home) for `.plan` and WPL.
    pub altitude: AltitudeRef,
    /// Home's ground elevation (m AMSL) for relative altitudes. Default: the
    /// weather source's ground height at home where it has one (GRIB), else
    /// 0.
    pub home_elevation_m: Option<f64>,
    /// Most waypoints, start and destination included. Default 100.
    pub max_waypoints: usize,
    /// Largest distance (km) between the route and a waypoint leg; 0 (the
    /// default) takes half the grid's smaller cell side.
    pub tolerance_km: f64,
    /// The `.plan`'s hoverSpeed (m/s); unused by a fixed wing. Default 5.
    pub hover_speed_ms: f64,
    /// Blocked cells within this many cells of the route become fence
    /// polygons (`--fence`). Default 2.
    pub fence_near_cells: usize,
}

impl Default for ExportParams {
    fn default() -> Self {
        ExportParams {
            firmware: Firmware::Ardupilot,
            altitude: AltitudeRef::Amsl,
            home_elevation_m: None,
            max_waypoints: 100,
            tolerance_km: 0.0,
            hover_speed_ms: 5.0,
            fence_near_cells: 2,
        }
    }
}

impl ExportParams {
    /// Checks the values; the error is (field, expected).
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if self.max_waypoints < 2 {
            return Err((
                "export.max_waypoints",
                format!(
                    "expected at least 2 (start and destination), got {}",
                    self.max_waypoints
                ),
            ));
        }
        if !(self.tolerance_km.is_finite() && self.tolerance_km >= 0.0) {
            return Err((
                "export.tolerance_km",
                format!("expected a distance >= 0, got {}", self.tolerance_km),
            ));
        }
        if !(self.hover_speed_ms.is_finite() && self.hover_speed_ms > 0.0) {
            return Err((
                "export.hover_speed_ms",
                format!("expected a positive speed, got {}", self.hover_speed_ms),
            ));
        }
        if let Some(h) = self.home_elevation_m
            && !(h.is_finite() && (-500.0..=9000.0).contains(&h))
        {
            return Err((
                "export.home_elevation_m",
                format!("expected an elevation in -500..9000 m, got {h}"),
            ));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Firmware {
    Ardupilot,
    Px4,
}

impl Firmware {
    /// MAV_AUTOPILOT value QGroundControl stores as firmwareType.
    pub fn mav_autopilot(self) -> u32 {
        match self {
            Firmware::Ardupilot => 3,
            Firmware::Px4 => 12,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AltitudeRef {
    Amsl,
    Relative,
}
