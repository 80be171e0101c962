//! The planning grid: one altitude, one valid time, the move graph.
//!
//! Row 0 is the southernmost row, column 0 the westernmost; a cell stands for
//! its centre. Moves go to the 8 neighbours (`moves = 8`) or to those and the
//! 8 knight moves (`moves = 16`). A move is an edge of the graph when its
//! length is at least p_min (C1), both cells may be flown through (C4, C5;
//! endpoints exempt when the mission says so) and its ground speed is
//! positive. The turn limit C2 is a relation between consecutive moves,
//! measured on the grid vectors (dcol, drow) as the paper's formula (4) does.

use chrono::{DateTime, Utc};

pub use crate::geo::{Bounds, EARTH_RADIUS_KM, Vec2, angle_deg, haversine_km, heading};
use crate::meteo::{self, Infeasible, RiskReading, WindModel};
use crate::mission::Mission;
use crate::weather::{NoValue, WeatherSource};

/// The 8 neighbour moves as (drow, dcol), counter-clockwise from east.
pub const MOVES_8: [(i32, i32); 8] = [(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)];

/// The 8 knight moves as (drow, dcol), counter-clockwise from east.
pub const KNIGHT_MOVES: [(i32, i32); 8] = [(1, 2), (2, 1), (2, -1), (1, -2), (-1, -2), (-2, -1), (-2, 1), (-1, 2)];

/// Weather and risk of one cell at the flight altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    pub t_c: f64,
    pub rh_pct: f64,
    pub u_ms: f64,
    pub v_ms: f64,
    /// Pressure at the flight altitude (hPa).
    pub p_hpa: f64,
    pub ri: f64,
    /// Icing index, 0..100.
    pub ic: f64,
    pub dor: u8,
    /// Risk degree D of formula (18).
    pub risk: f64,
    /// Why the cell may not be flown through, if it may not.
    pub blocked: Option<Infeasible>,
}

impl Cell {
    /// A cell with no data (below the ground or outside the source's levels).
    pub fn no_data(reason: Infeasible) -> Cell {
        Cell {
            t_c: f64::NAN,
            rh_pct: f64::NAN,
            u_ms: f64::NAN,
            v_ms: f64::NAN,
            p_hpa: f64::NAN,
            ri: f64::NAN,
            ic: f64::NAN,
            dor: 4,
            risk: f64::NAN,
            blocked: Some(reason),
        }
    }

    /// A cell from its fields, with Ic, DoR, D and C4/C5 derived.
    pub fn from_fields(t_c: f64, rh_pct: f64, u_ms: f64, v_ms: f64, p_hpa: f64, ri: f64, reading: RiskReading) -> Cell {
        let ic = meteo::icing_index(t_c, rh_pct);
        let dor = meteo::degree_of_richardson(ri);
        Cell {
            t_c,
            rh_pct,
            u_ms,
            v_ms,
            p_hpa,
            ri,
            ic,
            dor,
            risk: meteo::risk_degree(ic, dor, reading),
            blocked: meteo::feasibility(ic, dor),
        }
    }
}

/// One directed edge of the move graph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    pub to: u32,
    /// Great-circle length (km).
    pub dist_km: f64,
    /// Ground speed at the source cell along this move (km/h).
    pub ground_kmh: f64,
    /// Flight time d / vg (hours).
    pub time_h: f64,
    /// Difficulty h of formula (17) (km).
    pub h_km: f64,
}

/// What the grid stores of an edge; `ground_kmh == 0` is no edge (an edge's
/// ground speed is positive).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct EdgeSlot {
    dist_km: f64,
    ground_kmh: f64,
}

impl EdgeSlot {
    const NONE: EdgeSlot = EdgeSlot {
        dist_km: 0.0,
        ground_kmh: 0.0,
    };

    fn of(e: Option<Edge>) -> EdgeSlot {
        e.map_or(EdgeSlot::NONE, |e| EdgeSlot {
            dist_km: e.dist_km,
            ground_kmh: e.ground_kmh,
        })
    }
}

/// The UAV limits and graph options a grid is built with.
#[derive(Debug, Clone, PartialEq)]
pub struct GridParams {
    pub altitude_m: f64,
    pub valid_time: DateTime<Utc>,
    pub airspeed_kmh: f64,
    pub p_min_km: f64,
    pub phi_max_deg: f64,
    pub l_max_km: f64,
    pub moves: u8,
    pub exempt_endpoints: bool,
    pub wind_model: WindModel,
    pub risk_reading: RiskReading,
}

impl GridParams {
    /// The mission's limits at its own altitude.
    pub fn from_mission(m: &Mission, valid_time: DateTime<Utc>) -> GridParams {
        GridParams::at_altitude(m, valid_time, m.route.altitude_m)
    }

    /// The mission's limits at another altitude.
    pub fn at_altitude(m: &Mission, valid_time: DateTime<Utc>, altitude_m: f64) -> GridParams {
        GridParams {
            altitude_m,
            valid_time,
            airspeed_kmh: m.uav.airspeed_kmh,
            p_min_km: m.uav.p_min_km,
            phi_max_deg: m.uav.phi_max_deg,
            l_max_km: m.uav.l_max_km,
            moves: m.grid.moves,
            exempt_endpoints: m.grid.exempt_endpoints,
            wind_model: m.uav.wind_model,
            risk_reading: m.uav.risk_reading,
        }
    }
}

/// Where a grid lies: its box, its cell size and the points it connects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    pub bounds: Bounds,
    pub resolution_deg: f64,
    /// Start (lat, lon).
    pub start: (f64, f64),
    /// Destination (lat, lon).
    pub dest: (f64, f64),
}

impl Layout {
    /// The rows and columns [`PlanningGrid::build`] makes of this layout,
    /// without building it (for the memory estimate before it).
    pub fn shape(&self) -> Result<(usize, usize), GridError> {
        let b = self.bounds;
        let res = self.resolution_deg;
        let lat = axis(b.lat_min, b.lat_max, res, "grid.lat_min/lat_max")?;
        let lon = axis(b.lon_min, b.lon_max, res, "grid.lon_min/lon_max")?;
        Ok((lat.len(), lon.len()))
    }

    /// The mission's grid: its bounds (see [`Mission::grid_bounds`]), its
    /// resolution and its route's endpoints.
    pub fn from_mission(m: &Mission) -> Layout {
        let (start, dest) = m.route_points();
        Layout {
            bounds: m.grid_bounds(),
            resolution_deg: m.grid.resolution_deg,
            start,
            dest,
        }
    }
}

/// Why a grid could not be built or a problem posed on it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    #[error("{which} ({lat:.2}N, {lon:.2}E) lies outside the grid {bounds}")]
    OffGrid {
        which: &'static str,
        lat: f64,
        lon: f64,
        bounds: Bounds,
    },
    #[error(
        "the {which} cell (row {row}, col {col}) cannot be flown: {reason}; set grid.exempt_endpoints = true to allow it"
    )]
    InfeasibleEndpoint {
        which: &'static str,
        row: usize,
        col: usize,
        reason: &'static str,
    },
    #[error("route: start and destination are the same cell (row {row}, col {col})")]
    SameCell { row: usize, col: usize },
    /// The grid's own memory over the mission's budget, estimated before
    /// it is built.
    #[error(
        "the planning grid would need about {estimate_mib} MiB of memory (estimated before it is built), above the limit of {limit_mb} MiB ([limits] memory_mb = {limit_mb}); raise limits.memory_mb or use a coarser grid"
    )]
    Memory { estimate_mib: u64, limit_mb: u64 },
}

/// Bytes a planning grid takes a cell with `moves` moves: a cell's weather
/// and flags (about 82) and each move's length and ground speed (16); the
/// README's "about 210 bytes a cell with 8 moves".
pub const fn bytes_per_cell(moves: usize) -> u64 {
    82 + 16 * moves as u64
}

impl GridError {
    fn invalid(field: &str, message: String) -> GridError {
        GridError::Invalid {
            field: field.into(),
            message,
        }
    }
}

/// The planning graph at one altitude and valid time.
#[derive(Debug, Clone)]
pub struct PlanningGrid {
    pub rows: usize,
    pub cols: usize,
    /// Latitude of each row's centre, south to north.
    pub lat: Vec<f64>,
    /// Longitude of each column's centre, west to east.
    pub lon: Vec<f64>,
    /// Row-major cells.
    pub cells: Vec<Cell>,
    pub params: GridParams,
    /// The move set as (drow, dcol).
    pub moves: Vec<(i32, i32)>,
    pub start: usize,
    pub dest: usize,
    /// Direction (dcol, drow) the UAV already flies at the start, if any: the
    /// first move must then honour the turn limit from it.
    pub initial_dir: Option<Vec2>,
    /// The UAV is already at the start (a replan in flight): the start cell
    /// may be left even if it is blocked now.
    pub in_flight: bool,
    /// The stored part of each (cell, move) edge, `n_cells * n_moves` of
    /// them: 16 bytes where an `Option<Edge>` takes 48 (issue 12's
    /// footprint). The rest of an [`Edge`] is recomputed, bit for bit as it
    /// was built: the target from the move, the time as length over ground
    /// speed, the difficulty from the target's factor.
    edges: Vec<EdgeSlot>,
    /// Per cell, the factor of formula (17) its risk gives a move into it:
    /// h = factor * d ([`meteo::difficulty_factor`]).
    h_factor: Vec<f64>,
    /// turn_ok[m_in * n + m_out]; row n (m_in = n) is the start's.
    turn_ok: Vec<bool>,
}

/// Tolerance on the turn limit, so that 45 degrees exactly passes 45.
const TURN_EPS_DEG: f64 = 1e-6;

impl PlanningGrid {
    /// Builds the grid of a mission from a weather source at a product, at
    /// the mission's altitude.
    pub fn from_source(m: &Mission, source: &dyn WeatherSource, product: usize) -> Result<PlanningGrid, GridError> {
        let params = GridParams::from_mission(m, m.route.takeoff);
        let layout = Layout::from_mission(m);
        PlanningGrid::check_memory(m, &layout)?;
        PlanningGrid::build(&layout, params, source, product, true)
    }

    /// Refuses the mission's grid over `layout` when its own memory
    /// ([`bytes_per_cell`]) is over `[limits] memory_mb`, before it is built
    /// (for `grid`, `plan` and every planner alike).
    pub fn check_memory(m: &Mission, layout: &Layout) -> Result<(), GridError> {
        let (rows, cols) = layout.shape()?;
        let need = (rows as u64 * cols as u64).saturating_mul(bytes_per_cell(usize::from(m.grid.moves)));
        let limit_mb = m.limits.memory_mb;
        if need > limit_mb.saturating_mul(1 << 20) {
            return Err(GridError::Memory {
                estimate_mib: need.div_ceil(1 << 20),
                limit_mb,
            });
        }
        Ok(())
    }

    /// Builds a grid over a layout from a weather source at a product. The
    /// valid time comes from the source (`params.valid_time` stands when the
    /// product is not the source's); `check_endpoints = false` accepts
    /// blocked endpoints (for replans in flight, which move the start
    /// anyway).
    pub fn build(
        layout: &Layout,
        mut params: GridParams,
        source: &dyn WeatherSource,
        product: usize,
        check_endpoints: bool,
    ) -> Result<PlanningGrid, GridError> {
        let b = layout.bounds;
        let res = layout.resolution_deg;
        let lat = axis(b.lat_min, b.lat_max, res, "grid.lat_min/lat_max")?;
        let lon = axis(b.lon_min, b.lon_max, res, "grid.lon_min/lon_max")?;
        if let Some(&t) = source.valid_times().get(product) {
            params.valid_time = t;
        }
        let mut cells = Vec::with_capacity(lat.len() * lon.len());
        for &la in &lat {
            for &lo in &lon {
                let col = source.column(product, la, lo);
                let cell = match col.at_altitude(params.altitude_m) {
                    Ok(a) => Cell::from_fields(a.t_c, a.rh_pct, a.u_ms, a.v_ms, a.p_hpa, a.ri, params.risk_reading),
                    Err(NoValue::BelowGround) => Cell::no_data(Infeasible::BelowGround),
                    Err(NoValue::OutOfRange) => Cell::no_data(Infeasible::NoData),
                };
                cells.push(cell);
            }
        }
        let start = nearest(&lat, &lon, "route.start", layout.start)?;
        let dest = nearest(&lat, &lon, "route.dest", layout.dest)?;
        PlanningGrid::assemble(lat, lon, cells, params, start, dest, check_endpoints)
    }

    /// Builds a grid from cells already at the altitude. `start` and `dest`
    /// are (row, col).
    pub fn new(
        lat: Vec<f64>,
        lon: Vec<f64>,
        cells: Vec<Cell>,
        params: GridParams,
        start: (usize, usize),
        dest: (usize, usize),
    ) -> Result<PlanningGrid, GridError> {
        PlanningGrid::assemble(lat, lon, cells, params, start, dest, true)
    }

    fn assemble(
        lat: Vec<f64>,
        lon: Vec<f64>,
        cells: Vec<Cell>,
        params: GridParams,
        start: (usize, usize),
        dest: (usize, usize),
        check_endpoints: bool,
    ) -> Result<PlanningGrid, GridError> {
        let (rows, cols) = (lat.len(), lon.len());
        if rows < 2 || cols < 2 {
            return Err(GridError::invalid(
                "grid",
                format!("expected at least 2 x 2 cells, got {rows} x {cols}"),
            ));
        }
        if cells.len() != rows * cols {
            return Err(GridError::invalid(
                "cells",
                format!("expected {} cells, got {}", rows * cols, cells.len()),
            ));
        }
        let moves: Vec<(i32, i32)> = match params.moves {
            8 => MOVES_8.to_vec(),
            16 => MOVES_8.iter().chain(KNIGHT_MOVES.iter()).copied().collect(),
            n => {
                return Err(GridError::invalid("grid.moves", format!("expected 8 or 16, got {n}")));
            }
        };
        for (which, (r, c)) in [("start", start), ("destination", dest)] {
            if r >= rows || c >= cols {
                return Err(GridError::invalid(
                    which,
                    format!("cell ({r}, {c}) is outside the {rows} x {cols} grid"),
                ));
            }
        }
        if start == dest {
            return Err(GridError::SameCell {
                row: start.0,
                col: start.1,
            });
        }
        // A caller's cells may come with spare capacity (pushed one by one);
        // the grid lives for the whole run.
        let mut cells = cells;
        cells.shrink_to_fit();
        let mut g = PlanningGrid {
            rows,
            cols,
            lat,
            lon,
            cells,
            params,
            moves,
            start: start.0 * cols + start.1,
            dest: dest.0 * cols + dest.1,
            initial_dir: None,
            in_flight: false,
            edges: Vec::new(),
            h_factor: Vec::new(),
            turn_ok: Vec::new(),
        };
        for (which, idx) in [("route.start", g.start), ("route.dest", g.dest)] {
            if let Some(reason) = g.cells[idx].blocked
                && !g.params.exempt_endpoints
                && check_endpoints
            {
                return Err(GridError::InfeasibleEndpoint {
                    which,
                    row: idx / cols,
                    col: idx % cols,
                    reason: reason.describe(),
                });
            }
        }
        g.rebuild();
        Ok(g)
    }

    /// The grid with its cells replaced (the same layout, one cell per
    /// index), its edge tables rebuilt from them: a flown plan's grid whose
    /// cells come from the level and product each stretch flies.
    pub fn with_cells(&self, cells: Vec<Cell>) -> PlanningGrid {
        let mut g = self.clone();
        if cells.len() == g.cells.len() {
            g.cells = cells;
            g.rebuild();
        }
        g
    }

    /// Recomputes the edge table and the turn table.
    fn rebuild(&mut self) {
        let n = self.moves.len();
        self.h_factor = self.cells.iter().map(|c| meteo::difficulty_factor(c.risk)).collect();
        let mut edges = Vec::with_capacity(self.rows * self.cols * n);
        for idx in 0..self.rows * self.cols {
            for m in 0..n {
                edges.push(EdgeSlot::of(self.compute_edge(idx, m)));
            }
        }
        self.edges = edges;
        self.rebuild_turns();
    }

    fn rebuild_turns(&mut self) {
        let n = self.moves.len();
        let limit = self.params.phi_max_deg + TURN_EPS_DEG;
        let mut turn_ok = vec![false; (n + 1) * n];
        for a in 0..n {
            for b in 0..n {
                turn_ok[a * n + b] = angle_deg(self.move_vec(a), self.move_vec(b)) <= limit;
            }
        }
        for b in 0..n {
            turn_ok[n * n + b] = match self.initial_dir {
                None => true,
                Some(d) => angle_deg(d, self.move_vec(b)) <= limit,
            };
        }
        self.turn_ok = turn_ok;
    }

    /// Sets the direction the UAV already flies at the start.
    pub fn set_initial_dir(&mut self, dir: Option<Vec2>) {
        self.initial_dir = dir;
        self.rebuild_turns();
    }

    /// Marks the start as the UAV's position in flight (see `in_flight`).
    pub fn set_in_flight(&mut self, on: bool) {
        self.in_flight = on;
        self.rebuild();
    }

    /// Moves start and destination. Unlike `new` it checks only that they
    /// differ: replans in flight start wherever the UAV is.
    pub fn set_endpoints(&mut self, start: usize, dest: usize) -> Result<(), GridError> {
        if start == dest {
            return Err(GridError::SameCell {
                row: start / self.cols,
                col: start % self.cols,
            });
        }
        self.start = start;
        self.dest = dest;
        self.rebuild();
        Ok(())
    }

    /// Marks a cell as an operator hazard (or clears the mark), and updates
    /// the edges around it.
    pub fn set_hazard(&mut self, idx: usize, on: bool) {
        let cell = &mut self.cells[idx];
        if on {
            cell.blocked = Some(Infeasible::Hazard);
        } else if cell.blocked == Some(Infeasible::Hazard) {
            cell.blocked = meteo::feasibility(cell.ic, cell.dor);
        }
        // Edges out of the cell and into it from every possible source.
        let n = self.moves.len();
        let (r, c) = ((idx / self.cols) as i64, (idx % self.cols) as i64);
        for m in 0..n {
            self.edges[idx * n + m] = EdgeSlot::of(self.compute_edge(idx, m));
            let (dr, dc) = self.moves[m];
            let (sr, sc) = (r - i64::from(dr), c - i64::from(dc));
            if sr >= 0 && sc >= 0 && (sr as usize) < self.rows && (sc as usize) < self.cols {
                let src = sr as usize * self.cols + sc as usize;
                self.edges[src * n + m] = EdgeSlot::of(self.compute_edge(src, m));
            }
        }
    }

    fn flyable(&self, idx: usize) -> bool {
        self.cells[idx].blocked.is_none()
            || (self.in_flight && idx == self.start)
            || (self.params.exempt_endpoints
                && (idx == self.start || idx == self.dest)
                && self.cells[idx].blocked != Some(Infeasible::Hazard))
    }

    fn compute_edge(&self, idx: usize, m: usize) -> Option<Edge> {
        let to = self.step(idx, m)?;
        if !self.flyable(idx) || !self.flyable(to) {
            return None;
        }
        self.raw_edge(idx, m)
    }

    /// The move `m` out of `idx` as the UAV would fly it whatever the
    /// weather in the two cells (C4/C5 and hazards ignored): on the grid, at
    /// least p_min long, with a positive ground speed where the source cell
    /// has wind data. For a UAV already in the air that has no feasible move
    /// left; planners use [`PlanningGrid::edge`].
    pub fn raw_edge(&self, idx: usize, m: usize) -> Option<Edge> {
        let to = self.step(idx, m)?;
        let (r1, c1) = (idx / self.cols, idx % self.cols);
        let (r2, c2) = (to / self.cols, to % self.cols);
        let (la1, lo1, la2, lo2) = (self.lat[r1], self.lon[c1], self.lat[r2], self.lon[c2]);
        let dist_km = haversine_km(la1, lo1, la2, lo2);
        if dist_km < self.params.p_min_km {
            return None;
        }
        let src = &self.cells[idx];
        let theta = heading(la1, lo1, la2, lo2);
        let ground_kmh = meteo::ground_speed(
            self.params.airspeed_kmh,
            src.u_ms,
            src.v_ms,
            theta,
            self.params.wind_model,
        );
        if ground_kmh.is_nan() || ground_kmh <= 0.0 {
            return None;
        }
        Some(Edge {
            to: to as u32,
            dist_km,
            ground_kmh,
            time_h: dist_km / ground_kmh,
            h_km: meteo::difficulty(dist_km, self.cells[to].risk),
        })
    }

    /// The cell reached from `idx` by move `m`, if it is on the grid.
    pub fn step(&self, idx: usize, m: usize) -> Option<usize> {
        let (dr, dc) = self.moves[m];
        let r = (idx / self.cols) as i64 + i64::from(dr);
        let c = (idx % self.cols) as i64 + i64::from(dc);
        if r < 0 || c < 0 || r as usize >= self.rows || c as usize >= self.cols {
            return None;
        }
        Some(r as usize * self.cols + c as usize)
    }

    /// The move vector (dcol, drow) of move `m`, on the grid (not in the
    /// east-north plane: the turn limit C2 is measured here).
    pub fn move_vec(&self, m: usize) -> Vec2 {
        let (dr, dc) = self.moves[m];
        Vec2::new(f64::from(dc), f64::from(dr))
    }

    /// The edge of move `m` out of cell `idx`, if it is one.
    #[inline]
    pub fn edge(&self, idx: usize, m: usize) -> Option<Edge> {
        let s = self.edges[idx * self.moves.len() + m];
        if s.ground_kmh <= 0.0 {
            return None;
        }
        // An edge's target is on the grid (it was checked when built).
        let (dr, dc) = self.moves[m];
        let to = (idx as i64 + i64::from(dr) * self.cols as i64 + i64::from(dc)) as usize;
        Some(Edge {
            to: to as u32,
            dist_km: s.dist_km,
            ground_kmh: s.ground_kmh,
            time_h: s.dist_km / s.ground_kmh,
            h_km: self.h_factor[to] * s.dist_km,
        })
    }

    /// Whether move `m_out` may follow `m_in` (`None`: the first move).
    #[inline]
    pub fn turn_ok(&self, m_in: Option<usize>, m_out: usize) -> bool {
        let n = self.moves.len();
        self.turn_ok[m_in.unwrap_or(n) * n + m_out]
    }

    /// The bytes the grid holds on the heap (its vectors' capacities), for
    /// the memory figures of issue 12: about 210 a cell with 8 moves.
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        self.lat.capacity() * size_of::<f64>()
            + self.lon.capacity() * size_of::<f64>()
            + self.cells.capacity() * size_of::<Cell>()
            + self.moves.capacity() * size_of::<(i32, i32)>()
            + self.edges.capacity() * size_of::<EdgeSlot>()
            + self.h_factor.capacity() * size_of::<f64>()
            + self.turn_ok.capacity()
    }

    /// Number of moves in the move set.
    pub fn n_moves(&self) -> usize {
        self.moves.len()
    }

    pub fn n_cells(&self) -> usize {
        self.rows * self.cols
    }

    pub fn rc(&self, idx: usize) -> (usize, usize) {
        (idx / self.cols, idx % self.cols)
    }

    pub fn latlon(&self, idx: usize) -> (f64, f64) {
        let (r, c) = self.rc(idx);
        (self.lat[r], self.lon[c])
    }

    /// Great-circle distance (km) from a cell to the destination.
    pub fn dist_to_dest(&self, idx: usize) -> f64 {
        let (la, lo) = self.latlon(idx);
        let (lb, lob) = self.latlon(self.dest);
        haversine_km(la, lo, lb, lob)
    }

    /// The move from `a` to `b`, if `b` is one move from `a`.
    pub fn move_between(&self, a: usize, b: usize) -> Option<usize> {
        (0..self.moves.len()).find(|&m| self.step(a, m) == Some(b))
    }

    /// The cell nearest a point, if it lies within the grid (half a cell
    /// beyond the outer centres counts as inside).
    pub fn nearest_cell(&self, lat: f64, lon: f64) -> Option<usize> {
        let r = nearest_index(&self.lat, lat)?;
        let c = nearest_index(&self.lon, lon)?;
        Some(r * self.cols + c)
    }
}

/// The most cells a grid has along one axis.
pub const MAX_CELLS_PER_AXIS: usize = 2000;

fn axis(lo: f64, hi: f64, res: f64, field: &str) -> Result<Vec<f64>, GridError> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Err(GridError::invalid(
            field,
            format!(
                "expected min < max, got {} and {}",
                crate::plain::num(lo),
                crate::plain::num(hi)
            ),
        ));
    }
    if !(res.is_finite() && res > 0.0) {
        return Err(GridError::invalid(
            "grid.resolution_deg",
            format!("expected a positive cell size, got {}", crate::plain::num(res)),
        ));
    }
    // Counted in floating point first: a huge span or a tiny cell must not
    // wrap round the integer it is cast to.
    let cells = ((hi - lo) / res + 1e-9).floor() + 1.0;
    if cells.is_nan() || cells > MAX_CELLS_PER_AXIS as f64 {
        return Err(GridError::invalid(
            field,
            format!(
                "{} cells along one axis is more than the {MAX_CELLS_PER_AXIS} supported; use a coarser resolution or a smaller box",
                crate::plain::num(cells)
            ),
        ));
    }
    let n = cells as usize;
    Ok((0..n).map(|i| lo + i as f64 * res).collect())
}

fn nearest_index(axis: &[f64], x: f64) -> Option<usize> {
    let (first, last) = (*axis.first()?, *axis.last()?);
    let half = if axis.len() > 1 {
        0.5 * (axis[1] - axis[0]).abs()
    } else {
        0.0
    };
    if !(x >= first.min(last) - half - 1e-9 && x <= first.max(last) + half + 1e-9) {
        return None;
    }
    let mut best = 0;
    for (i, &a) in axis.iter().enumerate() {
        if (a - x).abs() < (axis[best] - x).abs() {
            best = i;
        }
    }
    Some(best)
}

fn nearest(lat: &[f64], lon: &[f64], which: &'static str, (la, lo): (f64, f64)) -> Result<(usize, usize), GridError> {
    match (nearest_index(lat, la), nearest_index(lon, lo)) {
        (Some(r), Some(c)) => Ok((r, c)),
        _ => Err(GridError::OffGrid {
            which,
            lat: la,
            lon: lo,
            bounds: Bounds::new(lat[0], lat[lat.len() - 1], lon[0], lon[lon.len() - 1]),
        }),
    }
}

mod evaluate;
pub use evaluate::{Constraints, Evaluation, Metrics};

#[cfg(test)]
pub(crate) mod testgrid;

pub mod facts;
pub mod vehicle;

#[cfg(test)]
mod tests;
