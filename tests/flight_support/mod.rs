//! The flight tests' geometry (tests/known_values_flight.rs, tests/sensing.rs):
//! the UAV at 45.0 N 100.0 E, the destination 786 km due east, a 0.5 degree
//! grid on the synthetic weather, small planner budgets.

use wxplan::mission::Mission;

/// The attraction gain of formula (27) in these missions.
pub const K_ATT: f64 = 0.5;
/// The repulsion gain of formula (25) in these missions.
pub const K_REP: f64 = 1.0e7;

/// The mission, with `flight_extra` added to its `[flight]` section.
pub fn mission(name: &str, flight_extra: &str) -> Mission {
    let text = format!(
        r#"
name = "{name}"
[route]
start = {{ name = "S", lat = 45.0, lon = 100.0 }}
dest = {{ name = "D", lat = 45.0, lon = 110.0 }}
altitude_m = 6000.0
takeoff = 2020-05-26T00:00:00Z
[grid]
lat_min = 40.0
lat_max = 50.0
lon_min = 98.0
lon_max = 112.0
resolution_deg = 0.5
exempt_endpoints = true
[weather]
source = "synthetic"
seed = 2020
[iiwd]
n_iwd = 10
i_max = 20
[flight]
k_att = {K_ATT}
k_rep = {K_REP}
replan_i_max = 10
{flight_extra}
"#
    );
    Mission::parse(&text, &format!("{name}.toml")).expect("mission")
}
