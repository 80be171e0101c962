//! The planners' sections of a mission: `[iiwd]` (with its presets),
//! `[optimal]`, `[aco]`, `[ga]` and `[qlearn]`.

use super::*;

/// Which global soil update (24) IIWD uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GlobalUpdate {
    /// Formula (24) as printed: (1-rho) soil + rho 2 soil_IWD / (N (N-1)).
    Paper,
    /// Shah-Hosseini (2009): (1+rho) soil - rho soil_IWD / (N_IB - 1).
    Shah2009,
}

/// How formula (15) uses the difficulty h.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Selection {
    /// f(soil) / h times the goal term (default): risky, long moves are less
    /// likely, as the paper's text says.
    Inverse,
    /// f(soil) * h times the goal term, as formula (15) is printed.
    Literal,
}

/// How IIWD's goal-directed term measures progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GoalMeasure {
    /// Decrease of the least length to go over the move graph.
    Path,
    /// Decrease of the great-circle distance to the destination.
    GreatCircle,
    /// No goal-directed term (the paper gives none).
    None,
}

/// What a 4D/3D heuristic's goal term along the graph (`goal = "path"`, and
/// GA's walks) measures progress on; the frozen grid's planners always use
/// the length.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GoalBound {
    /// The least time to go: the 4D optimum's exact bound (default).
    #[default]
    Time,
    /// The least length to go, as on the frozen grid: no reading of the
    /// optimum's bound, so a comparison measures the algorithm.
    Length,
}

/// Which IIWD a mission starts from; the mission's own keys override it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The algorithm as the paper prints it: no goal-directed term, epsilon
    /// 0.01, formula (15) with h as printed, candidates by C1-C5, the turn
    /// limit and the distance flown so far only; no exact search anywhere.
    Paper,
    /// wxplan's default: the goal-directed term along the least length to
    /// go (beta 8), epsilon 100, 1/h, the exact range and trap filter.
    Wxplan,
}

/// Which moves IIWD's drops may take, beyond the edges of the graph, the
/// turn limit and the cells they have not visited: the range test C3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Prune {
    /// Distance flown + step + least length to go over the move graph <=
    /// L_max; a move into a turn-limit trap (no continuation reaches the
    /// destination) is ruled out too. Runs the exact backward search.
    Exact,
    /// Distance flown + step + great-circle distance to the destination <=
    /// L_max.
    GreatCircle,
    /// Distance flown + step <= L_max: the distance flown so far only.
    None,
}

impl Preset {
    pub fn name(self) -> &'static str {
        match self {
            Preset::Paper => "paper",
            Preset::Wxplan => "wxplan",
        }
    }
}

/// Defines [`IiwdParams`] and the keys of the `[iiwd]` section (each
/// optional, over the preset's value) from one list of fields.
macro_rules! iiwd_params {
    ($( $(#[$doc:meta])* $name:ident : $ty:ty, )*) => {
        /// IIWD parameters: the paper's section V values are the defaults.
        /// A mission's `[iiwd]` section starts from `preset` (default
        /// `wxplan`) and overrides it key by key.
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(from = "IiwdKeys")]
        pub struct IiwdParams {
            /// The preset the keys were read over (`paper` or `wxplan`).
            pub preset: Preset,
            $( $(#[$doc])* pub $name: $ty, )*
        }

        /// The `[iiwd]` section as written: every key optional.
        #[derive(Debug, Default, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        struct IiwdKeys {
            preset: Option<Preset>,
            $( $name: Option<$ty>, )*
        }

        impl From<IiwdKeys> for IiwdParams {
            fn from(k: IiwdKeys) -> IiwdParams {
                let mut p = IiwdParams::preset(k.preset.unwrap_or(Preset::Wxplan));
                $( if let Some(v) = k.$name { p.$name = v; } )*
                p
            }
        }
    };
}

iiwd_params! {
    /// N_IWD, drops per iteration. Default 50.
    n_iwd: usize,
    /// I_max, iterations. Default 500.
    i_max: usize,
    /// Initial drop velocity v_ini (km/h). Default 120.
    v_ini: f64,
    /// Initial soil on every edge. Default 1000.
    soil_init: f64,
    /// Initial soil carried by a drop. Default 0.
    soil_iwd_init: f64,
    a_v: f64,
    b_v: f64,
    c_v: f64,
    /// Local soil update rho_n of formula (20). Default 0.8.
    rho_n: f64,
    a_s: f64,
    b_s: f64,
    c_s: f64,
    /// Global soil update rho of formula (24) (not given by the paper).
    /// Default 0.9, as in the original IWD.
    rho: f64,
    /// epsilon of f = 1 / (epsilon + g(soil)). wxplan 100 (see README), paper 0.01.
    epsilon: f64,
    /// `paper` or `shah2009` (default: see README for the measurement).
    global_update: GlobalUpdate,
    /// `inverse` (wxplan) or `literal` (paper).
    selection: Selection,
    /// beta of the goal-directed term exp(beta (progress / step - 1)), when
    /// there is one. Default 8.
    goal_beta: f64,
    /// How progress toward the destination is measured: `path` (the least
    /// length to go round blocked cells under the turn limit, wxplan),
    /// `great-circle` (straight-line distance, blind to obstacles) or
    /// `none` (no goal-directed term, paper).
    goal: GoalMeasure,
    /// On the time-dependent graph: `time` or `length` ([`GoalBound`]).
    goal_bound: GoalBound,
    /// The range test of the candidate moves: `exact` (wxplan),
    /// `great-circle` or `none` (the distance flown so far, paper).
    prune: Prune,
    /// Step_max, the most moves a drop may make; 0 picks 4 (rows + cols).
    step_max: usize,
    /// Whether soil enters selection at all (false: the goal-directed
    /// sampling alone, the yardstick for what the soil adds). Default true.
    use_soil: bool,
}

impl IiwdParams {
    /// The parameters of a preset: the paper's section V numbers in both,
    /// and the preset's ingredients.
    pub fn preset(preset: Preset) -> IiwdParams {
        let wxplan = IiwdParams {
            preset: Preset::Wxplan,
            n_iwd: 50,
            i_max: 500,
            v_ini: 120.0,
            soil_init: 1000.0,
            soil_iwd_init: 0.0,
            a_v: 1.0,
            b_v: 0.01,
            c_v: 1.0,
            rho_n: 0.8,
            a_s: 1.0,
            b_s: 0.01,
            c_s: 1.0,
            rho: 0.9,
            epsilon: 100.0,
            global_update: GlobalUpdate::Paper,
            selection: Selection::Inverse,
            goal_beta: 8.0,
            goal: GoalMeasure::Path,
            goal_bound: GoalBound::Time,
            prune: Prune::Exact,
            step_max: 0,
            use_soil: true,
        };
        match preset {
            Preset::Wxplan => wxplan,
            Preset::Paper => wxplan.literal(),
        }
    }

    /// The algorithm as printed with these parameters' budget and constants
    /// (drops, iterations, Step_max, soils, a_v..c_s, rho_n, rho): the
    /// `paper` preset's ingredients over them, whatever they were.
    pub fn literal(&self) -> IiwdParams {
        IiwdParams {
            preset: Preset::Paper,
            epsilon: 0.01,
            global_update: GlobalUpdate::Paper,
            selection: Selection::Literal,
            goal: GoalMeasure::None,
            prune: Prune::None,
            use_soil: true,
            ..self.clone()
        }
    }

    /// Whether these settings differ from their preset's in an ingredient
    /// (goal term, filter, soil, selection, epsilon, global update).
    pub fn departs_from_preset(&self) -> bool {
        let base = IiwdParams::preset(self.preset);
        (self.goal, self.prune, self.use_soil, self.selection, self.global_update)
            != (base.goal, base.prune, base.use_soil, base.selection, base.global_update)
            || self.epsilon != base.epsilon
            || (self.goal != GoalMeasure::None && self.goal_beta != base.goal_beta)
    }
}

impl Default for IiwdParams {
    fn default() -> Self {
        IiwdParams::preset(Preset::Wxplan)
    }
}

/// Effort limit of the exact optimum's branch and bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimalParams {
    /// Most search nodes the branch and bound may expand. Default 20 000 000.
    pub max_expansions: u64,
}

impl Default for OptimalParams {
    fn default() -> Self {
        OptimalParams {
            max_expansions: 20_000_000,
        }
    }
}

/// Which ant deposits pheromone after an iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Deposit {
    /// The iteration's fastest ant (default).
    IterationBest,
    /// The fastest path found so far.
    BestSoFar,
}

/// Ant colony optimisation (the `aco` baseline). The defaults give it the
/// same budget as IIWD's (50 walkers x 500 iterations).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AcoParams {
    /// Ants per iteration. Default 50.
    pub n_ants: usize,
    /// Iterations. Default 500.
    pub iterations: usize,
    /// Exponent of the pheromone in the move probability. Default 1.
    pub alpha: f64,
    /// Exponent of the desirability 1 / (h / ground speed), the flight time
    /// weighted by risk as formula (17) weights length. Default 2.
    pub beta: f64,
    /// beta of the goal-directed term, as IIWD's `goal_beta`. Default 8.
    pub goal_beta: f64,
    /// How progress toward the destination is measured, as IIWD's `goal`.
    /// Default `path`.
    pub goal: GoalMeasure,
    /// On the time-dependent graph: `time` or `length` ([`GoalBound`]).
    pub goal_bound: GoalBound,
    /// Evaporation rate per iteration, 0..1. Default 0.1.
    pub rho: f64,
    /// Deposit scale: the depositing ant adds q * T_lb / T on each edge of
    /// its path (T its flight time, T_lb the least time to go at the start).
    /// Default 1.
    pub q: f64,
    /// Initial pheromone on every edge. Default 1.
    pub tau_init: f64,
    /// Pheromone bounds (MAX-MIN ant system), so that no edge becomes
    /// impossible or certain. Default 0.1 and 10.
    pub tau_min: f64,
    pub tau_max: f64,
    /// `iteration-best` (default) or `best-so-far`.
    pub deposit: Deposit,
    /// Most moves an ant may make; 0 picks 4 (rows + cols).
    pub step_max: usize,
}

impl Default for AcoParams {
    fn default() -> Self {
        AcoParams {
            n_ants: 50,
            iterations: 500,
            alpha: 1.0,
            beta: 2.0,
            goal_beta: 8.0,
            goal: GoalMeasure::Path,
            goal_bound: GoalBound::Time,
            rho: 0.1,
            q: 1.0,
            tau_init: 1.0,
            tau_min: 0.1,
            tau_max: 10.0,
            deposit: Deposit::IterationBest,
            step_max: 0,
        }
    }
}

/// The genetic algorithm over paths (the `ga` baseline). The defaults give
/// it the same budget as IIWD's (50 individuals x 500 generations).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaParams {
    /// Individuals. Default 50.
    pub population: usize,
    /// Generations. Default 500.
    pub generations: usize,
    /// Probability that two parents are crossed (else copied). Default 0.9.
    pub crossover_rate: f64,
    /// Probability that a child is mutated. Default 0.3.
    pub mutation_rate: f64,
    /// Tournament size of parent selection. Default 3.
    pub tournament: usize,
    /// The best individuals carried over unchanged. Default 2.
    pub elite: usize,
    /// Most moves of the path a mutation re-routes. Default 8.
    pub segment_max: usize,
    /// beta of the goal-directed term of the random walks that make the
    /// first population and of the local re-routing. Default 8.
    pub init_beta: f64,
    /// Walks tried per individual of the first population. Default 20.
    pub init_tries: usize,
    /// On the time-dependent graph: `time` or `length` ([`GoalBound`]).
    pub goal_bound: GoalBound,
    /// Most moves of a walk of the first population; 0 picks 4 (rows + cols).
    pub step_max: usize,
}

impl Default for GaParams {
    fn default() -> Self {
        GaParams {
            population: 50,
            generations: 500,
            crossover_rate: 0.9,
            mutation_rate: 0.3,
            tournament: 3,
            elite: 2,
            segment_max: 8,
            init_beta: 8.0,
            init_tries: 20,
            goal_bound: GoalBound::Time,
            step_max: 0,
        }
    }
}

/// Tabular Q-learning over (cell, incoming move) (the `qlearn` and
/// `qlearn-time` baselines).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QlearnParams {
    /// Training episodes. Default 200000.
    pub episodes: usize,
    /// Episodes per reported iteration; the greedy path is taken after each
    /// batch. Default 2000.
    pub batch: usize,
    /// Learning rate, 0..1. Default 1 (transitions and rewards are
    /// deterministic, so a full step is an exact Bellman backup).
    pub alpha: f64,
    /// Discount of the paper's reward, 0..1 (exclusive of 1). Default 0.99.
    pub gamma: f64,
    /// Discount of the minus-flight-time reward, 0..1. Default 1.
    pub time_gamma: f64,
    /// Exploration rate of the epsilon-greedy training. Default 0.1.
    pub epsilon: f64,
    /// The paper's reward for entering a feasible cell. Default 1.
    pub reward_feasible: f64,
    /// The reward for arriving at the destination (paper's reward). Must
    /// exceed reward_feasible / (1 - gamma), or wandering forever would be
    /// worth more than arriving. Default 1000.
    pub reward_goal: f64,
    /// The reward for a move into an infeasible cell (Ic/100 > 0.5, DoR > 2,
    /// no data) or a turn-limit trap; it ends the episode. Default -100.
    pub reward_infeasible: f64,
    /// Share of episodes that start at a random state rather than at the
    /// start (exploring starts). Default 0.9.
    pub random_start_share: f64,
    /// Most moves of an episode; 0 picks 4 (rows + cols).
    pub max_steps: usize,
}

impl Default for QlearnParams {
    fn default() -> Self {
        QlearnParams {
            episodes: 200_000,
            batch: 2000,
            alpha: 1.0,
            gamma: 0.99,
            time_gamma: 1.0,
            epsilon: 0.1,
            reward_feasible: 1.0,
            reward_goal: 1000.0,
            reward_infeasible: -100.0,
            random_start_share: 0.9,
            max_steps: 0,
        }
    }
}
