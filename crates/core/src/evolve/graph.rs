//! The time-dependent planning graph: forecast products in time, flight
//! levels, and the exact travel time of a move at a departure time.
//!
//! A [`TimeGraph`] holds, for products k = 0..P with valid times T_k (hours
//! after take-off, increasing) and levels l = 0..L, what the planning grids
//! of those products say: per directed move the ground speed at its source
//! cell, per cell whether it may be flown and its risk degree. Between two
//! products the wind is linear in time, component-wise, so the ground speed
//! of a move (formula 12, linear in u and v) is linear in t within each
//! interval; the graph interpolates the products' ground speeds, which is
//! the same thing for the paper's wind model (for the exact wind triangle it
//! is a linear reading of the speed between products, not of the wind).
//!
//! - **Travel.** A move departing at t takes the time that integrating its
//!   ground speed over its length gives, interval by interval: within an
//!   interval of slope s, start speed g0 and distance left r the rest takes
//!   dt = 2r / (g0 + sqrt(g0^2 + 2 s r)); otherwise the interval's mean speed
//!   times its length is flown and the next interval goes on. A later
//!   departure never arrives earlier (FIFO). A move whose ground speed is
//!   not positive at some time of its flight is not a move at that departure
//!   time. A move that also changes level takes the longer of that time and
//!   the climb time |dh| / climb rate.
//! - **Windows.** A cell is free over [t1, t2] when it is free (C4, C5, data,
//!   hazards) in every product from the last one at or before t1 to the first
//!   one at or after t2; a move needs both its cells free, at both its
//!   levels, over its own interval.
//! - **Horizon.** No extrapolation: a flight must end by the last product.
//!   Frozen weather is the one product held for all time (`hold_last`).
//! - **Risk.** The risk degree of a point is the risk interpolated linearly
//!   at its arrival time (a metric only; it is not optimised).
//!
//! The exact optimum ([`crate::evolve::optimal4d`]) also needs a relaxation
//! whose arrival functions are non-decreasing: [`TimeGraph::earliest`] is the
//! earliest arrival over departures at or after t (waiting allowed).

use chrono::{DateTime, Utc};

use crate::grid::{PlanningGrid, haversine_km, heading};
use crate::meteo::{self, Infeasible};

/// Whether `x` is a number above zero (NaN is not).
#[inline]
pub(crate) fn positive(x: f64) -> bool {
    x > 0.0
}

/// No such move (off the grid).
const NO_CELL: u32 = u32::MAX;
/// Speeds this close to zero count as zero at a relaxed departure (a root of
/// the linear speed computed with rounding).
const ROOT_SLACK_KMH: f64 = 1e-9;

/// What a graph is built with, besides the grids.
#[derive(Debug, Clone, PartialEq)]
pub struct GraphSpec {
    /// Valid times of the products, hours after take-off, increasing.
    pub times_h: Vec<f64>,
    /// The weather source's index of each product.
    pub products: Vec<usize>,
    /// The valid time of each product.
    pub valid_times: Vec<DateTime<Utc>>,
    /// Frozen weather: the (single) last product holds for all time.
    pub hold_last: bool,
    /// Flight levels (m), increasing; one level for level flight.
    pub levels_m: Vec<f64>,
    /// Index of the level the flight starts at.
    pub start_level: usize,
    /// Climb and descent rate (m/s).
    pub climb_rate_ms: f64,
    /// Most level changes a path may make.
    pub max_changes: usize,
    /// Departure time of the flight, hours after take-off.
    pub depart_h: f64,
}

/// Why a graph could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraphError {
    #[error("{0}")]
    Invalid(String),
}

/// The time-dependent graph over products and levels.
#[derive(Debug, Clone)]
pub struct TimeGraph {
    pub rows: usize,
    pub cols: usize,
    pub n_moves: usize,
    /// The move set as (drow, dcol).
    pub moves: Vec<(i32, i32)>,
    pub start: usize,
    pub dest: usize,
    pub lat: Vec<f64>,
    pub lon: Vec<f64>,
    pub spec: GraphSpec,
    pub p_min_km: f64,
    pub l_max_km: f64,
    /// Hours per metre of level change.
    climb_h_per_m: f64,
    n_products: usize,
    n_levels: usize,
    /// [cell * n + m]: the cell reached, or NO_CELL.
    to: Vec<u32>,
    /// [cell * n + m]: great-circle length (km).
    dist: Vec<f64>,
    /// [(m_in or n) * n + m]: the turn limit C2.
    turn: Vec<bool>,
    /// [((l * cells + cell) * n + m) * P + k]: ground speed (km/h), NaN
    /// where the source cell has no wind.
    ground: Vec<f64>,
    /// [(l * cells + cell) * P + k]: the first product at or after k in which
    /// the cell is blocked (P if none).
    free_until: Vec<u16>,
    /// [(l * cells + cell) * P + k]: why the cell is blocked in product k.
    blocked: Vec<Option<Infeasible>>,
    /// [(l * cells + cell) * P + k]: risk degree D (0 where not finite).
    risk: Vec<f64>,
    /// [(l * cells + cell) * n + m]: the fastest ground speed over the
    /// products (km/h; NaN where none is known).
    ground_max: Vec<f64>,
    /// [l * cells + cell]: free in at least one product.
    any_free: Vec<bool>,
}

/// Whether a cell of a product's grid may be flown through, with the
/// exemptions of the base grid (endpoints, the UAV's position in flight).
fn flyable(base: &PlanningGrid, product: &PlanningGrid, idx: usize) -> Option<Infeasible> {
    if base.cells[idx].blocked == Some(Infeasible::Hazard) {
        return Some(Infeasible::Hazard);
    }
    let blocked = product.cells[idx].blocked?;
    let endpoint = idx == base.start || idx == base.dest;
    if (base.in_flight && idx == base.start)
        || (base.params.exempt_endpoints && endpoint && blocked != Infeasible::Hazard)
    {
        return None;
    }
    Some(blocked)
}

impl TimeGraph {
    /// Builds the graph from the grids of every level and product
    /// (`grids[l][k]`), all of the base grid's shape. The base grid gives the
    /// endpoints, the initial direction, the in-flight start, the operator's
    /// hazards (closed in every product) and the UAV's limits.
    pub fn from_grids(
        base: &PlanningGrid,
        grids: &[Vec<&PlanningGrid>],
        spec: GraphSpec,
    ) -> Result<TimeGraph, GraphError> {
        let n_levels = spec.levels_m.len();
        let n_products = spec.times_h.len();
        let bad = |m: String| Err(GraphError::Invalid(m));
        if n_levels == 0 || grids.len() != n_levels {
            return bad(format!("expected grids for {n_levels} levels, got {}", grids.len()));
        }
        if n_products == 0 || n_products >= u16::MAX as usize {
            return bad(format!("expected 1..65534 products, got {n_products}"));
        }
        if spec.products.len() != n_products || spec.valid_times.len() != n_products {
            return bad("products, valid times and times disagree in length".into());
        }
        if spec
            .times_h
            .windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
            || spec.times_h.iter().any(|t| !t.is_finite())
        {
            return bad("product times must be finite and increasing".into());
        }
        if spec.hold_last && n_products != 1 {
            return bad("frozen weather holds exactly one product".into());
        }
        if spec.start_level >= n_levels {
            return bad(format!("start level {} of {n_levels}", spec.start_level));
        }
        if n_levels > 1 && !(spec.climb_rate_ms.is_finite() && spec.climb_rate_ms > 0.0) {
            return bad(format!("expected a positive climb rate, got {}", spec.climb_rate_ms));
        }
        let (rows, cols, n) = (base.rows, base.cols, base.n_moves());
        let cells = rows * cols;
        for row in grids {
            if row.len() != n_products {
                return bad(format!("expected {n_products} products per level, got {}", row.len()));
            }
            for g in row {
                if g.rows != rows || g.cols != cols || g.n_moves() != n {
                    return bad("every grid must have the base grid's shape and moves".into());
                }
            }
        }
        let mut to = vec![NO_CELL; cells * n];
        let mut dist = vec![f64::NAN; cells * n];
        let mut theta = vec![f64::NAN; cells * n];
        for idx in 0..cells {
            for m in 0..n {
                let Some(t) = base.step(idx, m) else { continue };
                let (la1, lo1) = base.latlon(idx);
                let (la2, lo2) = base.latlon(t);
                to[idx * n + m] = t as u32;
                dist[idx * n + m] = haversine_km(la1, lo1, la2, lo2);
                theta[idx * n + m] = heading(la1, lo1, la2, lo2);
            }
        }
        let mut turn = vec![false; (n + 1) * n];
        for m_in in 0..=n {
            for m in 0..n {
                turn[m_in * n + m] = base.turn_ok((m_in < n).then_some(m_in), m);
            }
        }
        let p = n_products;
        let mut ground = vec![f64::NAN; n_levels * cells * n * p];
        let mut ground_max = vec![f64::NAN; n_levels * cells * n];
        let mut blocked = vec![None; n_levels * cells * p];
        let mut risk = vec![0.0; n_levels * cells * p];
        let mut free_until = vec![0u16; n_levels * cells * p];
        let mut any_free = vec![false; n_levels * cells];
        let airspeed = base.params.airspeed_kmh;
        let model = base.params.wind_model;
        for (l, row) in grids.iter().enumerate() {
            for (k, g) in row.iter().enumerate() {
                for idx in 0..cells {
                    let c = &g.cells[idx];
                    let lc = l * cells + idx;
                    blocked[lc * p + k] = flyable(base, g, idx);
                    risk[lc * p + k] = if c.risk.is_finite() { c.risk } else { 0.0 };
                    for m in 0..n {
                        if to[idx * n + m] == NO_CELL {
                            continue;
                        }
                        let v = meteo::ground_speed(airspeed, c.u_ms, c.v_ms, theta[idx * n + m], model);
                        ground[(lc * n + m) * p + k] = v;
                        let gm = &mut ground_max[lc * n + m];
                        if v.is_finite() && (gm.is_nan() || *gm < v) {
                            *gm = v;
                        }
                    }
                }
            }
            for idx in 0..cells {
                let lc = l * cells + idx;
                let mut next = p as u16;
                for k in (0..p).rev() {
                    if blocked[lc * p + k].is_some() {
                        next = k as u16;
                    } else {
                        any_free[lc] = true;
                    }
                    free_until[lc * p + k] = next;
                }
            }
        }
        Ok(TimeGraph {
            rows,
            cols,
            n_moves: n,
            moves: base.moves.clone(),
            start: base.start,
            dest: base.dest,
            lat: base.lat.clone(),
            lon: base.lon.clone(),
            p_min_km: base.params.p_min_km,
            l_max_km: base.params.l_max_km,
            climb_h_per_m: if spec.climb_rate_ms > 0.0 {
                1.0 / (spec.climb_rate_ms * 3600.0)
            } else {
                f64::INFINITY
            },
            spec,
            n_products,
            n_levels,
            to,
            dist,
            turn,
            ground,
            free_until,
            blocked,
            risk,
            ground_max,
            any_free,
        })
    }

    /// Tests: sets the length and the per-product ground speeds of one
    /// move at one level.
    #[cfg(test)]
    pub(crate) fn set_move_for_test(&mut self, l: usize, cell: usize, m: usize, dist_km: f64, speeds: &[f64]) {
        let n = self.n_moves;
        let p = self.n_products;
        assert_eq!(speeds.len(), p);
        self.dist[cell * n + m] = dist_km;
        let lc = l * self.n_cells() + cell;
        let i = (lc * n + m) * p;
        self.ground[i..i + p].copy_from_slice(speeds);
        self.ground_max[lc * n + m] = speeds.iter().copied().fold(f64::NAN, f64::max);
    }

    pub fn n_cells(&self) -> usize {
        self.rows * self.cols
    }

    pub fn n_levels(&self) -> usize {
        self.n_levels
    }

    pub fn n_products(&self) -> usize {
        self.n_products
    }

    /// Valid time of product k, hours after take-off.
    pub fn time_h(&self, k: usize) -> f64 {
        self.spec.times_h[k]
    }

    /// The end of the horizon: the last product's time (infinite when
    /// frozen weather holds).
    pub fn horizon_h(&self) -> f64 {
        if self.spec.hold_last {
            f64::INFINITY
        } else {
            self.spec.times_h[self.n_products - 1]
        }
    }

    pub fn level_m(&self, l: usize) -> f64 {
        self.spec.levels_m[l]
    }

    pub fn rc(&self, idx: usize) -> (usize, usize) {
        (idx / self.cols, idx % self.cols)
    }

    pub fn latlon(&self, idx: usize) -> (f64, f64) {
        let (r, c) = self.rc(idx);
        (self.lat[r], self.lon[c])
    }

    /// The cell move `m` reaches from `cell`, if it is on the grid.
    #[inline]
    pub fn step(&self, cell: usize, m: usize) -> Option<usize> {
        let t = self.to[cell * self.n_moves + m];
        (t != NO_CELL).then_some(t as usize)
    }

    /// The move from `a` to `b`, if `b` is one move from `a`.
    pub fn move_between(&self, a: usize, b: usize) -> Option<usize> {
        (0..self.n_moves).find(|&m| self.step(a, m) == Some(b))
    }

    /// Length of move `m` out of `cell` (km).
    #[inline]
    pub fn dist_km(&self, cell: usize, m: usize) -> f64 {
        self.dist[cell * self.n_moves + m]
    }

    /// Whether move `m` keeps C1 (on the grid and at least p_min long).
    #[inline]
    pub fn long_enough(&self, cell: usize, m: usize) -> bool {
        self.dist[cell * self.n_moves + m] >= self.p_min_km
    }

    /// Whether move `m` may follow `m_in` (`None`: the first move).
    #[inline]
    pub fn turn_ok(&self, m_in: Option<usize>, m: usize) -> bool {
        self.turn[m_in.unwrap_or(self.n_moves) * self.n_moves + m]
    }

    /// The levels a move from level `l` may end at: the same, one up, one
    /// down.
    pub fn level_options(&self, l: usize) -> impl Iterator<Item = usize> + use<> {
        let top = self.n_levels - 1;
        let lo = l.saturating_sub(1);
        let hi = (l + 1).min(top);
        lo..=hi
    }

    /// The climb (or descent) time between two levels (hours).
    pub fn climb_h(&self, l1: usize, l2: usize) -> f64 {
        if l1 == l2 {
            0.0
        } else {
            (self.spec.levels_m[l2] - self.spec.levels_m[l1]).abs() * self.climb_h_per_m
        }
    }

    /// The last product at or before `t` (the first when `t` is before all).
    #[inline]
    pub fn product_at(&self, t: f64) -> usize {
        self.spec.times_h.partition_point(|&x| x <= t).saturating_sub(1)
    }

    /// The first product at or after `t` (`None` past the last).
    #[inline]
    fn product_from(&self, t: f64) -> Option<usize> {
        let k = self.spec.times_h.partition_point(|&x| x < t);
        (k < self.n_products).then_some(k)
    }

    /// Ground speeds of move `m` out of `cell` at level `l`, one per product.
    #[inline]
    fn speeds(&self, l: usize, cell: usize, m: usize) -> &[f64] {
        let p = self.n_products;
        let i = ((l * self.n_cells() + cell) * self.n_moves + m) * p;
        &self.ground[i..i + p]
    }

    /// The ground speed of move `m` out of `cell` at level `l` at time `t`
    /// (km/h; NaN past the horizon).
    pub fn ground_at(&self, l: usize, cell: usize, m: usize, t: f64) -> f64 {
        let g = self.speeds(l, cell, m);
        let k = self.product_at(t);
        if k + 1 >= self.n_products {
            return if self.spec.hold_last || t <= self.spec.times_h[k] {
                g[k]
            } else {
                f64::NAN
            };
        }
        let (t0, t1) = (self.spec.times_h[k], self.spec.times_h[k + 1]);
        g[k] + (g[k + 1] - g[k]) * ((t - t0) / (t1 - t0))
    }

    /// The fastest ground speed of a move over the products (km/h).
    #[inline]
    pub fn fastest_kmh(&self, l: usize, cell: usize, m: usize) -> f64 {
        self.ground_max[(l * self.n_cells() + cell) * self.n_moves + m]
    }

    /// Whether a cell at a level is free in at least one product.
    #[inline]
    pub fn ever_free(&self, l: usize, cell: usize) -> bool {
        self.any_free[l * self.n_cells() + cell]
    }

    /// Why a cell at a level is blocked in product k (`None`: free).
    pub fn blocked(&self, l: usize, cell: usize, k: usize) -> Option<Infeasible> {
        self.blocked[(l * self.n_cells() + cell) * self.n_products + k]
    }

    /// Whether a cell at a level is free in every product lo..=hi.
    #[inline]
    pub fn free_over(&self, l: usize, cell: usize, lo: usize, hi: usize) -> bool {
        usize::from(self.free_until[(l * self.n_cells() + cell) * self.n_products + lo]) > hi
    }

    /// The products whose window covers [t1, t2]: from the last at or before
    /// t1 to the first at or after t2 (`None` past the horizon).
    pub fn window(&self, t1: f64, t2: f64) -> Option<(usize, usize)> {
        let lo = self.product_at(t1);
        let hi = if self.spec.hold_last {
            self.n_products - 1
        } else {
            self.product_from(t2)?
        };
        Some((lo, hi.max(lo)))
    }

    /// Whether both cells of a move are free at both its levels over
    /// [t1, t2].
    pub fn move_free(&self, l1: usize, l2: usize, a: usize, b: usize, t1: f64, t2: f64) -> bool {
        let Some((lo, hi)) = self.window(t1, t2) else {
            return false;
        };
        self.free_over(l1, a, lo, hi)
            && self.free_over(l1, b, lo, hi)
            && (l1 == l2 || (self.free_over(l2, a, lo, hi) && self.free_over(l2, b, lo, hi)))
    }

    /// The first blocking reason a move meets over [t1, t2], if any.
    pub fn move_blocked_by(&self, l1: usize, l2: usize, a: usize, b: usize, t1: f64, t2: f64) -> Option<Infeasible> {
        let (lo, hi) = self.window(t1, t2)?;
        for k in lo..=hi {
            for (l, c) in [(l1, a), (l1, b), (l2, a), (l2, b)] {
                if let Some(r) = self.blocked(l, c, k) {
                    return Some(r);
                }
            }
        }
        None
    }

    /// Risk degree of a cell at a level at time t, interpolated linearly
    /// between the products around t.
    pub fn risk_at(&self, l: usize, cell: usize, t: f64) -> f64 {
        let p = self.n_products;
        let r = &self.risk[(l * self.n_cells() + cell) * p..(l * self.n_cells() + cell + 1) * p];
        let k = self.product_at(t);
        if k + 1 >= p {
            return r[k];
        }
        let (t0, t1) = (self.spec.times_h[k], self.spec.times_h[k + 1]);
        let w = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        r[k] + (r[k + 1] - r[k]) * w
    }

    /// The horizontal flight of move `m` out of `cell` at level `l` from
    /// time `t`: the arrival time, or `None` when the ground speed is not
    /// positive at some time of the flight or the flight would end past the
    /// horizon. `relaxed` accepts a zero speed at the departure itself.
    pub fn fly(&self, l: usize, cell: usize, m: usize, t: f64, relaxed: bool) -> Option<f64> {
        let mut r = self.dist_km(cell, m);
        if !positive(r) {
            return None;
        }
        let g = self.speeds(l, cell, m);
        let times = &self.spec.times_h;
        let p = self.n_products;
        let mut k = self.product_at(t);
        let mut t = t;
        let mut first = true;
        loop {
            if k + 1 >= p {
                let g0 = g[p - 1];
                if !self.spec.hold_last || !positive(g0) {
                    return None;
                }
                return Some(t + r / g0);
            }
            let (t0, t1) = (times[k], times[k + 1]);
            let (ga, gb) = (g[k], g[k + 1]);
            if !(ga.is_finite() && gb.is_finite()) {
                return None;
            }
            let s = (gb - ga) / (t1 - t0);
            let mut g0 = if t == t0 { ga } else { ga + s * (t - t0) };
            if !positive(g0) {
                if relaxed && first && g0 > -ROOT_SLACK_KMH {
                    g0 = 0.0;
                } else {
                    return None;
                }
            }
            first = false;
            let len = t1 - t;
            let cover = 0.5 * (g0 + gb) * len;
            if gb > 0.0 && cover < r {
                r -= cover;
                t = t1;
                k += 1;
                continue;
            }
            let disc = g0 * g0 + 2.0 * s * r;
            if !positive(disc) {
                return None;
            }
            let dt = 2.0 * r / (g0 + disc.sqrt());
            return Some((t + dt).min(t1));
        }
    }

    /// The exact move from (`cell`, level `l1`) by move `m` to level `l2`
    /// departing at `t`: its arrival time, or `None` when it is not a move
    /// at that time (C1, the ground speed, the horizon, or a feasibility
    /// window). The turn limit and the change count are the caller's.
    pub fn arrive(&self, l1: usize, cell: usize, m: usize, l2: usize, t: f64) -> Option<f64> {
        self.arrive_with(l1, cell, m, l2, t, false)
    }

    fn arrive_with(&self, l1: usize, cell: usize, m: usize, l2: usize, t: f64, relaxed: bool) -> Option<f64> {
        if !self.long_enough(cell, m) {
            return None;
        }
        let to = self.step(cell, m)?;
        let mut a = self.fly(l1, cell, m, t, relaxed)?;
        if l1 != l2 {
            a = a.max(t + self.climb_h(l1, l2));
            if a > self.horizon_h() {
                return None;
            }
        }
        self.move_free(l1, l2, cell, to, t, a).then_some(a)
    }

    /// The move's arrival ignoring the feasibility windows (what the aircraft
    /// would take if it flew it anyway): `None` only when the ground speed
    /// or the horizon forbids it.
    pub fn arrive_ignoring_windows(&self, l1: usize, cell: usize, m: usize, l2: usize, t: f64) -> Option<f64> {
        self.step(cell, m)?;
        let mut a = self.fly(l1, cell, m, t, false)?;
        if l1 != l2 {
            a = a.max(t + self.climb_h(l1, l2));
        }
        Some(a)
    }

    /// The relaxed move: the earliest arrival over departures at or after
    /// `t` (waiting allowed), non-decreasing in `t`, never later than the
    /// exact arrival of any departure at or after `t`.
    ///
    /// Whether a move is possible changes only at product times (the window
    /// drops a product) and where the move's ground speed crosses zero; so
    /// the departures tried are `t`, then those points in order, each with a
    /// zero speed at the departure accepted; by FIFO the first that works
    /// arrives earliest.
    pub fn earliest(&self, l1: usize, cell: usize, m: usize, l2: usize, t: f64) -> Option<f64> {
        if !self.long_enough(cell, m) {
            return None;
        }
        let g = self.speeds(l1, cell, m);
        let times = &self.spec.times_h;
        let p = self.n_products;
        let mut k = self.product_at(t);
        let mut c = t;
        loop {
            if let Some(a) = self.arrive_with(l1, cell, m, l2, c, true) {
                return Some(a);
            }
            if k + 1 >= p {
                return None;
            }
            let (t0, t1) = (times[k], times[k + 1]);
            let s = (g[k + 1] - g[k]) / (t1 - t0);
            let root = if s != 0.0 { t0 - g[k] / s } else { f64::NAN };
            if root > c && root < t1 {
                c = root;
            } else {
                k += 1;
                c = t1;
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests;
