//! The console's `w` and `u` on a plan over flight levels and evolving
//! weather (the real stack: synthetic weather, IIWD on the time-dependent
//! graph, seed 1): the waypoints they write and offer to send fly the
//! plan's levels, and the last one's time of arrival is the plan's.

mod common;

use common::{mission_runtime, run_script};
use wxplan::link::Autopilot;
use wxplan::mission::Mission;

const LEVELS: &str = r#"
name = "levels"
[route]
start = { name = "A", lat = 25.0, lon = 102.5 }
dest = { name = "B", lat = 29.0, lon = 110.0 }
altitude_m = 6000.0
levels_m = [4500.0, 6000.0, 7500.0]
max_level_changes = 2
takeoff = 2020-05-26T00:00:00Z
[grid]
resolution_deg = 0.5
margin_deg = 1.0
[uav]
airspeed_kmh = 120.0
[iiwd]
n_iwd = 20
i_max = 20
[planning]
weather = "evolving"
"#;

#[test]
fn w_and_u_carry_the_plans_levels_and_times() {
    let mission = Mission::parse(LEVELS, "levels.toml").unwrap_or_else(|e| panic!("{e}"));
    let mut rt = mission_runtime(mission, (120, 40));
    run_script(&mut rt, "wait-done\n");
    let best = rt.app.run.best.clone().expect("a plan");
    assert!(best.eval.feasible());
    let timing = best.timing.clone().expect("times and levels");
    let levels = [4500.0, 6000.0, 7500.0];
    let mut flown: Vec<f64> = timing.iter().map(|p| levels[p.level]).collect();
    flown.dedup();

    let prompt = rt.app.upload_prompt(Autopilot::ArduPilot).expect("a prompt");
    assert!(prompt.home_first);
    assert_eq!(prompt.items.len(), prompt.waypoints.len() + 1);
    for (k, w) in prompt.waypoints.iter().enumerate() {
        assert!(levels.contains(&w.2) || (4500.0..=7500.0).contains(&w.2), "{w:?}");
        assert_eq!(prompt.items[k + 1].alt_m, w.2, "item {}", k + 1);
    }
    for l in &flown {
        assert!(
            prompt.waypoints.iter().any(|w| w.2 == *l),
            "the plan flies {l} m, no waypoint does: {:?}",
            prompt.waypoints
        );
    }
    let (_, plan) = rt.app.made_plan(false, None).expect("the plan");
    let last = plan.waypoints.items.last().expect("waypoints");
    let arrival = timing.last().expect("points").t_h - timing[0].t_h;
    assert!(
        (last.eta_h - arrival).abs() * 3600.0 < 1.0,
        "{} against {arrival}",
        last.eta_h
    );

    let dir = std::env::temp_dir().join(format!("wxplan-console-levels-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let paths = wxplan::app::write_plan::write(&rt.app, &dir, None).expect("written");
    let wpl = paths
        .iter()
        .find(|p| p.extension().is_some_and(|e| e == "waypoints"))
        .expect("a WPL file");
    let text = std::fs::read_to_string(wpl).expect("read");
    let alts: Vec<f64> = text
        .lines()
        .skip(2)
        .map(|l| l.split('\t').nth(10).and_then(|a| a.parse().ok()).expect("altitude"))
        .collect();
    let want: Vec<f64> = prompt.waypoints.iter().map(|w| (w.2 * 100.0).round() / 100.0).collect();
    assert_eq!(alts, want);
    eprintln!("levels flown {flown:?}; waypoints at {want:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
