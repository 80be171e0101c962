//! Bounded work: every planner count stops at its documented maximum, a run
//! estimated above the memory budget is refused in one line with exit
//! status 2, and the estimates bound what the planners really allocate
//! (counted by this test binary's allocator, per thread).

mod cli;

use cli::wxplan;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};

mod common;

use common::{mission_runtime, run_script};

use wxplan::mission::Mission;
use wxplan::planner::limits::{self, COUNT_MAXIMA, Shape};
use wxplan::planner::{Algorithm, run};
use wxplan::report::Setup;

/// The system allocator, counting each thread's bytes in use and their peak.
struct Counting;

thread_local! {
    static IN_USE: Cell<i64> = const { Cell::new(0) };
    static PEAK: Cell<i64> = const { Cell::new(0) };
}

fn count(delta: i64) {
    let _ = IN_USE.try_with(|n| {
        let v = n.get() + delta;
        n.set(v);
        let _ = PEAK.try_with(|p| p.set(p.get().max(v)));
    });
}

// SAFETY: every call is passed to the system allocator unchanged; the
// counters are const-initialised thread-locals without destructors, so
// counting allocates nothing.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as the caller's contract for `GlobalAlloc::alloc`.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            count(layout.size() as i64);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as the caller's contract for `GlobalAlloc::alloc_zeroed`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            count(layout.size() as i64);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` was allocated by this allocator with `layout`.
        unsafe { System.dealloc(ptr, layout) };
        count(-(layout.size() as i64));
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as the caller's contract for `GlobalAlloc::realloc`.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            count(new_size as i64 - layout.size() as i64);
        }
        p
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// The peak bytes `f` allocates on this thread beyond what was in use.
fn peak_of<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let start = IN_USE.with(Cell::get);
    PEAK.with(|p| p.set(start));
    let out = f();
    let peak = PEAK.with(Cell::get) - start;
    (out, peak.max(0) as u64)
}

fn mission_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("missions")
}

fn setup(name: &str) -> Setup {
    Setup::load(&mission_dir().join(name)).unwrap_or_else(|e| panic!("{e:#}"))
}

#[test]
fn every_count_stops_at_its_maximum_and_says_which() {
    let section_key = |field: &str| {
        let (section, key) = field.split_once('.').expect("section.key");
        (section.to_string(), key.to_string())
    };
    for (field, max) in COUNT_MAXIMA {
        let (section, key) = section_key(field);
        let at_max = format!("[{section}]\n{key} = {max}\n");
        let m = Mission::parse(&at_max, "m.toml").unwrap_or_else(|e| panic!("{field} = {max}: {e}"));
        assert!(m.planner_counts().contains(&(field, max)), "{field}");
        let above = format!("[{section}]\n{key} = {}\n", max + 1);
        let err = Mission::parse(&above, "m.toml").expect_err(field).to_string();
        assert_eq!(err, format!("m.toml: {field}: expected at most {max}, got {}", max + 1));
    }
    // And every count of the mission has a maximum.
    for (field, _) in Mission::default().planner_counts() {
        assert!(limits::count_max(field).is_some(), "{field} has no maximum");
    }
}

#[test]
fn the_memory_budget_is_a_number_of_mib_in_range() {
    assert_eq!(Mission::default().limits.memory_mb, 2048);
    let m = Mission::parse("[limits]\nmemory_mb = 64\n", "m.toml").expect("valid");
    assert_eq!(limits::budget_bytes(&m), 64 << 20);
    for bad in ["0", "1048577"] {
        let err = Mission::parse(&format!("[limits]\nmemory_mb = {bad}\n"), "m.toml")
            .expect_err(bad)
            .to_string();
        assert!(
            err.starts_with("m.toml: limits.memory_mb: expected a budget of 1..1048576 MiB"),
            "{err}"
        );
    }
    let err = Mission::parse("[limits]\nmemory = 3\n", "m.toml")
        .expect_err("unknown")
        .to_string();
    assert!(err.starts_with("m.toml:2:") && err.contains("memory"), "{err}");
}

/// A copy of a shipped mission with `extra` appended, in a fresh folder.
fn mission_with(name: &str, extra: &str, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("wxplan-limits-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let text = std::fs::read_to_string(mission_dir().join(name)).expect("mission");
    let path = dir.join(name);
    std::fs::write(&path, format!("{text}\n{extra}")).expect("write mission");
    path
}

#[test]
fn plan_and_compare_refuse_a_run_above_the_budget_in_one_line() {
    // 2 MiB: the planning grid (about 2 MiB, counted first since the budget
    // covers it too) fits, no planner's run on top of it does.
    let path = mission_with("kmg-dlc.toml", "[limits]\nmemory_mb = 2\n", "refuse");
    let p = path.to_string_lossy().into_owned();
    for algo in ["iiwd", "optimal", "aco", "ga", "qlearn"] {
        let (code, out, err) = wxplan(&["plan", &p, "--algo", algo, "--json"]);
        assert_eq!(code, 2, "{algo}: {err}");
        assert!(out.is_empty(), "{algo}: {out}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&format!("wxplan: {p}: plan --algo {algo} would need about ")),
            "{err}"
        );
        assert!(
            err.contains("above the limit of 2 MiB ([limits] memory_mb = 2)"),
            "{err}"
        );
    }
    let (code, _, err) = wxplan(&["compare", &p, "--runs", "1", "--threads", "2"]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("compare on 2 worker threads would need about"), "{err}");
    // The same mission within its budget plans.
    let ok = mission_with("kmg-dlc.toml", "[limits]\nmemory_mb = 64\n", "accept");
    let (code, out, err) = wxplan(&["plan", &ok.to_string_lossy(), "--algo", "ga", "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"feasible\": true"), "{out}");
    for d in [path, ok] {
        if let Some(dir) = d.parent() {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}

#[test]
fn the_estimates_bound_what_each_planner_allocates() {
    for name in ["kmg-dlc.toml", "classroom.toml"] {
        let s = setup(name);
        let mut m = s.mission.clone();
        // Memory does not depend on the number of iterations.
        m.iiwd.i_max = 3;
        m.aco.iterations = 3;
        m.ga.generations = 3;
        m.qlearn.episodes = 2000;
        m.qlearn.batch = 1000;
        let shape = Shape::of(&s.grid);
        for algo in Algorithm::ALL {
            let est = limits::estimate(algo, &m, shape);
            let (out, peak) = peak_of(|| run(algo.planner(&m).as_mut(), &s.grid, 1));
            drop(out);
            println!(
                "{name} {}: measured {peak} B ({:.0} B/cell), estimated {} B ({:.0} B/cell)",
                algo.name(),
                peak as f64 / shape.cells as f64,
                est.peak,
                est.peak as f64 / shape.cells as f64
            );
            assert!(peak <= est.peak, "{name} {}: {peak} > {}", algo.name(), est.peak);
        }
    }
}

#[test]
fn at_the_grid_cap_the_default_budget_admits_every_planner_with_eight_moves() {
    let m = Mission::default();
    let shape = Shape {
        cells: 2000 * 2000,
        moves: 8,
        rows: 2000,
        cols: 2000,
        depth_max: 8001,
        turn_pairs: 24,
    };
    for algo in Algorithm::ALL {
        let e = limits::estimate(algo, &m, shape);
        assert!(e.peak <= limits::budget_bytes(&m), "{}: {} bytes", algo.name(), e.peak);
    }
    // With 16 moves the exact search's worst case is over it.
    let wide = Shape {
        moves: 16,
        turn_pairs: 48,
        ..shape
    };
    assert!(limits::estimate(Algorithm::Optimal, &m, wide).peak > limits::budget_bytes(&m));
}

/// A mission on evolving weather, over `levels` when given.
fn evolving(mut m: Mission, levels: Option<Vec<f64>>) -> Mission {
    m.planning.weather = wxplan::evolve::WeatherMode::Evolving;
    m.route.levels_m = levels;
    m
}

#[test]
fn the_4d_estimate_bounds_what_the_time_dependent_planners_allocate() {
    for (name, levels) in [
        ("classroom.toml", None),
        ("classroom.toml", Some(vec![4500.0, 6000.0, 7500.0])),
        ("kmg-dlc.toml", Some(vec![5250.0, 6000.0, 6750.0])),
    ] {
        let s = setup(name);
        let mut m = evolving(s.mission.clone(), levels.clone());
        m.iiwd.i_max = 3;
        let source = wxplan::world::open_weather(&m).unwrap_or_else(|e| panic!("{e:#}"));
        let products = wxplan::evolve::build::products(&m, source.valid_times()).unwrap_or_else(|e| panic!("{e}"));
        let shape = limits::Shape4::of(&m, &s.grid, products.len());
        drop(source);
        m.aco.iterations = 3;
        m.ga.generations = 3;
        for algo in [
            Algorithm::Optimal,
            Algorithm::Iiwd,
            Algorithm::IiwdPaper,
            Algorithm::Aco,
            Algorithm::Ga,
        ] {
            let est = limits::plan4_bytes(algo, &m, shape);
            // Each planner opens the weather and builds every grid itself.
            let (out, peak) = peak_of(|| run(algo.planner(&m).as_mut(), &s.grid, 1));
            assert!(
                out.best.is_some() || algo != Algorithm::Optimal,
                "{name}: {}",
                out.variant
            );
            drop(out);
            println!(
                "{name} {levels:?} {}: measured {peak} B, estimated {est} B ({} products)",
                algo.name(),
                products.len()
            );
            assert!(peak <= est, "{name} {levels:?} {}: {peak} > {est}", algo.name());
        }
    }
}

#[test]
fn a_big_level_mission_is_refused_before_it_plans_in_one_line() {
    // KMG-DLC over five levels at 0.1 degree: within the default budget on
    // the 2D estimate (the grid at take-off), far above it on the 4D one.
    let extra = "[planning]\nweather = \"evolving\"\n";
    let text = std::fs::read_to_string(mission_dir().join("kmg-dlc.toml")).expect("mission");
    let text = text
        .replace(
            "takeoff = 2020-05-26T00:00:00Z",
            "takeoff = 2020-05-26T00:00:00Z\nlevels_m = [4500.0, 5250.0, 6000.0, 6750.0, 7500.0]",
        )
        .replace("resolution_deg = 0.25", "resolution_deg = 0.1");
    let dir = std::env::temp_dir().join(format!("wxplan-limits-levels-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("kmg-dlc-levels.toml");
    std::fs::write(&path, format!("{text}\n{extra}")).expect("write mission");
    let p = path.to_string_lossy().into_owned();
    let s = Setup::load(&path).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(limits::check_plan(Algorithm::Optimal, &s.mission, &s.grid).is_ok());
    let products = wxplan::evolve::build::products(&s.mission, s.source.valid_times()).expect("products");
    let shape = limits::Shape4::of(&s.mission, &s.grid, products.len());
    assert_eq!((shape.levels, shape.changes), (5, 5));
    let est = limits::plan4_bytes(Algorithm::Optimal, &s.mission, shape);
    assert!(est > limits::budget_bytes(&s.mission), "{est}");
    for algo in ["optimal", "iiwd"] {
        let (code, out, err) = wxplan(&["plan", &p, "--algo", algo, "--json"]);
        assert_eq!(code, 2, "{algo}: {err}");
        assert!(out.is_empty(), "{algo}: {out}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&format!(
                "wxplan: {p}: plan --algo {algo} over 5 level(s) and {} product(s) would need about ",
                products.len()
            )),
            "{err}"
        );
        assert!(
            err.contains("above the limit of 2.00 GiB ([limits] memory_mb = 2048)"),
            "{err}"
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// The console refuses what `plan` and `compare` refuse: above the budget
/// the run, the optimum beside it and the `c` comparison fail before they
/// allocate, each with the one-line message naming the mission file and
/// the limit (the run's on screen); within the budget the same mission
/// plans. Frozen weather (the 2D estimate) and evolving weather (the
/// time-dependent graph's).
#[test]
fn the_console_refuses_what_plan_refuses() {
    use wxplan::app::RunState;
    use wxplan::app::compare::CompareState;
    const EVOLVING: &str = "[planning]\nweather = \"evolving\"\n";
    for (weather, products) in [
        ("", "the iiwd run needs about"),
        (EVOLVING, "the iiwd run over 1 level(s) and "),
    ] {
        let path = mission_with(
            "kmg-dlc.toml",
            &format!("{weather}[limits]\nmemory_mb = 2\n"),
            "console",
        );
        let p = path.to_string_lossy().into_owned();
        let mut rt = mission_runtime(Mission::load(&path).unwrap_or_else(|e| panic!("{e}")), (120, 40));
        let text = run_script(&mut rt, "wait-done\nc\nwait-done\n");
        let RunState::Failed(m) = &rt.app.run.state else {
            panic!("{weather}: the run was not refused: {:?}", rt.app.run.state);
        };
        assert!(m.starts_with(products), "{m}");
        assert!(
            m.contains(&format!("of memory, over [limits] memory_mb = 2 of {p}; raise it")),
            "{m}"
        );
        assert!(
            rt.app.run.best.is_none() && rt.app.run.iteration == 0,
            "{weather}: it ran"
        );
        assert!(text.contains("error: "), "{text}");
        let wxplan::app::OptimumState::Failed(m) = &rt.app.optimum.state else {
            panic!("{weather}: the optimum was not refused: {:?}", rt.app.optimum.state);
        };
        assert!(m.contains("the optimal run") && m.contains("memory_mb = 2"), "{m}");
        let CompareState::Failed(m) = &rt.app.compare.state else {
            panic!("{weather}: the comparison was not refused: {:?}", rt.app.compare.state);
        };
        assert!(
            m.contains("worker threads needs about") && m.contains("memory_mb = 2"),
            "{m}"
        );
        let _ = std::fs::remove_dir_all(path.parent().expect("a folder"));
        // Within the budget the same mission plans.
        let ok = mission_with(
            "kmg-dlc.toml",
            &format!("{weather}[limits]\nmemory_mb = 2048\n"),
            "console-ok",
        );
        let mut rt = mission_runtime(Mission::load(&ok).unwrap_or_else(|e| panic!("{e}")), (120, 40));
        run_script(&mut rt, "wait-done\n");
        assert!(
            matches!(rt.app.run.state, RunState::Done(_)) && rt.app.run.best.is_some(),
            "{weather}: {:?}",
            rt.app.run.state
        );
        let _ = std::fs::remove_dir_all(ok.parent().expect("a folder"));
    }
}

/// On evolving weather `compare` runs the planners on the time-dependent
/// graph, and is estimated as `plan` estimates them there: a budget that
/// holds the 2D runs many times over but not two 4D runs at once refuses
/// it.
#[test]
fn compare_on_evolving_weather_is_estimated_on_the_time_dependent_graph() {
    let path = mission_with(
        "kmg-dlc.toml",
        "[planning]\nweather = \"evolving\"\n[limits]\nmemory_mb = 400\n",
        "compare4",
    );
    let s = Setup::load(&path).unwrap_or_else(|e| panic!("{e:#}"));
    let products = wxplan::evolve::build::product_count(&s.mission, s.source.valid_times());
    assert!(products > 1, "{products}");
    let algos = [Algorithm::Iiwd, Algorithm::Aco, Algorithm::Ga];
    let shape = limits::Shape4::of(&s.mission, &s.grid, products);
    let mut four: Vec<u64> = algos
        .iter()
        .chain([&Algorithm::Optimal])
        .map(|&a| limits::plan4_bytes(a, &s.mission, shape))
        .collect();
    four.sort_unstable_by(|a, b| b.cmp(a));
    let need = limits::compare_bytes(&algos, 2, &s.mission, &s.grid, products);
    assert_eq!(need, four[0] + four[1]);
    // The 2D figure fits the budget; the 4D one does not, and one run does.
    assert!(limits::compare_bytes(&algos, 2, &s.mission, &s.grid, 1) < need);
    let budget = limits::budget_bytes(&s.mission);
    assert!(four[0] < budget && need > budget, "{four:?} {need} {budget}");
    let p = path.to_string_lossy().into_owned();
    let (code, out, err) = wxplan(&["compare", &p, "--runs", "1", "--threads", "2", "--algos", "iiwd,aco,ga"]);
    assert_eq!(code, 2, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("compare on 2 worker threads would need about"), "{err}");
    let _ = std::fs::remove_dir_all(path.parent().expect("a folder"));
}
