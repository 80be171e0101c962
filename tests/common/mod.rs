//! Test fixtures for the console: a hand-made grid with icing, convection,
//! no-data cells and a westerly jet; a world that serves it; and two planners
//! that exist only in tests: `Walk`, which reports a greedy path for the
//! first half of its iterations and the exact minimum-time path after, and
//! `Exact`, a label-setting search over (cell, incoming move) used as the
//! optimum. Both honour the grid's edges and turn table, so a hazard the
//! operator adds is avoided, and both report through the Planner trait only.
#![allow(dead_code)]

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::Arc;

use chrono::{DateTime, Duration, Utc};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use wxplan::app::config::Config;
use wxplan::grid::{Cell, GridParams, PlanningGrid};
use wxplan::meteo::{Infeasible, RiskReading, WindModel};
use wxplan::mission::Mission;
use wxplan::planner::{Algorithm, Fates, Found, Outcome, Planner, Progress, RunCtl, Status};
use wxplan::tui::{self, Engine, PlannerFactory, Prepared, Runtime, World};
use wxplan::ui::{self, MapGeom, Theme};
use wxplan::world::WorldError;

pub fn t0() -> DateTime<Utc> {
    DateTime::parse_from_rfc3339("2020-05-26T00:00:00Z")
        .map(|t| t.with_timezone(&Utc))
        .unwrap_or_default()
}

/// A rows x cols grid at 0.5 degrees from (25N, 100E): clear, cold, dry air
/// with an icing blob (blocked core, lighter ring), a convective patch
/// (DoR 3 core, DoR 1-2 ring), a no-data corner and a westerly wind that
/// strengthens northward. `shift` moves the weather east by that many
/// columns (the next forecast product).
pub fn fixture_grid(rows: usize, cols: usize, shift: usize) -> PlanningGrid {
    let lat: Vec<f64> = (0..rows).map(|r| 25.0 + 0.5 * r as f64).collect();
    let lon: Vec<f64> = (0..cols).map(|c| 100.0 + 0.5 * c as f64).collect();
    let (ir, ic) = (rows as f64 * 0.5, cols as f64 * 0.4 + shift as f64);
    let (cr, cc) = (rows as f64 * 0.25, cols as f64 * 0.7 + shift as f64);
    let mut cells = Vec::with_capacity(rows * cols);
    for r in 0..rows {
        for c in 0..cols {
            if r == rows - 1 && c == cols - 1 {
                cells.push(Cell::no_data(Infeasible::NoData));
                continue;
            }
            let (rf, cf) = (r as f64, c as f64);
            let di = ((rf - ir).powi(2) + (cf - ic).powi(2)).sqrt();
            let dc = ((rf - cr).powi(2) + (cf - cc).powi(2)).sqrt();
            // T = -7 C makes the second factor of Ic exactly 1: Ic = 2 (RH - 50).
            let (t_c, rh) = if di <= 2.5 {
                (-7.0, 95.0)
            } else if di <= 4.0 {
                (-7.0, 62.0)
            } else {
                (-20.0, 40.0)
            };
            let ri = if dc <= 1.5 {
                -1.5
            } else if dc <= 2.5 {
                -0.5
            } else if dc <= 3.5 {
                0.2
            } else {
                5.0
            };
            let u = 8.0 + 1.2 * rf;
            let v = 4.0 * (cf / 4.0).sin();
            cells.push(Cell::from_fields(t_c, rh, u, v, 470.0, ri, RiskReading::Fraction));
        }
    }
    let params = GridParams {
        altitude_m: 6000.0,
        valid_time: t0(),
        airspeed_kmh: 120.0,
        p_min_km: 10.0,
        phi_max_deg: 45.0,
        l_max_km: 6000.0,
        moves: 8,
        exempt_endpoints: false,
        wind_model: WindModel::Paper,
        risk_reading: RiskReading::Fraction,
    };
    let start = (rows / 10, cols / 15);
    let dest = (rows - 1 - rows / 10, cols - 1 - cols / 10);
    match PlanningGrid::new(lat, lon, cells, params, start, dest) {
        Ok(g) => g,
        Err(e) => panic!("fixture grid: {e}"),
    }
}

/// Serves the fixture: one grid per forecast product (the weather drifts
/// east), the same at every altitude.
pub struct FixtureWorld {
    pub grids: Vec<Arc<PlanningGrid>>,
}

impl FixtureWorld {
    pub fn new(rows: usize, cols: usize) -> FixtureWorld {
        FixtureWorld {
            grids: (0..3).map(|p| Arc::new(fixture_grid(rows, cols, p))).collect(),
        }
    }
}

impl World for FixtureWorld {
    fn valid_times(&self) -> Vec<DateTime<Utc>> {
        (0..self.grids.len())
            .map(|i| t0() + Duration::hours(3 * i as i64))
            .collect()
    }

    fn weather_grid(&self, product: usize, _altitude_m: f64) -> Result<Arc<PlanningGrid>, WorldError> {
        self.grids.get(product).cloned().ok_or(WorldError::NoProduct {
            product,
            count: self.grids.len(),
        })
    }
}

#[derive(PartialEq)]
struct Entry(f64, usize);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

/// The minimum-time path over (cell, incoming move) states.
pub fn exact_path(grid: &PlanningGrid) -> Option<Vec<usize>> {
    let n = grid.n_moves();
    let states = grid.n_cells() * (n + 1);
    let mut dist = vec![f64::INFINITY; states];
    let mut prev = vec![usize::MAX; states];
    let s0 = grid.start * (n + 1) + n;
    dist[s0] = 0.0;
    let mut heap = BinaryHeap::from([Entry(0.0, s0)]);
    while let Some(Entry(d, s)) = heap.pop() {
        if d > dist[s] {
            continue;
        }
        let (cell, m_in) = (s / (n + 1), s % (n + 1));
        if cell == grid.dest {
            let mut path = vec![cell];
            let mut cur = s;
            while prev[cur] != usize::MAX {
                cur = prev[cur];
                path.push(cur / (n + 1));
            }
            path.reverse();
            return Some(path);
        }
        for m in 0..n {
            if !grid.turn_ok((m_in < n).then_some(m_in), m) {
                continue;
            }
            if let Some(e) = grid.edge(cell, m) {
                let ns = e.to as usize * (n + 1) + m;
                let nd = d + e.time_h;
                if nd < dist[ns] {
                    dist[ns] = nd;
                    prev[ns] = s;
                    heap.push(Entry(nd, ns));
                }
            }
        }
    }
    None
}

/// A straight-ish walk: each step the allowed move that gets closest to
/// the destination, never revisiting a cell.
pub fn greedy_path(grid: &PlanningGrid) -> Option<Vec<usize>> {
    let mut path = vec![grid.start];
    let mut seen = vec![false; grid.n_cells()];
    seen[grid.start] = true;
    let mut m_in = None;
    while *path.last()? != grid.dest {
        let cur = *path.last()?;
        let next = (0..grid.n_moves())
            .filter(|&m| grid.turn_ok(m_in, m))
            .filter_map(|m| grid.edge(cur, m).map(|e| (m, e.to as usize)))
            .filter(|&(_, to)| !seen[to])
            .min_by(|a, b| grid.dist_to_dest(a.1).total_cmp(&grid.dist_to_dest(b.1)))?;
        seen[next.1] = true;
        path.push(next.1);
        m_in = Some(next.0);
        if path.len() > grid.n_cells() {
            return None;
        }
    }
    Some(path)
}

fn found(grid: &PlanningGrid, path: Vec<usize>, iteration: usize) -> Found {
    Found {
        timing: None,
        eval: grid.evaluate(&path),
        path,
        iteration,
    }
}

/// Test-only iterative planner (see the module doc).
pub struct Walk {
    pub iterations: usize,
}

impl Planner for Walk {
    fn name(&self) -> &'static str {
        "iiwd"
    }

    fn plan(&mut self, grid: &PlanningGrid, _seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let greedy = greedy_path(grid).map(|p| found(grid, p, 1));
        let exact = exact_path(grid);
        let n = grid.n_moves();
        let mut soil = vec![1000.0; grid.n_cells() * n];
        let mut best: Option<Found> = None;
        let mut done = 0;
        for it in 1..=self.iterations {
            if ctl.cancelled() {
                break;
            }
            let this = if it * 2 <= self.iterations {
                greedy.clone()
            } else {
                exact.clone().map(|p| found(grid, p, it))
            };
            if let Some(f) = &this {
                for w in f.path.windows(2) {
                    if let Some(m) = grid.move_between(w[0], w[1]) {
                        soil[w[0] * n + m] -= 40.0;
                    }
                }
                let better = best
                    .as_ref()
                    .is_none_or(|b| f.eval.metrics.flight_time_h < b.eval.metrics.flight_time_h);
                if better {
                    best = Some(f.clone());
                }
            }
            done = it;
            ctl.report(&Progress {
                iteration: it,
                total: self.iterations,
                best: best.as_ref(),
                iteration_best: this.as_ref(),
                fates: Fates {
                    arrived: 7,
                    dead_end: 2,
                    revisit: 1,
                    ..Fates::default()
                },
                distinct: 3,
                soil: Some(&soil),
                visits: None,
            });
        }
        Outcome {
            algorithm: "iiwd",
            variant: "test walk".into(),
            status: if ctl.cancelled() {
                Status::Cancelled
            } else if best.is_some() {
                Status::Done
            } else {
                Status::NoFeasiblePath
            },
            best,
            iterations: done,
            last_fates: Fates::default(),
            work: 0,
            proven_optimal: false,
        }
    }
}

/// Test-only exact planner.
pub struct Exact;

impl Planner for Exact {
    fn name(&self) -> &'static str {
        "optimal"
    }

    fn plan(&mut self, grid: &PlanningGrid, _seed: u64, _ctl: &mut RunCtl<'_>) -> Outcome {
        let best = exact_path(grid).map(|p| found(grid, p, 0));
        Outcome {
            algorithm: "optimal",
            variant: "test exact".into(),
            status: if best.is_some() {
                Status::Done
            } else {
                Status::NoFeasiblePath
            },
            proven_optimal: best.is_some(),
            best,
            iterations: 0,
            last_fates: Fates::default(),
            work: 0,
        }
    }
}

pub fn test_planners(iterations: usize) -> PlannerFactory {
    Arc::new(move |a: Algorithm| -> Box<dyn Planner> {
        match a {
            Algorithm::Optimal => Box::new(Exact),
            _ => Box::new(Walk { iterations }),
        }
    })
}

pub const FIXTURE_MISSION: &str = "name = \"fixture\"\n[iiwd]\ni_max = 20\n";

/// A scripted runtime on `mission` with its real weather and planners
/// (seed 1, colour glyphs).
pub fn mission_runtime(mission: Mission, size: (u16, u16)) -> Runtime {
    let engine = match Engine::for_mission(&mission) {
        Ok(e) => e,
        Err(e) => panic!("{e:#}"),
    };
    let config = Config::default();
    let p = Prepared {
        mission,
        settings: config.settings.clone(),
        config,
        theme: Theme {
            ascii: false,
            color: true,
            light: false,
        },
        seed: 1,
    };
    tui::runtime(&p, engine, size, true)
}

/// A scripted runtime on the fixture.
pub fn fixture_runtime(rows: usize, cols: usize, size: (u16, u16), ascii: bool) -> Runtime {
    fixture_runtime_with(rows, cols, size, ascii, test_planners(20))
}

/// A scripted runtime on the fixture with other planners.
pub fn fixture_runtime_with(
    rows: usize,
    cols: usize,
    size: (u16, u16),
    ascii: bool,
    planners: PlannerFactory,
) -> Runtime {
    let mission = match Mission::parse(FIXTURE_MISSION, "fixture.toml") {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    let config = Config::default();
    let p = Prepared {
        mission,
        settings: config.settings.clone(),
        config,
        theme: Theme {
            ascii,
            color: true,
            light: false,
        },
        seed: 7,
    };
    let engine = Engine {
        world: Arc::new(FixtureWorld::new(rows, cols)),
        planners,
    };
    tui::runtime(&p, engine, size, true)
}

/// Runs script text on a runtime; returns the screens it printed and the
/// final one.
pub fn run_script(rt: &mut Runtime, text: &str) -> String {
    let script = match tui::script::Script::parse(text, "test.keys") {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let mut out = Vec::new();
    let mut err = Vec::new();
    // No test may depend on the machine's speed: an hour is no bound.
    let hour = std::time::Duration::from_secs(3600);
    if let Err(e) = tui::script::run(rt, &script, "test.keys", hour, &mut out, &mut err) {
        panic!("{e}");
    }
    let err = String::from_utf8_lossy(&err);
    assert!(err.is_empty(), "script warnings: {err}");
    String::from_utf8_lossy(&out).into_owned()
}

/// Checks that the path glyphs on the map are exactly on the cells of the
/// path the planner reported: every block holding a path cell (other than
/// start and destination) shows a path glyph, and no other block does.
pub fn assert_path_glyphs(rt: &Runtime, w: u16, h: u16) -> usize {
    let app = &rt.app;
    let grid = app.grid.as_deref().expect("a grid");
    let empty = Vec::new();
    let path = app.run.best.as_ref().map_or(&empty, |b| &b.path);
    let area = Rect::new(0, 0, w, h);
    let mut buf = Buffer::empty(area);
    let geom = ui::draw(app, &rt.keymap, &rt.theme, area, &mut buf).expect("a map");
    let panes = ui::layout(app, area);
    assert_eq!(
        Some(geom),
        MapGeom::fit(grid.rows, grid.cols, ui::map_area(app, &rt.theme, panes.map))
    );
    let g = rt.theme.glyphs();
    let path_glyphs = [g.path, g.both];
    let mut on_path = vec![false; grid.n_cells()];
    for &i in path {
        on_path[i] = true;
    }
    let mut checked = 0;
    for by in 0..geom.disp_rows {
        for bx in 0..geom.disp_cols {
            let cells: Vec<_> = geom.cells_of(bx, by).collect();
            let idx = |(r, c): (usize, usize)| r * grid.cols + c;
            let endpoint = cells.iter().any(|&rc| idx(rc) == grid.start || idx(rc) == grid.dest);
            let want = cells.iter().any(|&rc| on_path[idx(rc)]);
            let (r, c) = cells[0];
            let (x, y) = geom.screen_pos(r, c);
            let sym = buf[(x, y)].symbol();
            if endpoint {
                assert!(
                    sym == g.start || sym == g.dest,
                    "block ({bx},{by}) holds an endpoint, shows {sym:?}"
                );
                continue;
            }
            assert_eq!(
                path_glyphs.contains(&sym),
                want,
                "block ({bx},{by}) at ({x},{y}) shows {sym:?}; on the path: {want}"
            );
            checked += usize::from(want);
        }
    }
    checked
}
