//! The limits a mission may set: the memory budget and the largest value of
//! every planner count (checked when a mission is read; the estimates that
//! use the budget live with the planners, `planner::limits`).

/// The default memory budget of a run (MiB).
pub const DEFAULT_MEMORY_MB: u64 = 2048;
/// The largest memory budget a mission may set (MiB): 1 TiB.
pub const MAX_MEMORY_MB: u64 = 1 << 20;

/// The largest value of each count a mission may set, by its field (the
/// README's "Limits" section lists the same).
pub const COUNT_MAXIMA: [(&str, u64); 16] = [
    ("iiwd.n_iwd", 1_000),
    ("iiwd.i_max", 100_000),
    ("iiwd.step_max", 1_000_000),
    ("optimal.max_expansions", 10_000_000_000),
    ("aco.n_ants", 1_000),
    ("aco.iterations", 100_000),
    ("aco.step_max", 1_000_000),
    ("ga.population", 10_000),
    ("ga.generations", 100_000),
    ("ga.tournament", 1_000),
    ("ga.segment_max", 1_000),
    ("ga.init_tries", 1_000),
    ("ga.step_max", 1_000_000),
    ("qlearn.episodes", 100_000_000),
    ("qlearn.batch", 10_000_000),
    ("qlearn.max_steps", 1_000_000),
];

/// The maximum of a count (`None` for a field without one).
pub fn count_max(field: &str) -> Option<u64> {
    COUNT_MAXIMA.iter().find(|(f, _)| *f == field).map(|&(_, m)| m)
}
