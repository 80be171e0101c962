//! The console with a vehicle link, headless: a fake vehicle (the `mavlink`
//! crate on 127.0.0.1) and a scripted console on `missions/kmg-dlc.toml`.
//! The vehicle's position shows on the map at its cell, off the map is said
//! so, an impossible jump is flagged and not used, the link's loss shows,
//! and `u` uploads only after the prompt's `y`, with the items the vehicle
//! received equal to the prompt's; `wait-link` and `wait-upload` in a key
//! script through the binary.

mod link_support;

use std::io::{BufRead, BufReader, Write};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use link_support::*;
use mavlink::dialects::common::*;
use wxplan::app::keys::Key;
use wxplan::app::link::LinkAction;
use wxplan::app::link::UploadPhase;
use wxplan::app::{Action, Mode};
use wxplan::grid::vehicle::Placement;
use wxplan::link::codec::Encoder;
use wxplan::link::{Connection, LinkState};
use wxplan::tui::script::{Item, run_item};
use wxplan::tui::{self, Engine, Runtime, TuiArgs};
use wxplan::ui::{self, MapGeom};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A scripted console on KMG-DLC linked to `v` (udpout), its plan done.
fn console(v: &FakeVehicle) -> Runtime {
    let args = TuiArgs {
        mission: Some(repo("missions/kmg-dlc.toml")),
        link: Some(format!("udpout:{}", v.addr())),
        ..TuiArgs::default()
    };
    let p = tui::prepare(&args).expect("prepare");
    let engine = Engine::for_mission(&p.mission).expect("engine");
    let mut rt = tui::runtime(&p, engine, (140, 44), true);
    tui::start_link(&args, &p.mission, &mut rt).expect("link starts");
    let (_, warn) = run_item(&mut rt, &Item::WaitDone);
    assert_eq!(warn, None);
    rt
}

/// Heartbeats from the vehicle every 300 ms until dropped, so that a slow
/// machine never loses the link in the middle of a test.
struct Heartbeats(Arc<AtomicBool>, Option<std::thread::JoinHandle<()>>);

impl Heartbeats {
    fn start(v: &FakeVehicle) -> Heartbeats {
        let sock = v.sock.try_clone().expect("clone the socket");
        let to: SocketAddr = v.gcs.expect("the GCS was heard");
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let h = std::thread::spawn(move || {
            let mut enc = Encoder::new(1, 1);
            while !s.load(Ordering::Relaxed) {
                let _ = sock.send_to(&enc.encode(&heartbeat(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA)), to);
                std::thread::sleep(Duration::from_millis(300));
            }
        });
        Heartbeats(stop, Some(h))
    }

    fn stop(mut self) {
        self.0.store(true, Ordering::Relaxed);
        if let Some(h) = self.1.take() {
            let _ = h.join();
        }
    }
}

impl Drop for Heartbeats {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// Waits until the link's state satisfies `pred`, then lets the console
/// take the state (`wait-link` copies it in).
fn sync(rt: &mut Runtime, what: &str, pred: impl FnMut(&LinkState) -> bool) {
    let link = rt.link.as_ref().expect("a link");
    if link.link().wait_until(PATIENCE, pred).is_err() {
        panic!("the link never got to: {what}");
    }
    let (_, warn) = run_item(rt, &Item::WaitLink);
    assert_eq!(warn, None, "{what}");
}

/// Where the map draws grid cell `cell` on a `w` x `h` screen.
fn screen_cell(rt: &Runtime, cell: usize, w: u16, h: u16) -> (u16, u16) {
    let grid = rt.app.map_grid().expect("a grid").clone();
    let p = ui::layout(&rt.app, ratatui::layout::Rect::new(0, 0, w, h));
    let geom = MapGeom::fit(grid.rows, grid.cols, ui::map_area(&rt.app, &rt.theme, p.map)).expect("the map fits");
    let (r, c) = grid.rc(cell);
    geom.screen_pos(r, c)
}

#[test]
fn the_vehicle_shows_at_its_cell_off_the_map_and_jumps_are_not_used() {
    let mut v = FakeVehicle::new(1);
    let mut rt = console(&v);
    v.wait_gcs_heartbeat();
    let beats = Heartbeats::start(&v);
    sync(&mut rt, "connected", LinkState::connected);
    assert!(rt.screen_text().contains("connected, system 1"), "{}", rt.screen_text());

    // A cell a few rows and columns in from the start, not on the plan's ends.
    let grid = rt.app.grid.clone().expect("a grid");
    let (r0, c0) = grid.rc(grid.start);
    let cell = (r0 + 6) * grid.cols + c0 + 9;
    let (lat, lon) = grid.latlon(cell);
    v.send(&position(lat, lon, 6000.0, 1_000));
    sync(&mut rt, "a position", |s| s.position.is_some());
    assert_eq!(rt.app.vehicle_placement(), Some(Placement::OnMap { cell }));
    let (w, h) = (140, 44);
    let buf = rt.render(w, h);
    let (x, y) = screen_cell(&rt, cell, w, h);
    assert_eq!(buf.cell((x, y)).map(|c| c.symbol()), Some("▲"), "{}", rt.screen_text());
    let to_go = rt.app.vehicle_to_go().expect("to go on the plan in force");
    let whole = rt.app.run.best.as_ref().expect("a plan").eval.metrics.distance_km;
    assert!(to_go.km > 0.0 && to_go.km < whole + 100.0, "{} of {whole}", to_go.km);
    assert!(rt.screen_text().contains("on the plan in force"));

    // 1000 km in one second: refused, said, and the vehicle stays where it was.
    v.send(&position(lat + 9.0, lon, 6000.0, 2_000));
    sync(&mut rt, "a jump", |s| s.jump.is_some());
    assert_eq!(rt.app.vehicle_placement(), Some(Placement::OnMap { cell }));
    assert!(rt.screen_text().contains("JUMP refused"), "{}", rt.screen_text());

    // North of the map, ten hours later (a plausible flight): said so.
    let north = grid.lat.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    v.send(&position(north + 1.0, lon, 6000.0, 2_000 + 36_000_000));
    sync(&mut rt, "off the map", |s| s.position.is_some_and(|f| f.lat > north));
    assert!(matches!(rt.app.vehicle_placement(), Some(Placement::OffMap { .. })));
    let text = rt.screen_text();
    assert!(text.contains("OFF THE MAP") && text.contains("map S"), "{text}");
    assert!(text.contains("OFF MAP"), "the status line says it: {text}");

    // Heartbeats stop: lost after 3 s, on the status line.
    beats.stop();
    let link = rt.link.as_ref().expect("a link");
    assert!(
        link.link()
            .wait_until(PATIENCE, |s| s.connection == Connection::Lost)
            .is_ok(),
        "never lost"
    );
    let snap = link.snapshot();
    rt.dispatch(Action::Link(LinkAction::State(Box::new(snap))));
    assert!(rt.screen_text().contains("LOST"), "{}", rt.screen_text());
    // Nothing is sent to a lost vehicle.
    rt.key(Key::char('u'));
    assert_eq!(rt.app.mode, Mode::Normal);
    assert!(rt.app.message.as_deref().is_some_and(|m| m.contains("lost")));
}

#[test]
fn u_uploads_only_after_the_prompt_and_a_replan_says_the_vehicle_holds_an_older_plan() {
    let mut v = FakeVehicle::new(1);
    let mut rt = console(&v);
    v.wait_gcs_heartbeat();
    let _beats = Heartbeats::start(&v);
    sync(&mut rt, "connected", LinkState::connected);

    // The prompt shows the count, the first and the last waypoint; `n` cancels.
    rt.key(Key::char('u'));
    assert_eq!(rt.app.mode, Mode::Confirm);
    let prompt = rt.app.link.as_ref().and_then(|l| l.prompt.clone()).expect("a prompt");
    let text = rt.screen_text();
    let n = prompt.items.len();
    let wps = prompt.waypoints.len();
    assert!(text.contains(&format!("Upload {wps} waypoints to system 1")), "{text}");
    // The checks before the upload, as `wxplan upload` prints them: the
    // fake vehicle is an armed ArduPlane in AUTO.
    assert!(text.contains("vehicle a fixed wing, as planned"), "{text}");
    assert!(text.contains("armed (AUTO): replacing the mission in flight"), "{text}");
    assert!(prompt.checks.iter().all(|c| !c.refuse), "{:?}", prompt.checks);
    // ArduPilot: home first, then the route's waypoints.
    assert!(prompt.home_first && n == wps + 1, "{n} items for {wps} waypoints");
    assert!(text.contains(&format!("({n} mission items, home first)")), "{text}");
    let (first, last) = (prompt.waypoints[0], prompt.waypoints[wps - 1]);
    assert!(text.contains(&format!("{:.4}, {:.4}", first.0, first.1)), "{text}");
    assert!(text.contains(&format!("{:.4}, {:.4}", last.0, last.1)), "{text}");
    // The route's waypoints, not the grid path's cells: the last waypoint
    // is the destination, the items past home are the waypoints.
    let grid = rt.app.grid.clone().expect("a grid");
    let (dl, dn) = grid.latlon(grid.dest);
    assert!((last.0 - dl).abs() < 1e-6 && (last.1 - dn).abs() < 1e-6);
    for (it, w) in prompt.items[1..].iter().zip(&prompt.waypoints) {
        assert!(
            (it.lat - w.0).abs() < 1e-9 && (it.lon - w.1).abs() < 1e-9,
            "{it:?} {w:?}"
        );
    }
    rt.key(Key::char('n'));
    assert_eq!(rt.app.mode, Mode::Normal);
    assert!(rt.app.link.as_ref().is_some_and(|l| l.upload.is_none()));
    // Nothing reached the vehicle but heartbeats.
    while let Some(m) = v.recv(Duration::from_millis(200)) {
        assert!(
            matches!(m, MavMessage::HEARTBEAT(_)),
            "sent without confirmation: {m:?}"
        );
    }

    // `u` then `y`: the vehicle gets the prompt's items and accepts.
    rt.key(Key::char('u'));
    rt.key(Key::char('y'));
    let got = serve_one_upload(&mut v);
    let (_, warn) = run_item(&mut rt, &Item::WaitUpload);
    assert_eq!(warn, None);
    assert_eq!(got.len(), n);
    for (g, w) in got.iter().zip(&prompt.items) {
        assert_eq!((g.x, g.y), ((w.lat * 1e7).round() as i32, (w.lon * 1e7).round() as i32));
    }
    let l = rt.app.link.as_ref().expect("a link");
    assert!(
        matches!(l.upload, Some(UploadPhase::Accepted { count, .. }) if count == n),
        "{:?}",
        l.upload
    );
    assert!(rt.screen_text().contains(&format!("accepted: {n} items")));
    assert!(!rt.app.vehicle_plan_is_older());

    // What the vehicle holds is, line for line, the WPL `w` writes.
    let dir = std::env::temp_dir().join(format!("wxplan-link-console-w-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    rt.set_export_dir(&dir);
    rt.key(Key::char('w'));
    let wpl = std::fs::read_dir(&dir)
        .expect("w wrote the plan")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "waypoints" || x == "txt"))
        .expect("a WPL file");
    let text = std::fs::read_to_string(&wpl).expect("the WPL");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"));
    let want: Vec<Vec<f64>> = lines
        .map(|l| l.split('\t').map(|x| x.parse().expect("a number")).collect())
        .collect();
    assert_eq!(got.len(), want.len(), "{text}");
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert!((g.x as f64 * 1e-7 - w[8]).abs() < 1.5e-7, "item {i}: lat");
        assert!((g.y as f64 * 1e-7 - w[9]).abs() < 1.5e-7, "item {i}: lon");
        assert!((g.z as f64 - w[10]).abs() < 0.01, "item {i}: alt");
    }
    let _ = std::fs::remove_dir_all(&dir);

    // A hazard on the plan replans: the vehicle now holds an older plan.
    let grid = rt.app.grid.clone().expect("a grid");
    let path = rt.app.run.best.as_ref().expect("a plan").path.clone();
    let mid = path[path.len() / 2];
    rt.app.cursor = Some(grid.rc(mid));
    rt.key(Key::char('x'));
    let (_, warn) = run_item(&mut rt, &Item::WaitDone);
    assert_eq!(warn, None);
    assert!(rt.app.vehicle_plan_is_older());
    assert!(
        rt.screen_text().contains("vehicle holds an older plan"),
        "{}",
        rt.screen_text()
    );
}

/// Serves one upload on `v`: requests every item, then accepts.
fn serve_one_upload(v: &mut FakeVehicle) -> Vec<MISSION_ITEM_INT_DATA> {
    let count = v
        .wait_for(PATIENCE, |m| match m {
            MavMessage::MISSION_COUNT(c) => Some(c.count),
            _ => None,
        })
        .expect("MISSION_COUNT");
    let mut items = Vec::new();
    for seq in 0..count {
        v.send(&request(seq));
        let item = v
            .wait_for(PATIENCE, |m| match m {
                MavMessage::MISSION_ITEM_INT(i) if i.seq == seq => Some(i.clone()),
                _ => None,
            })
            .expect("the item asked for");
        items.push(item);
    }
    v.send(&ack(MavMissionResult::MAV_MISSION_ACCEPTED));
    items
}

#[test]
fn a_key_script_waits_for_the_link_and_the_upload() {
    let (addr, vehicle) = serve(Answer::Accept);
    let dir = std::env::temp_dir().join(format!("wxplan-link-console-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let keys = dir.join("upload.keys");
    let mut f = std::fs::File::create(&keys).expect("script");
    f.write_all(b"wait-link\nwait-done\nu\ny\nwait-upload\n")
        .expect("write");
    let child = Command::new(env!("CARGO_BIN_EXE_wxplan"))
        .arg("tui")
        .arg(repo("missions/kmg-dlc.toml"))
        .args(["--link", &format!("udpout:{addr}"), "--size", "120x40", "--keys"])
        .arg(&keys)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run the console");
    let out = child.wait_with_output().expect("the console ends");
    let items = vehicle.join().expect("the vehicle");
    let screen = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.is_empty(), "no warnings: {err}");
    assert!(!items.is_empty());
    assert!(
        screen.contains(&format!(
            "upload accepted by the vehicle: {} mission items",
            items.len()
        )),
        "{screen}"
    );
    assert!(
        BufReader::new(screen.as_bytes())
            .lines()
            .any(|l| l.is_ok_and(|l| l.contains("link sys 1")))
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn link_waits_without_a_link_are_errors() {
    let dir = std::env::temp_dir().join(format!("wxplan-link-console-nolink-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    for (script, want) in [
        ("u\nwait-link\nq\n", ":2: wait-link: no vehicle link (--link ADDR)"),
        ("wait-upload\nq\n", ":1: wait-upload: no vehicle link (--link ADDR)"),
    ] {
        let keys = dir.join("w.keys");
        std::fs::write(&keys, script).expect("script");
        let out = Command::new(env!("CARGO_BIN_EXE_wxplan"))
            .arg("tui")
            .arg(repo("missions/kmg-dlc.toml"))
            .arg("--keys")
            .arg(&keys)
            .output()
            .expect("run the console");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{script}: {err}");
        assert!(err.contains(want), "{script}: {err}");
        if script.starts_with('u') {
            assert!(String::from_utf8_lossy(&out.stdout).contains("no vehicle link: start the console with --link"));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A position with the heading given (compass degrees).
fn position_heading(lat: f64, lon: f64, heading_deg: f64, time_boot_ms: u32) -> MavMessage {
    match position(lat, lon, 6000.0, time_boot_ms) {
        MavMessage::GLOBAL_POSITION_INT(mut p) => {
            let h = heading_deg.rem_euclid(360.0);
            p.hdg = (h * 100.0).round() as u16 % 36_000;
            // The velocity agrees with the heading.
            p.vx = (h.to_radians().cos() * 3000.0) as i16;
            p.vy = (h.to_radians().sin() * 3000.0) as i16;
            MavMessage::GLOBAL_POSITION_INT(p)
        }
        m => m,
    }
}

#[test]
fn in_fly_mode_the_vehicle_replaces_the_uav_and_replans_start_from_its_cell() {
    use wxplan::flight::Reason;
    use wxplan::grid::vehicle;

    let mut v = FakeVehicle::new(1);
    let mut rt = console(&v);
    v.wait_gcs_heartbeat();
    let _beats = Heartbeats::start(&v);
    sync(&mut rt, "connected", LinkState::connected);

    // The vehicle well off the take-off plan, flying east.
    let grid = rt.app.grid.clone().expect("a grid");
    let path = rt.app.run.best.as_ref().expect("a plan").path.clone();
    let cell = (0..grid.n_cells())
        .filter(|&c| {
            let (r, col) = grid.rc(c);
            r > 2 && r + 3 < grid.rows && col > 2 && col + 3 < grid.cols && grid.cells[c].blocked.is_none()
        })
        .filter(|&c| {
            path.iter().all(|&p| {
                let ((a, b), (x, y)) = (grid.rc(p), grid.rc(c));
                a.abs_diff(x).max(b.abs_diff(y)) > 3
            })
        })
        .find(|&c| grid.dist_to_dest(c) > 300.0)
        .expect("a free cell off the plan");
    let (lat, lon) = grid.latlon(cell);
    let mut boot = 1_000u32;
    v.send(&position_heading(lat, lon, 90.0, boot));
    sync(&mut rt, "a position", |s| s.position.is_some());

    // `p` with a link: a live flight; it starts at the vehicle's cell.
    let (_, warn) = run_item(&mut rt, &Item::Key(Key::char('p')));
    assert_eq!(warn, None);
    let (_, warn) = run_item(&mut rt, &Item::WaitSteps(1));
    assert_eq!(warn, None);
    let fly = rt.app.fly.as_ref().expect("fly mode");
    assert!(fly.live);
    let s = rt.app.flight().expect("a snapshot");
    assert_eq!(s.cell, cell, "the UAV is the vehicle");
    assert_eq!(s.remaining[0], cell, "the plan in force starts at the vehicle");
    assert_eq!(s.cells, vec![cell], "the flown track starts where the vehicle joined");
    assert_eq!(s.report.metrics.distance_km, 0.0, "nothing flown to get there");
    let r = s.report.replans.last().expect("a replan");
    assert_eq!(r.reason, Reason::OffPlan);
    assert_eq!((r.lat, r.lon), grid.latlon(cell));
    let east = vehicle::incoming_move(&s.grid, cell, 90.0);
    let first = s.grid.move_between(s.remaining[0], s.remaining[1]).expect("a move");
    assert!(
        s.grid.turn_ok(east, first),
        "the first move turns too sharply from east"
    );
    // The map: the vehicle's glyph at its cell, no simulated UAV anywhere.
    let (w, h) = (140, 44);
    let buf = rt.render(w, h);
    let (x, y) = screen_cell(&rt, cell, w, h);
    assert_eq!(buf.cell((x, y)).map(|c| c.symbol()), Some("▲"), "{}", rt.screen_text());
    for c in 0..s.grid.n_cells() {
        let (x, y) = screen_cell(&rt, c, w, h);
        assert_ne!(
            buf.cell((x, y)).map(|c| c.symbol()),
            Some("✈"),
            "a simulated UAV at {c}"
        );
    }
    // Distance and time to go come from the plan in force.
    let to_go = rt.app.vehicle_to_go().expect("to go");
    let along: f64 = s
        .remaining
        .windows(2)
        .map(|p| {
            let (a, b) = (s.grid.latlon(p[0]), s.grid.latlon(p[1]));
            wxplan::grid::haversine_km(a.0, a.1, b.0, b.1)
        })
        .sum();
    assert_eq!(to_go.index, 0);
    assert!(
        (to_go.km - along).abs() < 1.0,
        "{} km to go, the plan is {along} km",
        to_go.km
    );

    // The vehicle flies three cells along the plan, heading as it goes: the
    // UAV follows, and no replan is needed.
    let replans = s.report.replans.len();
    let plan = s.remaining.clone();
    let g = s.grid.clone();
    let to = plan[3];
    let hdg = vehicle::move_bearing_deg(&g, plan[2], g.move_between(plan[2], plan[3]).expect("a move"));
    let (la, lo) = g.latlon(to);
    // At 100 km/h, a speed any aircraft here may fly.
    let km = wxplan::grid::haversine_km(lat, lon, la, lo);
    boot += (km / 100.0 * 3.6e6).ceil() as u32;
    v.send(&position_heading(la, lo, hdg, boot));
    sync(&mut rt, "the vehicle moved", |s| {
        s.position.is_some_and(|f| f.time_boot_ms == boot)
    });
    let (_, warn) = run_item(&mut rt, &Item::WaitSteps(2));
    assert_eq!(warn, None);
    let s = rt.app.flight().expect("a snapshot");
    assert_eq!(s.cell, to, "the UAV follows the vehicle");
    assert_eq!(s.report.replans.len(), replans, "{:?}", s.report.replans.last());
    assert_eq!(s.remaining, plan[3..].to_vec());
    let buf = rt.render(w, h);
    let (x, y) = screen_cell(&rt, to, w, h);
    assert_eq!(buf.cell((x, y)).map(|c| c.symbol()), Some("▲"));

    // `f`: a new product now; the replan starts from the vehicle's cell.
    let (_, warn) = run_item(&mut rt, &Item::Key(Key::char('f')));
    assert_eq!(warn, None);
    let s = rt.app.flight().expect("a snapshot");
    let r = s.report.replans.last().expect("a replan");
    assert_eq!(s.report.replans.len(), replans + 1);
    assert_eq!(r.reason, Reason::Forecast);
    assert_eq!((r.lat, r.lon), g.latlon(to));
    assert_eq!(s.remaining[0], to);
    let incoming = vehicle::incoming_move(&s.grid, to, hdg);
    let first = s.grid.move_between(s.remaining[0], s.remaining[1]).expect("a move");
    assert!(s.grid.turn_ok(incoming, first));

    // A jump no aircraft could fly: refused against twice the airspeed plus
    // the strongest wind of the grid in force, and the UAV stays.
    let limit = wxplan::link::jump_limit_kmh(rt.app.mission.uav.airspeed_kmh, vehicle::max_wind_kmh(&s.grid));
    let (la, lo) = s.grid.latlon(s.remaining[1]);
    v.send(&position_heading(la + 5.0, lo, hdg, boot + 1_000));
    sync(&mut rt, "a jump", |s| s.jump.is_some());
    let link = rt.link.as_ref().expect("a link").link().state();
    let jump = link.jump.expect("a jump");
    assert!(
        (jump.limit_kmh - limit).abs() < 1.0,
        "limit {} want {limit}",
        jump.limit_kmh
    );
    assert_eq!(
        link.position.map(|f| f.time_boot_ms),
        Some(boot),
        "the jump is not used"
    );
    let s = rt.app.flight().expect("a snapshot");
    assert_eq!(s.cell, to);
    assert!(rt.screen_text().contains("JUMP refused"), "{}", rt.screen_text());
}

/// The number after `key` in `text` (`LOST 14 s` -> 14).
fn number_after(text: &str, key: &str) -> Option<f64> {
    let at = text.find(key)? + key.len();
    let digits: String = text[at..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    digits.parse().ok()
}

#[test]
fn a_silent_vehicle_ages_on_turns_stale_in_a_live_flight_and_its_reconnect_is_said() {
    use std::sync::atomic::AtomicU64;
    use std::time::Instant;
    use wxplan::ui::Theme;
    use wxplan::ui::theme::Role;

    let mut v = FakeVehicle::new(1);
    let mut rt = console(&v);
    // The console's clock: the real one plus an offset the test sets, so
    // that "10 s later" takes no 10 real seconds.
    let ahead_ms = Arc::new(AtomicU64::new(0));
    let a = ahead_ms.clone();
    rt.set_clock(Arc::new(move || {
        Instant::now() + Duration::from_millis(a.load(Ordering::SeqCst))
    }));
    v.wait_gcs_heartbeat();
    let beats = Heartbeats::start(&v);
    sync(&mut rt, "connected", LinkState::connected);

    // The vehicle on the map, a few cells in from the start; a live flight.
    let grid = rt.app.grid.clone().expect("a grid");
    let (r0, c0) = grid.rc(grid.start);
    let cell = (r0 + 6) * grid.cols + c0 + 9;
    let (lat, lon) = grid.latlon(cell);
    v.send(&position_heading(lat, lon, 90.0, 1_000));
    sync(&mut rt, "a position", |s| s.position.is_some());
    let (_, warn) = run_item(&mut rt, &Item::Key(Key::char('p')));
    assert_eq!(warn, None);
    let (_, warn) = run_item(&mut rt, &Item::WaitSteps(1));
    assert_eq!(warn, None);
    assert!(rt.app.fly.as_ref().is_some_and(|f| f.live));
    let (w, h) = (140, 44);
    let (x, y) = screen_cell(&rt, cell, w, h);
    rt.tick();
    let text = rt.screen_text();
    assert!(text.contains("plan: following it"), "{text}");
    assert!(!text.contains("STALE") && !text.contains("LOST"), "{text}");
    let buf = rt.render(w, h);
    assert_eq!(buf.cell((x, y)).map(|c| c.symbol()), Some("▲"), "{text}");
    assert_ne!(buf.cell((x + 1, y)).map(|c| c.symbol()), Some("?"), "{text}");

    // The vehicle stops: the link's own timer says lost (3 s, real time).
    beats.stop();
    let link = rt.link.as_ref().expect("a link");
    assert!(
        link.link()
            .wait_until(PATIENCE, |s| s.connection == Connection::Lost)
            .is_ok(),
        "never lost"
    );
    // 10 s later by the console's clock: the ages count on.
    ahead_ms.store(10_000, Ordering::SeqCst);
    rt.tick();
    let text = rt.screen_text();
    let lost = number_after(&text, "LOST ").unwrap_or_else(|| panic!("no `LOST N s`: {text}"));
    assert!(lost >= 9.0, "LOST {lost} s: {text}");
    let heartbeat = number_after(&text, "heartbeat ").unwrap_or_else(|| panic!("no heartbeat age: {text}"));
    assert!(heartbeat >= 9.0, "heartbeat {heartbeat} s: {text}");
    let msg = number_after(&text, "last msg ").unwrap_or_else(|| panic!("no message age: {text}"));
    assert!(msg >= 9.0, "last msg {msg} s: {text}");
    // The flight pane: the position is stale, no ETA from it.
    assert!(text.contains("position STALE"), "{text}");
    assert!(!text.contains("plan: following it"), "{text}");
    assert!(text.contains("- (position stale)"), "{text}");
    // The map: the vehicle dimmed with a `?` beside it, and the legend says so.
    let buf = rt.render(w, h);
    let theme = rt.theme;
    let marker = buf.cell((x, y)).expect("the vehicle's cell");
    assert_eq!(marker.symbol(), "▲", "{text}");
    assert_eq!(marker.fg, theme.style(Role::Dim).fg.unwrap_or_default(), "{text}");
    assert!(!marker.modifier.contains(ratatui::style::Modifier::BOLD), "{text}");
    assert_eq!(
        buf.cell((x + 1, y)).map(|c| c.symbol()),
        Some(Theme::STALE_MARK),
        "{text}"
    );
    assert!(text.contains("?UAV stale"), "{text}");
    // The events list has the loss.
    assert!(text.contains("link LOST"), "{text}");

    // Heartbeats again (the clock back to the real one): regained, said in
    // the message line and the events list, and the marks go.
    ahead_ms.store(0, Ordering::SeqCst);
    let _beats = Heartbeats::start(&v);
    let t = Instant::now();
    sync(&mut rt, "heard again", |s| s.last_heartbeat.is_some_and(|h| h > t));
    let text = rt.screen_text();
    assert!(text.contains("link regained after"), "{text}");
    let after = number_after(&text, "regained after ").unwrap_or_else(|| panic!("{text}"));
    assert!(after >= 9.0, "regained after {after} s: {text}");
    assert!(!text.contains("position STALE"), "{text}");
    let buf = rt.render(w, h);
    assert_ne!(buf.cell((x + 1, y)).map(|c| c.symbol()), Some("?"), "{text}");
}
