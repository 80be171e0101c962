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
