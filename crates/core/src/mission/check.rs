//! The checks a mission passes once it has parsed: every number finite and
//! in range, every count within its maximum, the route inside its grid; an
//! error names the field and what was expected.

use super::*;

/// Makes the error for a field from what was wrong with it.
type Bad<'a> = &'a dyn Fn(&str, String) -> MissionError;

fn at_least(bad: Bad, field: &str, v: usize, min: usize, what: &str) -> Result<(), MissionError> {
    if v >= min {
        Ok(())
    } else {
        Err(bad(field, format!("expected at least {min} {what}, got {v}")))
    }
}

fn non_negative(bad: Bad, field: &str, v: f64) -> Result<(), MissionError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad(field, format!("expected a non-negative number, got {v}")))
    }
}

fn unit(bad: Bad, field: &str, v: f64) -> Result<(), MissionError> {
    if v.is_finite() && (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(bad(field, format!("expected a number in 0..1, got {v}")))
    }
}

impl Mission {
    pub(super) fn validate(&self, origin: &str) -> Result<(), MissionError> {
        let bad = |field: &str, message: String| MissionError::Invalid {
            path: origin.to_string(),
            field: field.to_string(),
            message: crate::plain::short_numbers(&crate::plain::escape(&message)),
        };
        self.validate_route(&bad)?;
        self.validate_grid(&bad)?;
        if self.grid.moves != 8 && self.grid.moves != 16 {
            return Err(bad("grid.moves", format!("expected 8 or 16, got {}", self.grid.moves)));
        }
        self.validate_uav(&bad)?;
        self.validate_iiwd(&bad)?;
        self.validate_baselines(&bad)?;
        self.validate_counts(&bad)?;
        super::planning::validate(self).map_err(|(f, msg)| bad(&f, msg))?;
        if self.weather.source == SourceKind::Grib && self.weather.files.is_empty() {
            return Err(bad(
                "weather.files",
                "expected at least one GRIB2 file for source = \"grib\"".into(),
            ));
        }
        self.validate_flight(&bad)?;
        self.export.validate().map_err(|(field, message)| bad(field, message))?;
        Ok(())
    }

    /// The `[route]` section: the ends on the globe, the altitude in range.
    fn validate_route(&self, bad: Bad) -> Result<(), MissionError> {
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
        Ok(())
    }

    /// The `[uav]` section.
    fn validate_uav(&self, bad: Bad) -> Result<(), MissionError> {
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("expected a positive number, got {v}")))
            }
        };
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
        Ok(())
    }

    /// The `[iiwd]` section: counts of at least 1, rates in 0..1, the
    /// coefficients of formulas (19) and (21) non-negative and not both 0.
    fn validate_iiwd(&self, bad: Bad) -> Result<(), MissionError> {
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
        Ok(())
    }

    /// The `[flight]` section, and the smoothing's sample count.
    fn validate_flight(&self, bad: Bad) -> Result<(), MissionError> {
        let f = &self.flight;
        if !(f.forecast_every_h.is_finite() && f.forecast_every_h > 0.0) {
            return Err(bad(
                "flight.forecast_every_h",
                format!("expected positive hours, got {}", f.forecast_every_h),
            ));
        }
        if !(f.max_time_h.is_finite() && f.max_time_h > 0.0 && f.max_time_h <= super::MAX_FLIGHT_TIME_H) {
            return Err(bad(
                "flight.max_time_h",
                format!(
                    "expected hours, more than 0 and at most {}, got {}",
                    super::MAX_FLIGHT_TIME_H,
                    f.max_time_h
                ),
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
        Ok(())
    }

    /// The `[grid]` section: every number finite and in range, so the grid
    /// it spans is one the planner can build (at most 2000 cells a side is
    /// checked when it is built).
    fn validate_grid(&self, bad: Bad) -> Result<(), MissionError> {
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
    fn validate_baselines(&self, bad: Bad) -> Result<(), MissionError> {
        self.validate_aco(bad)?;
        self.validate_ga(bad)?;
        self.validate_qlearn(bad)
    }

    fn validate_aco(&self, bad: Bad) -> Result<(), MissionError> {
        let a = &self.aco;
        at_least(bad, "aco.n_ants", a.n_ants, 1, "ant")?;
        at_least(bad, "aco.iterations", a.iterations, 1, "iteration")?;
        for (field, v) in [
            ("aco.alpha", a.alpha),
            ("aco.beta", a.beta),
            ("aco.goal_beta", a.goal_beta),
            ("aco.q", a.q),
        ] {
            non_negative(bad, field, v)?;
        }
        unit(bad, "aco.rho", a.rho)?;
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
        Ok(())
    }

    fn validate_ga(&self, bad: Bad) -> Result<(), MissionError> {
        let g = &self.ga;
        at_least(bad, "ga.population", g.population, 2, "individuals")?;
        at_least(bad, "ga.generations", g.generations, 1, "generation")?;
        at_least(bad, "ga.tournament", g.tournament, 1, "individual")?;
        at_least(bad, "ga.segment_max", g.segment_max, 2, "moves")?;
        at_least(bad, "ga.init_tries", g.init_tries, 1, "walk")?;
        if g.elite >= g.population {
            return Err(bad(
                "ga.elite",
                format!("expected fewer than the population ({}), got {}", g.population, g.elite),
            ));
        }
        unit(bad, "ga.crossover_rate", g.crossover_rate)?;
        unit(bad, "ga.mutation_rate", g.mutation_rate)?;
        non_negative(bad, "ga.init_beta", g.init_beta)?;
        Ok(())
    }

    fn validate_qlearn(&self, bad: Bad) -> Result<(), MissionError> {
        let q = &self.qlearn;
        at_least(bad, "qlearn.episodes", q.episodes, 1, "episode")?;
        at_least(bad, "qlearn.batch", q.batch, 1, "episode")?;
        unit(bad, "qlearn.alpha", q.alpha)?;
        if q.alpha == 0.0 {
            return Err(bad("qlearn.alpha", "expected a learning rate above 0".into()));
        }
        unit(bad, "qlearn.epsilon", q.epsilon)?;
        unit(bad, "qlearn.time_gamma", q.time_gamma)?;
        unit(bad, "qlearn.random_start_share", q.random_start_share)?;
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
    fn validate_counts(&self, bad: Bad) -> Result<(), MissionError> {
        for (field, v) in self.planner_counts() {
            if let Some(max) = super::limits::count_max(field)
                && v > max
            {
                return Err(bad(field, format!("expected at most {max}, got {v}")));
            }
        }
        let mb = self.limits.memory_mb;
        let max = super::limits::MAX_MEMORY_MB;
        if !(1..=max).contains(&mb) {
            return Err(bad(
                "limits.memory_mb",
                format!("expected a budget of 1..{max} MiB, got {mb}"),
            ));
        }
        Ok(())
    }
}
