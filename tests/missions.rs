//! The shipped missions load, their planning grids build at take-off with
//! flyable endpoints, and their hazards are what each mission is for.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::path::Path;

use wxplan::grid::PlanningGrid;
use wxplan::meteo::Infeasible;
use wxplan::mission::Mission;
use wxplan::world;

fn grid(file: &str) -> (Mission, PlanningGrid) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("missions").join(file);
    let m = Mission::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let source = world::open_weather(&m).unwrap_or_else(|e| panic!("{e}"));
    let product = source.product_at(m.route.takeoff);
    assert_eq!(source.valid_times()[product], m.route.takeoff);
    // Without exempt_endpoints this fails if an endpoint is blocked.
    assert!(!m.grid.exempt_endpoints);
    let g = PlanningGrid::from_source(&m, &*source, product).unwrap_or_else(|e| panic!("{file}: {e}"));
    (m, g)
}

/// Fractions of cells blocked by icing (C4, with or without C5), by
/// convection (C5, with or without C4), and blocked at all.
fn fractions(g: &PlanningGrid) -> (f64, f64, f64) {
    let n = g.cells.len() as f64;
    let count = |f: &dyn Fn(Option<Infeasible>) -> bool| g.cells.iter().filter(|c| f(c.blocked)).count() as f64 / n;
    let icing = count(&|b| matches!(b, Some(Infeasible::Icing | Infeasible::IcingAndConvection)));
    let conv = count(&|b| matches!(b, Some(Infeasible::Convection | Infeasible::IcingAndConvection)));
    let any = count(&|b| b.is_some());
    (icing, conv, any)
}

#[derive(PartialEq)]
struct Entry(f64, usize);
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0)
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Least flight time (h) and its length (km) from start to destination over
/// the move graph with the turn limit (states: cell and incoming move). The
/// edges already enforce C1, C4, C5 and a positive ground speed. It may be a
/// walk that visits a cell twice, so it proves a route exists, not the
/// optimum of the simple-path problem.
fn fastest(g: &PlanningGrid) -> Option<(f64, f64)> {
    let n = g.n_moves();
    let start_state = g.n_cells() * n;
    let mut best = vec![(f64::INFINITY, 0.0); start_state + 1];
    let mut heap = BinaryHeap::new();
    best[start_state] = (0.0, 0.0);
    heap.push(Entry(0.0, start_state));
    while let Some(Entry(t, s)) = heap.pop() {
        if t > best[s].0 {
            continue;
        }
        let (cell, m_in) = if s == start_state {
            (g.start, None)
        } else {
            (s / n, Some(s % n))
        };
        if cell == g.dest {
            return Some(best[s]);
        }
        for m in 0..n {
            let Some(e) = g.edge(cell, m) else { continue };
            if !g.turn_ok(m_in, m) {
                continue;
            }
            let next = e.to as usize * n + m;
            let cand = (t + e.time_h, best[s].1 + e.dist_km);
            if cand.0 < best[next].0 {
                best[next] = cand;
                heap.push(Entry(cand.0, next));
            }
        }
    }
    None
}

/// Whether the straight line (in grid coordinates) from start to destination
/// crosses a blocked cell.
fn direct_line_blocked(g: &PlanningGrid) -> bool {
    let ((r0, c0), (r1, c1)) = (g.rc(g.start), g.rc(g.dest));
    let steps = 4 * (g.rows + g.cols);
    (0..=steps).any(|i| {
        let f = i as f64 / steps as f64;
        let r = (r0 as f64 + f * (r1 as f64 - r0 as f64)).round() as usize;
        let c = (c0 as f64 + f * (c1 as f64 - c0 as f64)).round() as usize;
        g.cells[r * g.cols + c].blocked.is_some()
    })
}

#[test]
fn paper_scenarios_have_some_icing_but_no_wall() {
    for file in ["kmg-dlc.toml", "jgn-foc.toml"] {
        let (m, g) = grid(file);
        assert_eq!(m.route.altitude_m, 6000.0);
        assert_eq!((m.iiwd.n_iwd, m.iiwd.i_max, m.uav.airspeed_kmh), (50, 500, 120.0));
        assert_eq!(m.grid.resolution_deg, 0.25);
        let (icing, conv, any) = fractions(&g);
        println!(
            "{file}: {} x {} cells at 6000 m, blocked {:.1} % (icing {:.1} %, convection {:.2} %), seed {}",
            g.rows,
            g.cols,
            100.0 * any,
            100.0 * icing,
            100.0 * conv,
            m.weather.seed
        );
        assert!(icing > 0.005, "{file}: icing in {icing}");
        assert!(any < 0.30, "{file}: {any} of the cells blocked");
        let (t, d) = fastest(&g).unwrap_or_else(|| panic!("{file}: no route"));
        println!("{file}: fastest turn-limited route {t:.1} h, {d:.0} km");
        assert!(d <= m.uav.l_max_km);
    }
}

#[test]
fn classroom_shows_icing_and_convection_in_the_way() {
    let (m, g) = grid("classroom.toml");
    assert!(
        (20..=24).contains(&g.rows) && (28..=34).contains(&g.cols),
        "{} x {}",
        g.rows,
        g.cols
    );
    let (icing, conv, any) = fractions(&g);
    println!(
        "classroom: {} x {} cells at {} m, blocked {:.1} % (icing {:.1} %, convection {:.1} %)",
        g.rows,
        g.cols,
        m.route.altitude_m,
        100.0 * any,
        100.0 * icing,
        100.0 * conv
    );
    assert!(icing > 0.03 && conv > 0.03, "icing {icing}, convection {conv}");
    assert!(any < 0.5);
    assert!(direct_line_blocked(&g), "the direct line must be blocked");
    let (t, d) = fastest(&g).expect("a route round the hazards");
    let direct = wxplan::grid::haversine_km(m.route.start.lat, m.route.start.lon, m.route.dest.lat, m.route.dest.lon);
    println!("classroom: fastest turn-limited route {t:.1} h, {d:.0} km (direct {direct:.0} km)");
    assert!(d <= m.uav.l_max_km && d > direct);
    assert!(m.iiwd.n_iwd * m.iiwd.i_max <= 5000);
}
