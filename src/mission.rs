//! Missions: what to fly, where, when, with which UAV and planner settings.
//!
//! A mission is a TOML file. Every field has a default (documented on the
//! field and in the README); an unknown or mistyped key is an error naming
//! the file, the key and its line.

use std::path::{Path, PathBuf};

use chrono::{DateTime, Utc};
use serde::{Deserialize, Serialize};

use crate::geo::Bounds;
use crate::meteo::{RiskReading, WindModel};

/// A mission file's contents.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mission {
    /// Short name, shown on the status line. Default: the file stem.
    pub name: String,
    /// One line on what the mission is for.
    pub description: String,
    pub route: Route,
    pub grid: GridSpec,
    pub uav: Uav,
    pub weather: WeatherSpec,
    pub iiwd: IiwdParams,
    pub optimal: OptimalParams,
    pub aco: AcoParams,
    pub ga: GaParams,
    pub qlearn: QlearnParams,
    pub limits: Limits,
    pub smoothing: SmoothingParams,
    pub flight: FlightParams,
    /// Exports: firmware, altitude reference, waypoint limits.
    pub export: crate::export::ExportParams,
    /// `[planning]`: frozen or evolving weather (see `evolve`).
    pub planning: crate::evolve::PlanningParams,
    /// Where the file was read from; paths in the mission are relative to it.
    #[serde(skip)]
    pub source_path: Option<PathBuf>,
}

/// A named point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Place {
    #[serde(default)]
    pub name: String,
    /// Latitude, degrees north.
    pub lat: f64,
    /// Longitude, degrees east.
    pub lon: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Route {
    /// Take-off point. Default: KMG (102.50E, 25.00N).
    pub start: Place,
    /// Destination. Default: DLC (121.54E, 38.96N).
    pub dest: Place,
    /// Flight altitude (m, geopotential). Default 6000.
    pub altitude_m: f64,
    /// Take-off time, RFC 3339 (a TOML date-time or a string). Default
    /// 2020-05-26T00:00:00Z.
    #[serde(with = "toml_time")]
    pub takeoff: DateTime<Utc>,
    /// Flight levels (m) the plan may choose between, increasing; must hold
    /// `altitude_m`, where the flight starts. Absent (default): level
    /// flight at `altitude_m`.
    pub levels_m: Option<Vec<f64>>,
    /// Most level changes (one step up or down `levels_m` each). Default 4.
    pub max_level_changes: usize,
}

impl Default for Route {
    fn default() -> Self {
        Route {
            start: Place {
                name: "KMG".into(),
                lat: 25.00,
                lon: 102.50,
            },
            dest: Place {
                name: "DLC".into(),
                lat: 38.96,
                lon: 121.54,
            },
            altitude_m: 6000.0,
            takeoff: default_takeoff(),
            levels_m: None,
            max_level_changes: 4,
        }
    }
}

pub fn default_takeoff() -> DateTime<Utc> {
    DateTime::parse_from_rfc3339("2020-05-26T00:00:00Z")
        .map(|t| t.with_timezone(&Utc))
        .unwrap_or_default()
}

/// The planning grid's extent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridSpec {
    /// Southern edge (degrees). Default: 3 degrees south of the southernmost
    /// endpoint, snapped to the resolution.
    pub lat_min: Option<f64>,
    /// Northern edge. Default: 3 degrees north of the northernmost endpoint.
    pub lat_max: Option<f64>,
    /// Western edge. Default: 3 degrees west of the westernmost endpoint.
    pub lon_min: Option<f64>,
    /// Eastern edge. Default: 3 degrees east of the easternmost endpoint.
    pub lon_max: Option<f64>,
    /// Margin (degrees) used for the edges that are not given. Default 3.
    pub margin_deg: f64,
    /// Cell size (degrees). Default 0.25.
    pub resolution_deg: f64,
    /// 8 (neighbours) or 16 (neighbours and knight moves). Default 8.
    pub moves: u8,
    /// Whether start and destination may lie in an icing or convective cell.
    /// Default false: such an endpoint is an error.
    pub exempt_endpoints: bool,
}

impl Default for GridSpec {
    fn default() -> Self {
        GridSpec {
            lat_min: None,
            lat_max: None,
            lon_min: None,
            lon_max: None,
            margin_deg: 3.0,
            resolution_deg: 0.25,
            moves: 8,
            exempt_endpoints: false,
        }
    }
}

/// The UAV's performance limits (constraints C1-C3) and airspeed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Uav {
    /// Airspeed V of formula (12), km/h. Default 120 (the paper's v_ini).
    pub airspeed_kmh: f64,
    /// C1 minimum step, km. Default 10.
    pub p_min_km: f64,
    /// C2 maximum turn between consecutive moves, degrees. Default 45.
    pub phi_max_deg: f64,
    /// C3 maximum range, km. Default 4000.
    pub l_max_km: f64,
    /// `paper` (formula 12, default) or `triangle` (exact wind triangle).
    pub wind_model: WindModel,
    /// `fraction` (Ic/100 in formula 18, default) or `literal`.
    pub risk_reading: RiskReading,
    /// Climb and descent rate for level changes (m/s). Default 5.
    pub climb_rate_ms: f64,
}

impl Default for Uav {
    fn default() -> Self {
        Uav {
            airspeed_kmh: 120.0,
            p_min_km: 10.0,
            phi_max_deg: 45.0,
            l_max_km: 4000.0,
            wind_model: WindModel::Paper,
            risk_reading: RiskReading::Fraction,
            climb_rate_ms: 5.0,
        }
    }
}

/// Where the weather comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WeatherSpec {
    /// `synthetic` (default, embedded) or `grib`.
    pub source: SourceKind,
    /// Seed of the synthetic weather. Default 2020.
    pub seed: u64,
    /// GRIB2 files, relative to the mission file (for `source = "grib"`).
    pub files: Vec<PathBuf>,
}

impl Default for WeatherSpec {
    fn default() -> Self {
        WeatherSpec {
            source: SourceKind::Synthetic,
            seed: 2020,
            files: Vec::new(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SourceKind {
    Synthetic,
    Grib,
}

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

/// The cell sizes a grid may have (degrees): 0.001 (about 110 m) to 10.
pub const RESOLUTION_RANGE_DEG: (f64, f64) = (0.001, 10.0);
/// The largest margin (degrees) round the route.
pub const MAX_MARGIN_DEG: f64 = 90.0;

/// The largest value of each count of the mission's core sections and of an
/// events file (the README's "Limits" section lists the same; the planners'
/// are in `planner::limits`).
pub const CORE_COUNT_MAXIMA: [(&str, usize); 6] = [
    ("smoothing.samples_per_segment", 1_000),
    ("flight.replan_i_max", 100_000),
    ("flight.stall_steps", 10_000),
    ("flight.max_steps", 1_000_000),
    ("events.hazard", 1_000),
    ("events.forecast_h", 1_000),
];

/// The maximum of a core count (`None` for a field without one).
pub fn core_count_max(field: &str) -> Option<usize> {
    CORE_COUNT_MAXIMA.iter().find(|(f, _)| *f == field).map(|&(_, m)| m)
}

/// Budgets of a run (`[limits]`): see the README's "Limits" section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Working memory a planner run may use on top of the grid (MiB),
    /// estimated before it starts; a run estimated above it is refused.
    /// Default 2048, at most 1048576.
    pub memory_mb: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            memory_mb: crate::planner::limits::DEFAULT_MEMORY_MB,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SmoothingParams {
    /// Points of the smoothed curve per path segment. Default 8.
    pub samples_per_segment: usize,
}

impl Default for SmoothingParams {
    fn default() -> Self {
        SmoothingParams { samples_per_segment: 8 }
    }
}

/// The simulated flight: replanning and the virtual potential field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlightParams {
    /// Hours between forecast products. Default 3.
    pub forecast_every_h: f64,
    /// I_max of the replans in flight; 0 uses `iiwd.i_max`. Default 0.
    pub replan_i_max: usize,
    /// Whether a replan starts from the previous run's soil. Default true.
    pub warm_start: bool,
    /// k_att of formula (27), per km. Default 1.
    pub k_att: f64,
    /// k_rep of formula (25), km^3. Default 2e7.
    pub k_rep: f64,
    /// Extra distance (km) beyond a hazard's core that replans keep clear
    /// of; 0 uses half a cell diagonal plus 10 km. Default 0.
    pub clearance_km: f64,
    /// Avoidance steps without getting closer to the destination before the
    /// UAV counts as stalled and asks for a replan. Default 6.
    pub stall_steps: usize,
    /// Most steps a flight may take before it is abandoned. Default 5000.
    pub max_steps: usize,
    /// Rough sensing (`flight::sensing`): the UAV senses a sudden hazard
    /// once within this distance (km) of its influence region. Absent
    /// (default): every hazard is sensed the moment it appears. At most
    /// [`MAX_SENSING_RANGE_KM`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensing_range_km: Option<f64>,
    /// The most the sensed centre of a hazard lies from the true one (km),
    /// drawn uniformly over that disc. Default 0, at most
    /// [`MAX_POSITION_ERROR_KM`].
    pub position_error_km: f64,
    /// The most the sensed radius and core differ from the true ones, in
    /// percent, drawn uniformly. Default 0, at most [`MAX_RADIUS_ERROR_PCT`].
    pub radius_error_pct: f64,
}

/// The largest `[flight] sensing_range_km` (half the Earth's circumference).
pub const MAX_SENSING_RANGE_KM: f64 = 20_000.0;
/// The largest `[flight] position_error_km`.
pub const MAX_POSITION_ERROR_KM: f64 = 1_000.0;
/// The largest `[flight] radius_error_pct` (a sensed radius stays positive).
pub const MAX_RADIUS_ERROR_PCT: f64 = 90.0;

impl Default for FlightParams {
    fn default() -> Self {
        FlightParams {
            forecast_every_h: 3.0,
            replan_i_max: 0,
            warm_start: true,
            k_att: 1.0,
            k_rep: 2.0e7,
            clearance_km: 0.0,
            stall_steps: 6,
            max_steps: 5000,
            sensing_range_km: None,
            position_error_km: 0.0,
            radius_error_pct: 0.0,
        }
    }
}

/// A mission that could not be read, with where and why.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// The file could not be read (not a regular file, too large, not text).
    #[error(transparent)]
    Read(#[from] crate::files::read::ReadError),
    #[error("{path}:{line}:{col}: {message}")]
    Parse {
        path: String,
        line: usize,
        col: usize,
        message: String,
    },
    #[error("{path}: {field}: {message}")]
    Invalid {
        path: String,
        field: String,
        message: String,
    },
}

impl Mission {
    /// Reads and validates a mission file.
    pub fn load(path: &Path) -> Result<Mission, MissionError> {
        let text = crate::files::read::text(path, crate::files::read::Kind::Mission)?;
        let mut m = Mission::parse(&text, &path.display().to_string())?;
        if m.name.is_empty() {
            m.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        m.source_path = Some(path.to_path_buf());
        Ok(m)
    }

    /// Parses and validates mission text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Mission, MissionError> {
        let m: Mission = toml::from_str(text).map_err(|e| {
            let (line, col, message) = toml_failure(text, &e);
            MissionError::Parse {
                path: origin.to_string(),
                line,
                col,
                message,
            }
        })?;
        m.validate(origin)?;
        Ok(m)
    }

    fn validate(&self, origin: &str) -> Result<(), MissionError> {
        let bad = |field: &str, message: String| MissionError::Invalid {
            path: origin.to_string(),
            field: field.to_string(),
            message: crate::plain::short_numbers(&crate::plain::escape(&message)),
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("expected a positive number, got {v}")))
            }
        };
        for (field, p) in [("route.start", &self.route.start), ("route.dest", &self.route.dest)] {
            if !(p.lat.is_finite() && (-90.0..=90.0).contains(&p.lat)) {
                return Err(bad(
                    &format!("{field}.lat"),
                    format!("expected a latitude in -90..90, got {}", p.lat),
                ));
            }
            if !(p.lon.is_finite() && (-180.0..=360.0).contains(&p.lon)) {
                return Err(bad(
                    &format!("{field}.lon"),
                    format!("expected a longitude in -180..360, got {}", p.lon),
                ));
            }
        }
        if !self.route.altitude_m.is_finite() || self.route.altitude_m < 0.0 || self.route.altitude_m > 20000.0 {
            return Err(bad(
                "route.altitude_m",
                format!("expected an altitude in 0..20000 m, got {}", self.route.altitude_m),
            ));
        }
        self.validate_grid(&bad)?;
        if self.grid.moves != 8 && self.grid.moves != 16 {
            return Err(bad("grid.moves", format!("expected 8 or 16, got {}", self.grid.moves)));
        }
        positive("uav.airspeed_kmh", self.uav.airspeed_kmh)?;
        if !(self.uav.p_min_km.is_finite() && self.uav.p_min_km >= 0.0) {
            return Err(bad(
                "uav.p_min_km",
                format!("expected a distance >= 0, got {}", self.uav.p_min_km),
            ));
        }
        if !(self.uav.phi_max_deg.is_finite() && (0.0..=180.0).contains(&self.uav.phi_max_deg)) {
            return Err(bad(
                "uav.phi_max_deg",
                format!("expected an angle in 0..180, got {}", self.uav.phi_max_deg),
            ));
        }
        positive("uav.l_max_km", self.uav.l_max_km)?;
        let p = &self.iiwd;
        if p.n_iwd == 0 {
            return Err(bad("iiwd.n_iwd", "expected at least 1 drop".into()));
        }
        if p.i_max == 0 {
            return Err(bad("iiwd.i_max", "expected at least 1 iteration".into()));
        }
        for (field, v) in [("iiwd.rho_n", p.rho_n), ("iiwd.rho", p.rho)] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(bad(field, format!("expected a number in 0..1, got {v}")));
            }
        }
        for (field, v) in [
            ("iiwd.epsilon", p.epsilon),
            ("iiwd.a_v", p.a_v),
            ("iiwd.b_v", p.b_v),
            ("iiwd.c_v", p.c_v),
            ("iiwd.a_s", p.a_s),
            ("iiwd.b_s", p.b_s),
            ("iiwd.c_s", p.c_s),
            ("iiwd.goal_beta", p.goal_beta),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, format!("expected a non-negative number, got {v}")));
            }
        }
        if p.b_s == 0.0 && p.c_s == 0.0 {
            return Err(bad(
                "iiwd.b_s",
                "b_s and c_s cannot both be 0 (formula 21 divides by them)".into(),
            ));
        }
        if p.b_v == 0.0 && p.c_v == 0.0 {
            return Err(bad(
                "iiwd.b_v",
                "b_v and c_v cannot both be 0 (formula 19 divides by them)".into(),
            ));
        }
        if !(p.soil_init.is_finite() && p.v_ini.is_finite() && p.soil_iwd_init.is_finite()) {
            return Err(bad("iiwd.soil_init", "expected finite numbers".into()));
        }
        self.validate_baselines(&bad)?;
        self.validate_counts(&bad)?;
        crate::evolve::config::validate(self).map_err(|(f, msg)| bad(&f, msg))?;
        if self.weather.source == SourceKind::Grib && self.weather.files.is_empty() {
            return Err(bad(
                "weather.files",
                "expected at least one GRIB2 file for source = \"grib\"".into(),
            ));
        }
        let f = &self.flight;
        if !(f.forecast_every_h.is_finite() && f.forecast_every_h > 0.0) {
            return Err(bad(
                "flight.forecast_every_h",
                format!("expected positive hours, got {}", f.forecast_every_h),
            ));
        }
        for (field, v) in [
            ("flight.k_att", f.k_att),
            ("flight.k_rep", f.k_rep),
            ("flight.clearance_km", f.clearance_km),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, format!("expected a non-negative number, got {v}")));
            }
        }
        for (field, v, max, unit) in [
            (
                "flight.sensing_range_km",
                f.sensing_range_km.unwrap_or(0.0),
                MAX_SENSING_RANGE_KM,
                "km",
            ),
            (
                "flight.position_error_km",
                f.position_error_km,
                MAX_POSITION_ERROR_KM,
                "km",
            ),
            ("flight.radius_error_pct", f.radius_error_pct, MAX_RADIUS_ERROR_PCT, "%"),
        ] {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err(bad(field, format!("expected a number in 0..{max} {unit}, got {v}")));
            }
        }
        let counts = [
            ("smoothing.samples_per_segment", self.smoothing.samples_per_segment, 1),
            ("flight.replan_i_max", f.replan_i_max, 0),
            ("flight.stall_steps", f.stall_steps, 0),
            ("flight.max_steps", f.max_steps, 1),
        ];
        for (field, v, min) in counts {
            let max = core_count_max(field).unwrap_or(usize::MAX);
            if !(min..=max).contains(&v) {
                return Err(bad(field, format!("expected a count in {min}..{max}, got {v}")));
            }
        }
        self.export.validate().map_err(|(field, message)| bad(field, message))?;
        Ok(())
    }

    /// The `[grid]` section: every number finite and in range, so the grid
    /// it spans is one the planner can build (at most 2000 cells a side is
    /// checked when it is built).
    fn validate_grid(&self, bad: &dyn Fn(&str, String) -> MissionError) -> Result<(), MissionError> {
        let g = &self.grid;
        let (lo, hi) = RESOLUTION_RANGE_DEG;
        if !(g.resolution_deg.is_finite() && (lo..=hi).contains(&g.resolution_deg)) {
            return Err(bad(
                "grid.resolution_deg",
                format!("expected a cell size in {lo}..{hi} degrees, got {}", g.resolution_deg),
            ));
        }
        if !(g.margin_deg.is_finite() && (0.0..=MAX_MARGIN_DEG).contains(&g.margin_deg)) {
            return Err(bad(
                "grid.margin_deg",
                format!("expected a margin in 0..{MAX_MARGIN_DEG} degrees, got {}", g.margin_deg),
            ));
        }
        for (field, v) in [("grid.lat_min", g.lat_min), ("grid.lat_max", g.lat_max)] {
            if let Some(v) = v
                && !(v.is_finite() && (-90.0..=90.0).contains(&v))
            {
                return Err(bad(field, format!("expected a latitude in -90..90, got {v}")));
            }
        }
        for (field, v) in [("grid.lon_min", g.lon_min), ("grid.lon_max", g.lon_max)] {
            if let Some(v) = v
                && !(v.is_finite() && (-360.0..=360.0).contains(&v))
            {
                return Err(bad(field, format!("expected a longitude in -360..360, got {v}")));
            }
        }
        let b = self.grid_bounds();
        if b.lat_max <= b.lat_min {
            return Err(bad(
                "grid.lat_min",
                format!(
                    "expected a southern edge below the northern one, got {} and {}",
                    b.lat_min, b.lat_max
                ),
            ));
        }
        if !(b.lon_max > b.lon_min && b.lon_max - b.lon_min <= 360.0) {
            return Err(bad(
                "grid.lon_min",
                format!(
                    "expected a western edge below the eastern one, at most 360 degrees apart, got {} and {}",
                    b.lon_min, b.lon_max
                ),
            ));
        }
        Ok(())
    }

    /// The `[aco]`, `[ga]` and `[qlearn]` sections.
    fn validate_baselines(&self, bad: &dyn Fn(&str, String) -> MissionError) -> Result<(), MissionError> {
        let at_least = |field: &str, v: usize, min: usize, what: &str| {
            if v >= min {
                Ok(())
            } else {
                Err(bad(field, format!("expected at least {min} {what}, got {v}")))
            }
        };
        let non_negative = |field: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("expected a non-negative number, got {v}")))
            }
        };
        let unit = |field: &str, v: f64| {
            if v.is_finite() && (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(bad(field, format!("expected a number in 0..1, got {v}")))
            }
        };
        let a = &self.aco;
        at_least("aco.n_ants", a.n_ants, 1, "ant")?;
        at_least("aco.iterations", a.iterations, 1, "iteration")?;
        for (field, v) in [
            ("aco.alpha", a.alpha),
            ("aco.beta", a.beta),
            ("aco.goal_beta", a.goal_beta),
            ("aco.q", a.q),
        ] {
            non_negative(field, v)?;
        }
        unit("aco.rho", a.rho)?;
        for (field, v) in [
            ("aco.tau_init", a.tau_init),
            ("aco.tau_min", a.tau_min),
            ("aco.tau_max", a.tau_max),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(field, format!("expected a positive number, got {v}")));
            }
        }
        if a.tau_min > a.tau_max {
            return Err(bad(
                "aco.tau_min",
                format!("expected at most tau_max ({}), got {}", a.tau_max, a.tau_min),
            ));
        }
        let g = &self.ga;
        at_least("ga.population", g.population, 2, "individuals")?;
        at_least("ga.generations", g.generations, 1, "generation")?;
        at_least("ga.tournament", g.tournament, 1, "individual")?;
        at_least("ga.segment_max", g.segment_max, 2, "moves")?;
        at_least("ga.init_tries", g.init_tries, 1, "walk")?;
        if g.elite >= g.population {
            return Err(bad(
                "ga.elite",
                format!("expected fewer than the population ({}), got {}", g.population, g.elite),
            ));
        }
        unit("ga.crossover_rate", g.crossover_rate)?;
        unit("ga.mutation_rate", g.mutation_rate)?;
        non_negative("ga.init_beta", g.init_beta)?;
        let q = &self.qlearn;
        at_least("qlearn.episodes", q.episodes, 1, "episode")?;
        at_least("qlearn.batch", q.batch, 1, "episode")?;
        unit("qlearn.alpha", q.alpha)?;
        if q.alpha == 0.0 {
            return Err(bad("qlearn.alpha", "expected a learning rate above 0".into()));
        }
        unit("qlearn.epsilon", q.epsilon)?;
        unit("qlearn.time_gamma", q.time_gamma)?;
        unit("qlearn.random_start_share", q.random_start_share)?;
        if !(q.gamma.is_finite() && (0.0..1.0).contains(&q.gamma)) {
            return Err(bad(
                "qlearn.gamma",
                format!(
                    "expected a discount in 0..1 (1 excluded: a positive reward per cell would make wandering worth more than arriving), got {}",
                    q.gamma
                ),
            ));
        }
        for (field, v) in [
            ("qlearn.reward_feasible", q.reward_feasible),
            ("qlearn.reward_goal", q.reward_goal),
            ("qlearn.reward_infeasible", q.reward_infeasible),
        ] {
            if !v.is_finite() {
                return Err(bad(field, format!("expected a finite number, got {v}")));
            }
        }
        let wander = q.reward_feasible.max(0.0) / (1.0 - q.gamma);
        if q.reward_goal <= wander {
            return Err(bad(
                "qlearn.reward_goal",
                format!(
                    "expected more than reward_feasible / (1 - gamma) = {wander}, or a walk that never arrives is worth more than arriving; got {}",
                    q.reward_goal
                ),
            ));
        }
        if q.reward_infeasible >= 0.0 {
            return Err(bad(
                "qlearn.reward_infeasible",
                format!("expected a negative number, got {}", q.reward_infeasible),
            ));
        }
        Ok(())
    }

    /// Every planner count with its value, by field.
    pub fn planner_counts(&self) -> [(&'static str, u64); 16] {
        let (i, a, g, q) = (&self.iiwd, &self.aco, &self.ga, &self.qlearn);
        let n = |v: usize| v as u64;
        [
            ("iiwd.n_iwd", n(i.n_iwd)),
            ("iiwd.i_max", n(i.i_max)),
            ("iiwd.step_max", n(i.step_max)),
            ("optimal.max_expansions", self.optimal.max_expansions),
            ("aco.n_ants", n(a.n_ants)),
            ("aco.iterations", n(a.iterations)),
            ("aco.step_max", n(a.step_max)),
            ("ga.population", n(g.population)),
            ("ga.generations", n(g.generations)),
            ("ga.tournament", n(g.tournament)),
            ("ga.segment_max", n(g.segment_max)),
            ("ga.init_tries", n(g.init_tries)),
            ("ga.step_max", n(g.step_max)),
            ("qlearn.episodes", n(q.episodes)),
            ("qlearn.batch", n(q.batch)),
            ("qlearn.max_steps", n(q.max_steps)),
        ]
    }

    /// Each planner count within its documented maximum, and the budget.
    fn validate_counts(&self, bad: &dyn Fn(&str, String) -> MissionError) -> Result<(), MissionError> {
        for (field, v) in self.planner_counts() {
            if let Some(max) = crate::planner::limits::count_max(field)
                && v > max
            {
                return Err(bad(field, format!("expected at most {max}, got {v}")));
            }
        }
        let mb = self.limits.memory_mb;
        let max = crate::planner::limits::MAX_MEMORY_MB;
        if !(1..=max).contains(&mb) {
            return Err(bad(
                "limits.memory_mb",
                format!("expected a budget of 1..{max} MiB, got {mb}"),
            ));
        }
        Ok(())
    }

    /// The origin to name in errors: the file, or `<mission>`.
    pub fn origin(&self) -> String {
        self.source_path
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "<mission>".into())
    }

    /// The grid's edges, with the margin applied to the edges not given and
    /// snapped to the resolution so that cell centres fall on multiples of
    /// it.
    pub fn grid_bounds(&self) -> Bounds {
        let g = &self.grid;
        let res = g.resolution_deg;
        let ((slat, slon), (dlat, dlon)) = self.route_points_unbounded();
        let snap_down = |x: f64| (x / res).floor() * res;
        let snap_up = |x: f64| (x / res).ceil() * res;
        let lat_min = g
            .lat_min
            .unwrap_or_else(|| snap_down(slat.min(dlat) - g.margin_deg).max(-89.0));
        let lat_max = g
            .lat_max
            .unwrap_or_else(|| snap_up(slat.max(dlat) + g.margin_deg).min(89.0));
        let lon_min = g.lon_min.unwrap_or_else(|| snap_down(slon.min(dlon) - g.margin_deg));
        let mut lon_max = g.lon_max.unwrap_or_else(|| snap_up(slon.max(dlon) + g.margin_deg));
        // Edges given across the antimeridian (170 to -170): the eastern one
        // counts past 180.
        if lon_max < lon_min && g.lon_min.is_some() && g.lon_max.is_some() {
            lon_max += 360.0;
        }
        Bounds::new(lat_min, lat_max, lon_min, lon_max)
    }

    /// The route's start and destination (lat, lon), the destination's
    /// longitude taken the short way round from the start's (179 to -179 is
    /// 2 degrees east, to 181), and both moved by 360 degrees when the
    /// grid's given edges lie there.
    pub fn route_points(&self) -> ((f64, f64), (f64, f64)) {
        let (s, d) = self.route_points_unbounded();
        let (Some(_), Some(_)) = (self.grid.lon_min, self.grid.lon_max) else {
            return (s, d);
        };
        let b = self.grid_bounds();
        let shift = [0.0, 360.0, -360.0]
            .into_iter()
            .find(|k| (b.lon_min..=b.lon_max).contains(&(s.1 + k)))
            .unwrap_or(0.0);
        ((s.0, s.1 + shift), (d.0, d.1 + shift))
    }

    fn route_points_unbounded(&self) -> ((f64, f64), (f64, f64)) {
        let (s, d) = (&self.route.start, &self.route.dest);
        let dlon = d.lon - s.lon;
        // Exact when the route does not cross the antimeridian.
        let dest_lon = if dlon > 180.0 {
            d.lon - 360.0
        } else if dlon < -180.0 {
            d.lon + 360.0
        } else {
            d.lon
        };
        ((s.lat, s.lon), (d.lat, dest_lon))
    }

    /// The folder paths in the mission are relative to: the mission file's.
    pub fn base_dir(&self) -> Option<&Path> {
        self.source_path.as_ref().and_then(|m| m.parent())
    }

    /// A path given in the mission, resolved against the mission file's folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        match self.base_dir() {
            Some(dir) if p.is_relative() => dir.join(p),
            _ => p.to_path_buf(),
        }
    }
}

/// Where and why TOML text could not be read: (line, column, one line
/// naming the field, in plain words rather than the parser's).
pub(crate) fn toml_failure(text: &str, e: &toml::de::Error) -> (usize, usize, String) {
    let span = e.span();
    let (line, col) = span.as_ref().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
    let raw = e.message().trim().replace('\n', " ");
    let field = span.as_ref().and_then(|s| field_at(text, s.start));
    let key = span
        .as_ref()
        .and_then(|s| text.get(s.clone()))
        .map(|k| k.trim().trim_matches('"').to_string());
    let message = plain_toml_message(&raw, field.as_deref(), key.as_deref());
    let message = crate::plain::short_numbers(&message);
    match field {
        Some(f) if !message.starts_with(&format!("{f}:")) => {
            (line, col, format!("{}: {message}", crate::plain::escape(&f)))
        }
        _ => (line, col, message),
    }
}

/// The dotted name of the key whose value (or name) is at `offset`: the
/// table header above it and the key on its line (`route.altitude_m`;
/// `hazard[2].lat` in the second `[[hazard]]`).
fn field_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let here = &text[line_start..line_end];
    let header_of = |l: &str| -> Option<String> {
        let t = l.trim();
        let inner = t
            .strip_prefix("[[")
            .and_then(|r| r.split("]]").next())
            .map(|n| (n, true));
        let inner = inner.or_else(|| {
            t.strip_prefix('[')
                .and_then(|r| r.split(']').next())
                .map(|n| (n, false))
        });
        inner.map(|(n, array)| {
            let n = n.trim().replace(['"', ' '], "");
            if array {
                let count = text[..line_start]
                    .lines()
                    .filter(|x| {
                        x.trim()
                            .strip_prefix("[[")
                            .is_some_and(|r| r.trim_start().starts_with(&n))
                    })
                    .count();
                format!("{n}[{}]", count.max(1))
            } else {
                n
            }
        })
    };
    if here.trim_start().starts_with('[') {
        return header_of(here);
    }
    let key = here
        .split('=')
        .next()
        .filter(|_| here.contains('='))
        .map(|k| k.trim().replace(['"', ' '], ""));
    let header = text[..line_start]
        .lines()
        .rev()
        .find(|l| l.trim_start().starts_with('['))
        .and_then(header_of);
    match (header, key) {
        (Some(h), Some(k)) if !k.is_empty() => Some(format!("{h}.{k}")),
        (None, Some(k)) if !k.is_empty() => Some(k),
        (h, _) => h,
    }
}

/// The accepted names of the fields that take one of a few names.
const NAMED_VALUES: [(&str, &str); 9] = [
    ("source", "\"synthetic\" or \"grib\""),
    ("global_update", "\"paper\" or \"shah2009\""),
    ("selection", "\"inverse\" or \"literal\""),
    ("goal", "\"path\", \"great-circle\" or \"none\""),
    ("preset", "\"paper\" or \"wxplan\""),
    ("prune", "\"exact\", \"great-circle\" or \"none\""),
    ("wind_model", "\"paper\" or \"triangle\""),
    ("risk_reading", "\"fraction\" or \"literal\""),
    ("deposit", "\"iteration-best\" or \"best-so-far\""),
];

/// A parser message in plain words: what was expected, what was found.
fn plain_toml_message(raw: &str, field: Option<&str>, key: Option<&str>) -> String {
    let last = field.map(|f| f.rsplit('.').next().unwrap_or(f)).unwrap_or("");
    let named = NAMED_VALUES.iter().find(|(k, _)| *k == last).map(|&(_, v)| v);
    if raw == "wanted string or table" || raw.starts_with("data did not match any variant of untagged enum") {
        return match named {
            Some(v) => format!("expected {v} (a name in quotes)"),
            None => "expected a value of another kind (see the README's mission keys)".into(),
        };
    }
    if raw.starts_with("duplicate key") {
        let k = key.map(crate::plain::escape).unwrap_or_default();
        return format!("the key `{k}` is given twice; each key may appear once in a table");
    }
    for prefix in ["invalid type: ", "invalid value: "] {
        if let Some(rest) = raw.strip_prefix(prefix)
            && let Some((got, want)) = rest.rsplit_once(", expected ")
        {
            return format!("expected {}, got {}", plain_expected(want, named), plain_found(got));
        }
    }
    crate::plain::escape(raw)
}

fn plain_expected(want: &str, named: Option<&str>) -> String {
    match want {
        "f64" | "f32" => "a number".into(),
        "usize" | "u64" | "u32" | "u16" => "a whole number, 0 or more".into(),
        "u8" => "a whole number in 0..255".into(),
        "i64" | "i32" => "a whole number".into(),
        "a boolean" | "bool" => "true or false".into(),
        "a string" | "string" => "text in quotes".into(),
        "a sequence" => "an array [..]".into(),
        w if w.starts_with("struct ") || w == "a map" => "a table".into(),
        w if w.starts_with("enum ") || w.starts_with("variant ") => match named {
            Some(v) => format!("{v} (a name in quotes)"),
            None => "a name in quotes".into(),
        },
        w => crate::plain::escape(w),
    }
}

fn plain_found(got: &str) -> String {
    let inner = |g: &str| g.trim_matches('`').to_string();
    if let Some(v) = got.strip_prefix("integer ") {
        return inner(v);
    }
    if let Some(v) = got.strip_prefix("floating point ") {
        return inner(v);
    }
    if let Some(v) = got.strip_prefix("boolean ") {
        return inner(v);
    }
    if let Some(v) = got.strip_prefix("string ") {
        let v: String = v.chars().take(40).collect();
        return format!("the text {}", crate::plain::escape(&v));
    }
    match got {
        "map" => "a table".into(),
        "sequence" => "an array".into(),
        g => crate::plain::escape(g),
    }
}

pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|i| offset - i).unwrap_or(offset + 1);
    (line, col)
}

/// Take-off times as TOML date-times or RFC 3339 strings.
mod toml_time {
    use chrono::{DateTime, Utc};
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(t: &DateTime<Utc>, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&t.to_rfc3339())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<DateTime<Utc>, D::Error> {
        let text = match toml::Value::deserialize(d)? {
            toml::Value::String(s) => s,
            toml::Value::Datetime(t) => t.to_string(),
            other => {
                return Err(serde::de::Error::custom(format!(
                    "expected an RFC 3339 date-time such as 2020-05-26T00:00:00Z (a TOML date-time, or the same in quotes), got {} {}",
                    other.type_str(),
                    crate::plain::short_numbers(&other.to_string())
                )));
            }
        };
        DateTime::parse_from_rfc3339(&text)
            .map(|t| t.with_timezone(&Utc))
            .map_err(|e| {
                serde::de::Error::custom(format!(
                    "expected an RFC 3339 date-time such as 2020-05-26T00:00:00Z, got `{text}` ({e})"
                ))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_text_gives_the_defaults() {
        let m = Mission::parse("", "t.toml").expect("defaults are valid");
        assert_eq!(m.route.altitude_m, 6000.0);
        assert_eq!(m.iiwd.n_iwd, 50);
        assert_eq!(m.route.takeoff, default_takeoff());
        assert_eq!(m.grid.moves, 8);
    }

    #[test]
    fn unknown_key_names_file_key_and_line() {
        let text = "name = \"x\"\n[uav]\nairspeed_kmh = 100\nairsped = 3\n";
        let err = Mission::parse(text, "m.toml").expect_err("unknown key").to_string();
        assert!(err.starts_with("m.toml:4:"), "{err}");
        assert!(err.contains("airsped"), "{err}");
        assert!(!err.contains('\n'), "{err}");
    }

    #[test]
    fn wrong_type_names_line() {
        let text = "[route]\naltitude_m = \"high\"\n";
        let err = Mission::parse(text, "m.toml").expect_err("wrong type").to_string();
        assert!(err.starts_with("m.toml:2:"), "{err}");
    }

    #[test]
    fn takeoff_as_toml_datetime_or_string() {
        let a = Mission::parse("[route]\ntakeoff = 2020-05-27T03:00:00Z\n", "a").expect("toml datetime");
        let b = Mission::parse("[route]\ntakeoff = \"2020-05-27T03:00:00Z\"\n", "b").expect("string");
        assert_eq!(a.route.takeoff, b.route.takeoff);
        assert!(Mission::parse("[route]\ntakeoff = \"tomorrow\"\n", "c").is_err());
    }

    #[test]
    fn invalid_values_are_refused() {
        for (text, field) in [
            ("[uav]\nairspeed_kmh = 0\n", "uav.airspeed_kmh"),
            ("[uav]\nairspeed_kmh = -5\n", "uav.airspeed_kmh"),
            ("[grid]\nresolution_deg = 0\n", "grid.resolution_deg"),
            ("[grid]\nresolution_deg = -0.25\n", "grid.resolution_deg"),
            ("[grid]\nmoves = 4\n", "grid.moves"),
            ("[iiwd]\nrho_n = 1.5\n", "iiwd.rho_n"),
            ("[aco]\nn_ants = 0\n", "aco.n_ants"),
            ("[aco]\nrho = 2\n", "aco.rho"),
            ("[aco]\ntau_min = 20\n", "aco.tau_min"),
            ("[ga]\npopulation = 1\n", "ga.population"),
            ("[ga]\nelite = 50\n", "ga.elite"),
            ("[ga]\nmutation_rate = -0.1\n", "ga.mutation_rate"),
            ("[qlearn]\ngamma = 1.0\n", "qlearn.gamma"),
            ("[qlearn]\nreward_goal = 50\n", "qlearn.reward_goal"),
            ("[qlearn]\nreward_infeasible = 1\n", "qlearn.reward_infeasible"),
            ("[qlearn]\nalpha = 0\n", "qlearn.alpha"),
            ("[iiwd]\nn_iwd = 1001\n", "iiwd.n_iwd"),
            ("[qlearn]\nepisodes = 100000001\n", "qlearn.episodes"),
            ("[limits]\nmemory_mb = 0\n", "limits.memory_mb"),
        ] {
            let err = Mission::parse(text, "m.toml").expect_err(field).to_string();
            assert!(err.contains(field), "{err}");
        }
    }

    #[test]
    fn baseline_sections_parse_and_refuse_unknown_keys() {
        let m = Mission::parse(
            "[aco]\nn_ants = 7\ndeposit = \"best-so-far\"\n[ga]\npopulation = 9\n[qlearn]\nepisodes = 30\n",
            "m.toml",
        )
        .expect("valid");
        assert_eq!((m.aco.n_ants, m.aco.deposit), (7, Deposit::BestSoFar));
        assert_eq!((m.ga.population, m.qlearn.episodes), (9, 30));
        for (text, key) in [
            ("[aco]\nants = 3\n", "ants"),
            ("[ga]\npop = 3\n", "pop"),
            ("[qlearn]\nepisode = 3\n", "episode"),
        ] {
            let err = Mission::parse(text, "m.toml").expect_err(key).to_string();
            assert!(err.starts_with("m.toml:2:") && err.contains(key), "{err}");
        }
    }

    #[test]
    fn a_preset_sets_the_iiwd_defaults_and_keys_override_it() {
        let wx = Mission::parse("", "m.toml").expect("valid").iiwd;
        assert_eq!(wx, IiwdParams::preset(Preset::Wxplan));
        assert_eq!(
            (wx.epsilon, wx.goal, wx.prune),
            (100.0, GoalMeasure::Path, Prune::Exact)
        );
        let paper = Mission::parse("[iiwd]\npreset = \"paper\"\n", "m.toml")
            .expect("valid")
            .iiwd;
        assert_eq!(paper, IiwdParams::preset(Preset::Paper));
        assert_eq!(
            (paper.epsilon, paper.goal, paper.prune, paper.selection),
            (0.01, GoalMeasure::None, Prune::None, Selection::Literal)
        );
        assert!(!paper.departs_from_preset());
        // An explicit key wins over the preset, whichever comes first.
        for text in [
            "[iiwd]\npreset = \"paper\"\nprune = \"exact\"\nn_iwd = 7\n",
            "[iiwd]\nn_iwd = 7\nprune = \"exact\"\npreset = \"paper\"\n",
        ] {
            let p = Mission::parse(text, "m.toml").expect("valid").iiwd;
            assert_eq!(
                (p.preset, p.prune, p.n_iwd, p.epsilon),
                (Preset::Paper, Prune::Exact, 7, 0.01)
            );
            assert!(p.departs_from_preset());
        }
        let p = Mission::parse("[iiwd]\ngoal = \"none\"\n", "m.toml")
            .expect("valid")
            .iiwd;
        assert_eq!(
            (p.preset, p.goal, p.prune),
            (Preset::Wxplan, GoalMeasure::None, Prune::Exact)
        );
        for (text, word) in [
            ("[iiwd]\npreset = \"iwd\"\n", "iwd"),
            ("[iiwd]\nprune = \"some\"\n", "some"),
            ("[iiwd]\npresets = \"paper\"\n", "presets"),
        ] {
            let err = Mission::parse(text, "m.toml").expect_err(word).to_string();
            assert!(err.starts_with("m.toml:2:") && err.contains(word), "{err}");
        }
    }

    #[test]
    fn default_bounds_have_a_margin() {
        let m = Mission::default();
        assert_eq!(m.grid_bounds(), Bounds::new(22.0, 42.0, 99.5, 124.75));
    }
}
