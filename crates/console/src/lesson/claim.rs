//! What a lesson's step claims, and its check against the console's state.
//!
//! The claims ([`Claim`], `kind = "..."` in a `[[step.claim]]`):
//!
//! - `path-changes`: the best path at the end of the step is not the one
//!   at its start (a hazard, a forecast, a level makes the drops replan).
//! - `passes`, `avoids` (`cell = [row, col]`): the best path goes through
//!   the cell, or does not.
//! - `blocked` (`cell`): the cell is no-fly on the grid the map shows (the
//!   one planned on, or the later product `t` shows), and why.
//! - `soil-falls` (`cell`): the cell's outgoing soil (the least soil on an
//!   edge leaving it, as the inspector shows it) is lower at the end of the
//!   step than at its start (the initial soil when the run had none yet).
//! - `jet` (`min_ms = N`): the strongest wind on the best path's cells is
//!   at least N m/s (a jet across the route the path flies through).
//! - `converges` (`max_paths = K`): at the step's iteration, the drops that
//!   arrived took at most K distinct paths (and at least one arrived).
//! - `drops-concentrate`: this iteration's drops passed the best path's
//!   cells more often, on average, than the other cells they passed.
//! - `detours`: the best path is not the exact optimum of the take-off
//!   product held frozen (the grid planned on, with its hazards): on
//!   evolving weather (4D) the drops go another way than the static plan.
//! - `gap-at-most` (`pct = P`): the best path is within P % of the exact
//!   optimum's flight time.
//! - `steers-by-field`: in fly mode, the UAV has left its plan and steers
//!   by the potential field of formulas (25)-(27) (a hazard sensed within
//!   its radius); the verdict gives the forces' bearings.
//! - `flight-avoids` (`cell`): in fly mode, neither the cells the UAV has
//!   flown nor the rest of its current plan include the cell.
//!
//! Path, soil and grid facts are the core's (`grid::facts`); this module
//! reads them off the app's state and words the verdict.

use serde::Deserialize;

use crate::app::App;
use wxplan_core::grid::facts;

/// One claim of a step.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Claim {
    PathChanges,
    Passes { cell: [usize; 2] },
    Avoids { cell: [usize; 2] },
    Blocked { cell: [usize; 2] },
    SoilFalls { cell: [usize; 2] },
    Jet { min_ms: f64 },
    Converges { max_paths: usize },
    DropsConcentrate,
    Detours,
    GapAtMost { pct: f64 },
    FlightAvoids { cell: [usize; 2] },
    SteersByField,
}

/// Whether a claim held, and the facts that say so.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    pub held: bool,
    pub text: String,
}

/// What the console showed when a step began: what its claims compare with.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Before {
    pub path: Option<Vec<usize>>,
    pub time_h: Option<f64>,
}

impl Before {
    pub fn of(app: &App) -> Before {
        Before {
            path: app.run.best.as_ref().map(|b| b.path.clone()),
            time_h: app.run.best.as_ref().map(|b| b.eval.metrics.flight_time_h),
        }
    }
}

fn rc(cell: [usize; 2]) -> String {
    format!("r{} c{}", cell[0], cell[1])
}

impl Claim {
    /// The claim's own numbers are sane (checked when the lesson is read).
    pub fn validate(&self) -> Result<(), String> {
        match self {
            Claim::Jet { min_ms } if !(min_ms.is_finite() && *min_ms > 0.0) => {
                Err(format!("jet: expected min_ms above 0 m/s, got {min_ms}"))
            }
            Claim::GapAtMost { pct } if !(pct.is_finite() && *pct >= 0.0) => {
                Err(format!("gap-at-most: expected pct of at least 0, got {pct}"))
            }
            Claim::Converges { max_paths: 0 } => Err("converges: expected max_paths of at least 1, got 0".into()),
            _ => Ok(()),
        }
    }

    /// What the claim says, for the lesson pane.
    pub fn describe(&self) -> String {
        match self {
            Claim::PathChanges => "the best path changes".into(),
            Claim::Passes { cell } => format!("the best path passes {}", rc(*cell)),
            Claim::Avoids { cell } => format!("the best path avoids {}", rc(*cell)),
            Claim::Blocked { cell } => format!("{} is no-fly", rc(*cell)),
            Claim::SoilFalls { cell } => format!("the soil at {} falls", rc(*cell)),
            Claim::Jet { min_ms } => format!("a wind of at least {min_ms} m/s on the path"),
            Claim::Converges { max_paths } => format!("the drops take at most {max_paths} distinct paths"),
            Claim::DropsConcentrate => "the drops gather on the best path".into(),
            Claim::Detours => "the path is not the frozen take-off plan".into(),
            Claim::GapAtMost { pct } => format!("within {pct} % of the optimum"),
            Claim::SteersByField => "the UAV steers by the potential field".into(),
            Claim::FlightAvoids { cell } => format!("the UAV does not fly through {}", rc(*cell)),
        }
    }

    /// Checks the claim against the app's state now (`before`: the state
    /// when the step began).
    pub fn check(&self, app: &App, before: &Before) -> Verdict {
        let grid = app.grid.as_deref();
        let best = app.run.best.as_ref();
        let path: &[usize] = best.map_or(&[], |b| b.path.as_slice());
        let index = |cell: [usize; 2]| {
            grid.filter(|g| cell[0] < g.rows && cell[1] < g.cols)
                .map(|g| cell[0] * g.cols + cell[1])
        };
        let no = |text: String| Verdict { held: false, text };
        let verdict = |held: bool, text: String| Verdict { held, text };
        match self {
            Claim::PathChanges => {
                let Some(b) = best else {
                    return no("there is no best path".into());
                };
                match (&before.path, before.time_h) {
                    (Some(p), Some(t)) => {
                        let new = facts::cells_not_shared(&b.path, p);
                        verdict(
                            new > 0,
                            format!(
                                "{} of the path's {} cells are new ({t:.2} h -> {:.2} h)",
                                new,
                                b.path.len(),
                                b.eval.metrics.flight_time_h
                            ),
                        )
                    }
                    _ => verdict(true, "a first best path".into()),
                }
            }
            Claim::Passes { cell } | Claim::Avoids { cell } => {
                let Some(i) = index(*cell) else {
                    return no(format!("{} is not on the grid", rc(*cell)));
                };
                if best.is_none() {
                    return no("there is no best path".into());
                }
                let on = facts::passes(path, i);
                let want = matches!(self, Claim::Passes { .. });
                verdict(
                    on == want,
                    format!(
                        "the best path {} {}",
                        if on { "passes" } else { "does not pass" },
                        rc(*cell)
                    ),
                )
            }
            Claim::Blocked { cell } => {
                // The grid the map shows: a later product's with `t`.
                let shown = app.time_view.as_ref().and_then(|v| v.grid.as_deref()).or(grid);
                let (Some(i), Some(g)) = (index(*cell), shown) else {
                    return no(format!("{} is not on the grid", rc(*cell)));
                };
                match g.cells[i].blocked {
                    Some(why) => verdict(true, why.describe().to_string()),
                    None => no(format!(
                        "{} may be flown through (risk D {:.2})",
                        rc(*cell),
                        g.cells[i].risk
                    )),
                }
            }
            Claim::SoilFalls { cell } => {
                let (Some(i), Some(soil)) = (index(*cell), app.run.soil.as_ref()) else {
                    return no(format!("no soil at {} (an IIWD run on the grid)", rc(*cell)));
                };
                // Against the soil the run started from, not the step's
                // start: a teacher who presses `n` late, after the soil has
                // already fallen, still sees the erosion the step shows.
                let was = app.mission.iiwd.soil_init as f32;
                let now = soil.outgoing.get(i).copied().unwrap_or(f32::NAN);
                verdict(
                    now < was,
                    format!("the soil out of {} went {was:.3} -> {now:.3}", rc(*cell)),
                )
            }
            Claim::Jet { min_ms } => {
                let (Some(g), Some(_)) = (grid, best) else {
                    return no("there is no best path".into());
                };
                match facts::strongest_wind(g, path) {
                    Some(w) => {
                        let (r, c) = g.rc(w.cell);
                        verdict(
                            w.speed_ms >= *min_ms,
                            format!(
                                "the strongest wind on the path is {:.1} m/s from {:.0} deg at r{r} c{c}",
                                w.speed_ms, w.from_deg
                            ),
                        )
                    }
                    None => no("no wind on the path".into()),
                }
            }
            Claim::Converges { max_paths } => {
                let r = &app.run;
                verdict(
                    r.fates.arrived > 0 && r.distinct <= *max_paths,
                    format!(
                        "at iteration {}: {} of the drops arrived, by {} distinct paths",
                        r.iteration, r.fates.arrived, r.distinct
                    ),
                )
            }
            Claim::DropsConcentrate => {
                let (Some(d), Some(_)) = (app.run.drops.as_ref(), best) else {
                    return no("no drops (an IIWD run) or no best path".into());
                };
                let mean = |cells: &mut dyn Iterator<Item = usize>| {
                    let v: Vec<f64> = cells.filter_map(|c| d.counts.get(c)).map(|&n| f64::from(n)).collect();
                    v.iter().sum::<f64>() / v.len().max(1) as f64
                };
                let on = mean(&mut path.iter().copied());
                let off = mean(&mut (0..d.counts.len()).filter(|c| d.counts[*c] > 0 && !facts::passes(path, *c)));
                verdict(
                    on > off,
                    format!("{on:.1} drops a cell on the best path, {off:.1} on the other cells passed"),
                )
            }
            Claim::Detours => {
                let (Some(g), Some(b)) = (grid, best) else {
                    return no("there is no best path".into());
                };
                use wxplan_core::planner::{Planner, RunCtl, optimal::Optimal};
                let frozen = Optimal::new(app.mission.optimal.clone()).plan(g, 0, &mut RunCtl::default());
                let Some(f) = frozen.best else {
                    return verdict(true, "the take-off product held frozen has no path at all".into());
                };
                let new = facts::cells_not_shared(&b.path, &f.path);
                verdict(
                    new > 0,
                    format!(
                        "{new} of the path's {} cells are off the frozen plan ({:.2} h on the take-off product; this path {:.2} h)",
                        b.path.len(),
                        f.eval.metrics.flight_time_h,
                        b.eval.metrics.flight_time_h
                    ),
                )
            }
            Claim::GapAtMost { pct } => match app.gap_pct() {
                Some(g) => verdict(g <= *pct, format!("the gap to the optimum is {g:.1} %")),
                None => no("no gap yet (a best path and the optimum)".into()),
            },
            Claim::SteersByField => {
                let Some(s) = app.flight() else {
                    return no("no flight (a step with `fly` first)".into());
                };
                let (r, c) = s.grid.rc(s.cell);
                match (&s.mode, &s.forces) {
                    (wxplan_core::flight::Mode::Avoid, Some(f)) => {
                        use wxplan_core::geo::plane::bearing_deg;
                        verdict(
                            true,
                            format!(
                                "at r{r} c{c} after {:.2} h: attraction {:03.0} deg, repulsion {:03.0} deg, resultant {:03.0} deg",
                                s.t_h,
                                bearing_deg(f.attraction),
                                bearing_deg(f.repulsion),
                                bearing_deg(f.resultant)
                            ),
                        )
                    }
                    _ => no(format!("at r{r} c{c} after {:.2} h the UAV follows its plan", s.t_h)),
                }
            }
            Claim::FlightAvoids { cell } => {
                let (Some(i), Some(s)) = (index(*cell), app.flight()) else {
                    return no("no flight (a step with `fly` first)".into());
                };
                let entered = facts::passes(&s.cells, i);
                let planned = facts::passes(&s.remaining, i);
                let flown = if entered {
                    "flew through"
                } else {
                    "has not flown through"
                };
                let plan = if planned {
                    ", and its plan goes through it"
                } else {
                    " nor plans to"
                };
                verdict(
                    !entered && !planned,
                    format!(
                        "after {} steps ({:.2} h, {} replans) the UAV {flown} {}{plan}",
                        s.steps,
                        s.t_h,
                        s.report.replans.len(),
                        rc(*cell)
                    ),
                )
            }
        }
    }
}
