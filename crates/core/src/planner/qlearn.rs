//! Tabular Q-learning (the `qlearn` baseline of the paper's Table 2, and the
//! `qlearn-time` variant).
//!
//! **States** are (cell, incoming move), as the exact optimum's state search
//! has them, so the turn limit C2 is part of the state; the start has its own
//! state "no move yet". **Actions** are the moves of the move set that honour
//! the turn limit and stay on the grid. A move along an edge of the move graph
//! enters a feasible cell; any other move (into an icing cell, Ic/100 > 0.5,
//! a convective one, DoR > 2, a cell without data, or a step the wind makes
//! impossible) and a move into a turn-limit trap (no continuation reaches the
//! destination, see [`super::walk`]) enters an infeasible one and ends the
//! episode.
//!
//! **Rewards.** `qlearn` uses the paper's: `reward_feasible` (+1) for every
//! feasible cell entered, `reward_infeasible` (-100) for an infeasible one,
//! `reward_goal` (+1000) for the destination, discounted by `gamma` (0.99).
//! `qlearn-time` uses minus the flight time of each step (hours), the same
//! `reward_infeasible`, nothing extra for arriving, and `time_gamma` (1, no
//! discount), so that the value of a state is minus its least time to go.
//!
//! **Why these numbers.** With a positive reward r per feasible cell and a
//! discount gamma, a walk that never arrives is worth up to r / (1 - gamma);
//! a path that arrives after k moves is worth r / (1 - gamma) + gamma^k
//! (R_goal - r / (1 - gamma)). So the agent learns to arrive only when
//! R_goal > r / (1 - gamma) (the mission check refuses anything else; with
//! gamma = 1 it cannot hold), and then the value falls with k alone: the
//! paper's reward ranks paths by their number of moves, blind to wind,
//! flight time and risk (any feasible cell is as good as any other). On an
//! 8-move grid the paths of fewest moves are the near-straight lines between
//! start and destination that the paper reports, and among them the greedy
//! policy's ties are broken by move order, not by time. Minus the flight
//! time as reward makes the return minus the path's flight time, so the
//! learned greedy path converges toward the least-time path.
//!
//! **Training.** `episodes` episodes in batches of `batch`. An episode starts
//! at a random state (a random cell with an edge out and a random incoming
//! move) with probability `random_start_share`, else at the start (exploring
//! starts: without them almost no episode from the start would reach a
//! destination 100 cells away, and the table would learn nothing about it);
//! actions are epsilon-greedy (ties broken at random), and each step applies
//! Q(s,a) += alpha (r + gamma max_a' Q(s',a') - Q(s,a)). An episode ends at
//! the destination, at an infeasible cell, after `max_steps` moves, or on
//! entering a cell it has already visited (the table does not know the
//! visited cells, so the update itself is the same as for any other move).
//! Q starts at 0 everywhere: optimistic for the time reward (every reward is
//! negative, so untried moves look best and get tried), pessimistic for the
//! paper's (exploration then comes from epsilon alone).
//!
//! **The greedy path**, after every batch: from the start, the move of
//! highest Q among IIWD's candidate set (so the path is simple and keeps
//! C1-C5 and the range), ties broken at random, until the destination or no
//! candidate. Progress reports it as the best path (the policy's path now,
//! so the reported time can rise as well as fall), and the run's result is
//! the greedy path after the last batch: when that does not arrive, the run
//! found no feasible path, whatever earlier batches showed.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::walk::{self, Fate, Moves, Step, Visited};
use super::{Fates, Found, Outcome, Planner, Progress, RunCtl, Status};
use crate::grid::PlanningGrid;
use crate::mission::QlearnParams;

/// Which reward the agent learns from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reward {
    /// The paper's: positive per feasible cell, negative per infeasible one.
    Paper,
    /// Minus the flight time of each step.
    Time,
}

/// The Q-learning planner.
pub struct Qlearn {
    pub params: QlearnParams,
    pub reward: Reward,
}

impl Qlearn {
    pub fn new(params: QlearnParams, reward: Reward) -> Qlearn {
        Qlearn { params, reward }
    }

    pub fn variant(&self) -> String {
        let p = &self.params;
        match self.reward {
            Reward::Paper => format!(
                "paper reward {}/{}/{}, gamma {}, {} episodes",
                p.reward_feasible, p.reward_infeasible, p.reward_goal, p.gamma, p.episodes
            ),
            Reward::Time => format!(
                "reward -flight time, infeasible {}, gamma {}, {} episodes",
                p.reward_infeasible, p.time_gamma, p.episodes
            ),
        }
    }
}

/// The Q table over (cell, incoming move or none) x move, holding only the
/// actions a state can take: the moves within the turn limit of its incoming
/// move, and for the start's "no move yet" state every move (it is the only
/// cell with that state). A value sits at the same place for the whole run,
/// so this layout learns exactly what a full cells x (moves + 1) x moves
/// table would, in a fraction of the memory (24 of 72 values a cell for 8
/// moves at 45 degrees).
struct Table {
    n: usize,
    /// Values per cell: the turn-limited actions of every incoming move.
    per_cell: usize,
    /// `slot[m_in * n + a]`: where action `a` of incoming move `m_in` sits in
    /// a cell's block (`u32::MAX` where the turn limit forbids it).
    slot: Vec<u32>,
    /// Cells' blocks, then the start's "no move yet" row of `n` values.
    q: Vec<f64>,
}

/// A state: a cell and its incoming move (`n`: no move yet, at the start).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct State {
    cell: usize,
    m_in: usize,
}

impl Table {
    fn new(grid: &PlanningGrid) -> Table {
        let n = grid.n_moves();
        let mut slot = vec![u32::MAX; n * n];
        let mut per_cell = 0;
        for m_in in 0..n {
            for a in 0..n {
                if grid.turn_ok(Some(m_in), a) {
                    slot[m_in * n + a] = per_cell as u32;
                    per_cell += 1;
                }
            }
        }
        Table {
            n,
            per_cell,
            slot,
            q: vec![0.0; grid.n_cells() * per_cell + n],
        }
    }

    #[inline]
    fn state(&self, cell: usize, m_in: usize) -> State {
        State { cell, m_in }
    }

    /// Where Q(s, a) sits; `a` must be an action of `s` ([`actions`]).
    #[inline]
    fn index(&self, s: State, a: usize) -> usize {
        if s.m_in == self.n {
            self.q.len() - self.n + a
        } else {
            s.cell * self.per_cell + self.slot[s.m_in * self.n + a] as usize
        }
    }

    #[inline]
    fn at(&self, s: State, a: usize) -> f64 {
        self.q[self.index(s, a)]
    }
}

/// The actions of a state: moves within the turn limit that stay on the grid.
#[inline]
fn actions(grid: &PlanningGrid, cell: usize, m_in: usize, out: &mut Vec<usize>) {
    out.clear();
    let n = grid.n_moves();
    let prev = (m_in < n).then_some(m_in);
    for a in 0..n {
        if grid.turn_ok(prev, a) && grid.step(cell, a).is_some() {
            out.push(a);
        }
    }
}

impl Qlearn {
    /// The reward of move `a` from `cell` and the state it leads to (`None`
    /// when the episode ends there).
    #[inline]
    fn transition(&self, grid: &PlanningGrid, moves: &Moves, cell: usize, a: usize) -> (f64, Option<usize>) {
        let p = &self.params;
        let Some(e) = grid.edge(cell, a) else {
            return (p.reward_infeasible, None);
        };
        let to = e.to as usize;
        let step = match self.reward {
            Reward::Paper => p.reward_feasible,
            Reward::Time => -e.time_h,
        };
        if to == grid.dest {
            return match self.reward {
                Reward::Paper => (p.reward_goal, None),
                Reward::Time => (step, None),
            };
        }
        if !moves.go_km(to, a).is_finite() {
            return (p.reward_infeasible, None);
        }
        (step, Some(to))
    }

    /// The greedy path from the start over the candidate set, ties broken
    /// at random.
    fn greedy(
        &self,
        grid: &PlanningGrid,
        moves: &Moves,
        t: &Table,
        visited: &mut Visited,
        rng: &mut ChaCha8Rng,
    ) -> (Option<Vec<usize>>, Fate) {
        let n = grid.n_moves();
        let mut cand: Vec<Step> = Vec::with_capacity(n);
        visited.clear();
        visited.insert(grid.start);
        let mut path = vec![grid.start];
        let (mut cur, mut m_in, mut dist) = (grid.start, n, 0.0);
        for _ in 0..walk::step_max(grid, 0) {
            let v = &*visited;
            let prev = (m_in < n).then_some(m_in);
            let ex = moves.candidates(grid, cur, prev, dist, |c| v.contains(c), &mut cand);
            if cand.is_empty() {
                return (None, ex.fate());
            }
            let s = t.state(cur, m_in);
            let best = argmax(rng, cand.iter().map(|c| t.at(s, c.m)));
            let best = cand[best];
            dist += best.edge.dist_km;
            cur = best.edge.to as usize;
            m_in = best.m;
            path.push(cur);
            visited.insert(cur);
            if cur == grid.dest {
                return (Some(path), Fate::Arrived);
            }
        }
        (None, Fate::StepMax)
    }
}

/// The index of the greatest value, ties broken uniformly at random (a
/// reservoir of one: one draw per tie met).
#[inline]
fn argmax(rng: &mut ChaCha8Rng, values: impl Iterator<Item = f64>) -> usize {
    let (mut best, mut best_v, mut ties) = (0, f64::NEG_INFINITY, 0u32);
    for (i, v) in values.enumerate() {
        if v > best_v || ties == 0 {
            (best, best_v, ties) = (i, v, 1);
        } else if v == best_v {
            ties += 1;
            if rng.random_range(0..ties) == 0 {
                best = i;
            }
        }
    }
    best
}

/// What the episodes of a run share: the grid and its moves, the
/// parameters, the discount, the exploring starts, the step limit, and two
/// buffers of actions (so an episode allocates nothing).
struct Training<'a> {
    grid: &'a PlanningGrid,
    moves: &'a Moves,
    p: &'a QlearnParams,
    gamma: f64,
    starts: Vec<u32>,
    max_steps: usize,
    acts: Vec<usize>,
    next_acts: Vec<usize>,
}

impl Qlearn {
    /// One episode: from an exploring start (or the start), epsilon-greedy
    /// moves, each applying the one-step Q-learning update, until the walk
    /// ends, revisits a cell or runs out of steps.
    fn episode(&self, tr: &mut Training<'_>, t: &mut Table, visited: &mut Visited, rng: &mut ChaCha8Rng) {
        let (p, n) = (tr.p, tr.grid.n_moves());
        let (mut cell, mut m_in) = if !tr.starts.is_empty() && rng.random::<f64>() < p.random_start_share {
            (
                tr.starts[rng.random_range(0..tr.starts.len())] as usize,
                rng.random_range(0..n),
            )
        } else {
            (tr.grid.start, n)
        };
        visited.clear();
        visited.insert(cell);
        for _ in 0..tr.max_steps {
            actions(tr.grid, cell, m_in, &mut tr.acts);
            if tr.acts.is_empty() {
                break;
            }
            let s = t.state(cell, m_in);
            let a = if rng.random::<f64>() < p.epsilon {
                tr.acts[rng.random_range(0..tr.acts.len())]
            } else {
                tr.acts[argmax(rng, tr.acts.iter().map(|&a| t.at(s, a)))]
            };
            let (r, next) = self.transition(tr.grid, tr.moves, cell, a);
            let target = match next {
                None => r,
                Some(to) => {
                    let s2 = t.state(to, a);
                    actions(tr.grid, to, a, &mut tr.next_acts);
                    let v = tr
                        .next_acts
                        .iter()
                        .map(|&a2| t.at(s2, a2))
                        .fold(f64::NEG_INFINITY, f64::max);
                    r + tr.gamma * if v.is_finite() { v } else { p.reward_infeasible }
                }
            };
            let qi = t.index(s, a);
            t.q[qi] += p.alpha * (target - t.q[qi]);
            let Some(to) = next else { break };
            if visited.contains(to) {
                break;
            }
            visited.insert(to);
            cell = to;
            m_in = a;
        }
    }
}

impl Planner for Qlearn {
    fn name(&self) -> &'static str {
        match self.reward {
            Reward::Paper => "qlearn",
            Reward::Time => "qlearn-time",
        }
    }

    fn plan(&mut self, grid: &PlanningGrid, seed: u64, ctl: &mut RunCtl<'_>) -> Outcome {
        let p = self.params.clone();
        let n = grid.n_moves();
        let moves = Moves::new(grid);
        let gamma = match self.reward {
            Reward::Paper => p.gamma,
            Reward::Time => p.time_gamma,
        };
        let mut t = Table::new(grid);
        let mut tr = Training {
            grid,
            moves: &moves,
            p: &p,
            gamma,
            // Cells an exploring start may begin at: those with an edge out.
            starts: (0..grid.n_cells())
                .filter(|&c| c != grid.dest && (0..n).any(|m| grid.edge(c, m).is_some()))
                .map(|c| c as u32)
                .collect(),
            max_steps: walk::step_max(grid, p.max_steps),
            acts: Vec::with_capacity(n),
            next_acts: Vec::with_capacity(n),
        };
        let batches = p.episodes.div_ceil(p.batch);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut visited = Visited::new(grid.n_cells());
        let mut best: Option<Found> = None;
        let mut status = Status::Done;
        let mut iterations = 0;
        let mut last_fates = Fates::default();
        let mut done_episodes = 0;
        for it in 1..=batches {
            if ctl.cancelled() {
                status = Status::Cancelled;
                break;
            }
            let in_batch = p.batch.min(p.episodes - done_episodes);
            for _ in 0..in_batch {
                self.episode(&mut tr, &mut t, &mut visited, &mut rng);
            }
            done_episodes += in_batch;
            let (path, fate) = self.greedy(grid, &moves, &t, &mut visited, &mut rng);
            let mut fates = Fates::default();
            fates.add(fate);
            // The policy's path now: the run's result so far.
            best = path.map(|path| Found {
                timing: None,
                eval: grid.evaluate(&path),
                path,
                iteration: it,
            });
            iterations = it;
            last_fates = fates;
            ctl.report(&Progress {
                iteration: it,
                total: batches,
                best: best.as_ref(),
                iteration_best: best.as_ref(),
                fates,
                distinct: usize::from(best.is_some()),
                soil: None,
                visits: None,
            });
        }
        Outcome {
            algorithm: self.name(),
            variant: self.variant(),
            status: status.or_no_path(&best),
            best,
            iterations,
            last_fates,
            work: done_episodes as u64,
            proven_optimal: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::testgrid;

    fn small() -> QlearnParams {
        QlearnParams {
            episodes: 3000,
            batch: 300,
            ..QlearnParams::default()
        }
    }

    #[test]
    fn greedy_paths_are_feasible_and_runs_repeat() {
        let mut found = [0, 0];
        for seed in 0..20 {
            let Some(g) = testgrid::random(seed, 7, 9, 0.15, testgrid::params(45.0, 4000.0, 8)) else {
                continue;
            };
            for (k, reward) in [Reward::Paper, Reward::Time].into_iter().enumerate() {
                let out = super::super::run(&mut Qlearn::new(small(), reward), &g, seed);
                let again = super::super::run(&mut Qlearn::new(small(), reward), &g, seed);
                assert_eq!(out.best, again.best);
                assert_eq!(out.iterations, 10);
                if let Some(f) = &out.best {
                    found[k] += 1;
                    assert!(f.eval.feasible(), "seed {seed}: {:?}", f.eval);
                }
            }
        }
        assert!(found[0] > 10 && found[1] > 10, "{found:?}");
    }

    #[test]
    fn the_time_reward_learns_the_optimum_on_small_grids() {
        // Enough episodes on a 6 x 8 grid: minus the flight time as reward
        // converges to the least time to go, so the greedy path is the
        // optimum whenever the optimum's path is simple (it is here).
        let p = QlearnParams {
            episodes: 20000,
            batch: 20000,
            ..QlearnParams::default()
        };
        let (mut exact, mut tried) = (0, 0);
        for seed in 0..12 {
            let Some(g) = testgrid::random(seed, 6, 8, 0.1, testgrid::params(45.0, 4000.0, 8)) else {
                continue;
            };
            let opt = super::super::run(&mut super::super::optimal::Optimal::new(Default::default()), &g, 0);
            let Some(o) = opt.best else { continue };
            tried += 1;
            let out = super::super::run(&mut Qlearn::new(p.clone(), Reward::Time), &g, seed);
            let t = out.best.expect("a path").eval.metrics.flight_time_h;
            assert!(t >= o.eval.metrics.flight_time_h - 1e-9);
            exact += usize::from(t <= o.eval.metrics.flight_time_h * (1.0 + 1e-9));
        }
        assert!(tried >= 8 && exact * 10 >= tried * 9, "{exact} of {tried}");
    }
}
