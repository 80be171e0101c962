//! IIWD's formulas (15)-(24), written once: the 2D IIWD
//! ([`super::iiwd`]) and the 4D/3D IIWD on the time-dependent graph
//! ([`crate::evolve::iiwd`]) both call these and write none of them inline.
//!
//! | formula | here |
//! |---|---|
//! | (15) selection `P ~ f(soil) * desirability * goal` | [`soil_factor`] (f), [`desirability`]; the goal term is each graph's |
//! | (16) g(soil): shift by the least soil when negative | [`soil_shift`] |
//! | (17) h = [1 + exp(-1/D)] d | [`difficulty`], which is [`crate::meteo::difficulty`] (the grid keeps its factor per cell) |
//! | (19) velocity v += a_v / (b_v + c_v soil^2) | [`velocity`] |
//! | (20) local soil (1 - rho_n) soil - rho_n delta | [`local_soil`] |
//! | (21) delta soil a_s / (b_s + c_s time^2) | [`delta_soil`] |
//! | (22) time = h / vg | [`time`] |
//! | (23) drop soil soil_IWD += delta | [`drop_soil`] |
//! | (24) global update, `paper` and `shah2009` | [`global_soil`] |
//!
//! [`flow`] is one move's local updates (19)-(23) in the order a drop does
//! them. On the frozen grid h is the edge's (the risk D of the cell it
//! enters) and vg the move's ground speed at its source cell (12). On the
//! time-dependent graph h takes the risk D of the destination cell at the
//! level reached and the move's arrival time (the risk the path's metric
//! counts there), and vg is the move's effective ground speed, its length
//! over its exact time (for a level change that time includes the climb, so
//! vg is the speed the move actually makes good); then (22) is h / vg =
//! [1 + exp(-1/D)] times the move's time. Times are in hours.

use crate::mission::{GlobalUpdate, IiwdParams, Selection};

/// Formula (17): the difficulty h (km) of a move of length `d_km` into a
/// cell of risk degree `risk` (D = 0 gives d). The one copy is
/// [`crate::meteo::difficulty`]; this names it where IIWD reads it.
#[inline]
pub fn difficulty(d_km: f64, risk: f64) -> f64 {
    crate::meteo::difficulty(d_km, risk)
}

/// The desirability of a move in (15): 1/h (`selection = "inverse"`,
/// wxplan: risky, long moves are less likely, as the paper's text says) or
/// h (`"literal"`, formula (15) as printed).
#[inline]
pub fn desirability(selection: Selection, h_km: f64) -> f64 {
    match selection {
        Selection::Inverse => 1.0 / h_km,
        Selection::Literal => h_km,
    }
}

/// Formula (16): the shift of g, the least soil among the candidates when it
/// is negative, else 0.
#[inline]
pub fn soil_shift(min_soil: f64) -> f64 {
    if min_soil < 0.0 { min_soil } else { 0.0 }
}

/// Formula (15)'s f(soil) = 1 / (epsilon + g(soil)) with g(soil) = soil -
/// `shift` ([`soil_shift`]); 1 when the mission turns the soil off.
#[inline]
pub fn soil_factor(p: &IiwdParams, soil: f64, shift: f64) -> f64 {
    if p.use_soil {
        1.0 / (p.epsilon + (soil - shift))
    } else {
        1.0
    }
}

/// Formula (19): the drop's velocity after a move over soil `soil`.
#[inline]
pub fn velocity(p: &IiwdParams, v: f64, soil: f64) -> f64 {
    v + p.a_v / (p.b_v + p.c_v * soil * soil)
}

/// Formula (22): the time of a move, h / vg (hours for km and km/h).
#[inline]
pub fn time(h_km: f64, ground_kmh: f64) -> f64 {
    h_km / ground_kmh
}

/// Formula (21): the soil a move removes, from its time (22) in hours.
#[inline]
pub fn delta_soil(p: &IiwdParams, time_h: f64) -> f64 {
    p.a_s / (p.b_s + p.c_s * time_h * time_h)
}

/// Formula (20): the edge's soil after a drop took `delta` from it.
#[inline]
pub fn local_soil(p: &IiwdParams, soil: f64, delta: f64) -> f64 {
    (1.0 - p.rho_n) * soil - p.rho_n * delta
}

/// Formula (23): the drop's soil after it picked up `delta`.
#[inline]
pub fn drop_soil(soil_iwd: f64, delta: f64) -> f64 {
    soil_iwd + delta
}

/// Formula (24): an edge's soil after the global update on the
/// iteration-best path of `n_ib` nodes whose drop carried `soil_iwd`:
/// `paper`, (1 - rho) soil + rho 2 soil_IWD / (N (N - 1)) with N = N_IWD
/// (1 when N_IWD is 1), or `shah2009`, (1 + rho) soil - rho soil_IWD /
/// (N_IB - 1).
#[inline]
pub fn global_soil(p: &IiwdParams, soil: f64, soil_iwd: f64, n_ib: usize) -> f64 {
    match p.global_update {
        GlobalUpdate::Paper => {
            let n = p.n_iwd as f64;
            let scale = if p.n_iwd > 1 { 2.0 / (n * (n - 1.0)) } else { 1.0 };
            (1.0 - p.rho) * soil + p.rho * scale * soil_iwd
        }
        GlobalUpdate::Shah2009 => (1.0 + p.rho) * soil - p.rho * soil_iwd / (n_ib as f64 - 1.0).max(1.0),
    }
}

/// What one move leaves behind: the drop's velocity (19) and soil (23), the
/// edge's soil (20), and the delta soil (21) between them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flowed {
    pub velocity: f64,
    pub drop_soil: f64,
    pub edge_soil: f64,
    pub delta: f64,
}

/// One move's local updates (19)-(23), in the order a drop does them: the
/// drop (velocity `v`, soil `soil_iwd`) takes a move of difficulty `h_km`
/// (17) at ground speed `ground_kmh` over an edge holding `edge_soil`.
#[inline]
pub fn flow(p: &IiwdParams, v: f64, soil_iwd: f64, edge_soil: f64, h_km: f64, ground_kmh: f64) -> Flowed {
    let delta = delta_soil(p, time(h_km, ground_kmh));
    Flowed {
        velocity: velocity(p, v, edge_soil),
        drop_soil: drop_soil(soil_iwd, delta),
        edge_soil: local_soil(p, edge_soil, delta),
        delta,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> IiwdParams {
        IiwdParams::default()
    }

    #[test]
    fn difficulty_is_formula_17() {
        assert_eq!(difficulty(25.0, 0.0), 25.0);
        // D = 1: [1 + e^-1] d.
        assert!((difficulty(10.0, 1.0) - 13.678_794_411_714_423).abs() < 1e-12);
        // D = 6 (convective): 1 + e^(-1/6) = 1.846_481_724_890_614.
        assert!((difficulty(1.0, 6.0) - 1.846_481_724_890_614).abs() < 1e-12);
        assert!(difficulty(10.0, 0.1) > 10.0 && difficulty(10.0, 0.1) < 10.001);
    }

    #[test]
    fn desirability_is_one_over_h_or_h() {
        assert_eq!(desirability(Selection::Inverse, 4.0), 0.25);
        assert_eq!(desirability(Selection::Literal, 4.0), 4.0);
    }

    #[test]
    fn selection_shifts_negative_soil_and_inverts() {
        let mut p = params();
        p.use_soil = true;
        p.epsilon = 0.01;
        assert_eq!(soil_shift(-32.0), -32.0);
        assert_eq!(soil_shift(5.0), 0.0);
        // The least-soil candidate gets 1/epsilon after the shift.
        assert!((soil_factor(&p, -32.0, soil_shift(-32.0)) - 100.0).abs() < 1e-9);
        assert!((soil_factor(&p, 1000.0, 0.0) - 1.0 / 1000.01).abs() < 1e-15);
        p.use_soil = false;
        assert_eq!(soil_factor(&p, 1000.0, 0.0), 1.0);
    }

    #[test]
    fn local_updates_have_the_papers_values() {
        let mut p = params();
        (p.a_v, p.b_v, p.c_v, p.a_s, p.b_s, p.c_s, p.rho_n) = (1.0, 0.01, 1.0, 1.0, 0.01, 1.0, 0.8);
        // (19) over soil 1000: v + 1 / (0.01 + 1e6).
        assert!((velocity(&p, 120.0, 1000.0) - (120.0 + 1.0 / 1_000_000.01)).abs() < 1e-12);
        // (22): 100 km at 200 km/h with D = 0 is half an hour.
        assert_eq!(time(100.0, 200.0), 0.5);
        // (21): 1 / (0.01 + 0.25) = 3.846...
        let delta = delta_soil(&p, 0.5);
        assert!((delta - 3.846_153_846_153_846).abs() < 1e-12);
        // (20): 0.2 * 1000 - 0.8 * delta; the chain of DESIGN's note.
        assert!((local_soil(&p, 1000.0, delta) - (200.0 - 0.8 * delta)).abs() < 1e-12);
        assert_eq!(drop_soil(2.0, delta), 2.0 + delta);
        let f = flow(&p, 120.0, 2.0, 1000.0, 100.0, 200.0);
        assert_eq!(
            f,
            Flowed {
                velocity: velocity(&p, 120.0, 1000.0),
                drop_soil: 2.0 + delta,
                edge_soil: local_soil(&p, 1000.0, delta),
                delta,
            }
        );
        // A risky move takes longer in (22), so it removes less soil.
        let risky = flow(&p, 120.0, 2.0, 1000.0, difficulty(100.0, 6.0), 200.0);
        assert!(risky.delta < f.delta && risky.edge_soil > f.edge_soil);
    }

    #[test]
    fn global_update_paper_and_shah2009_move_soil_opposite_ways() {
        // DESIGN section 3: rho 0.9, soil 1000, soil_IWD 500, N = N_IB = 20.
        let mut p = params();
        p.rho = 0.9;
        p.n_iwd = 20;
        p.global_update = GlobalUpdate::Paper;
        let paper = global_soil(&p, 1000.0, 500.0, 20);
        assert!((paper - (100.0 + 0.9 * 500.0 / 190.0)).abs() < 1e-9, "{paper}");
        assert!((paper - 102.368).abs() < 1e-3);
        p.global_update = GlobalUpdate::Shah2009;
        let shah = global_soil(&p, 1000.0, 500.0, 20);
        assert!((shah - (1900.0 - 0.9 * 500.0 / 19.0)).abs() < 1e-9, "{shah}");
        assert!((shah - 1876.316).abs() < 1e-3);
        // One drop: the paper form's scale is 1.
        p.global_update = GlobalUpdate::Paper;
        p.n_iwd = 1;
        assert!((global_soil(&p, 1000.0, 500.0, 20) - 550.0).abs() < 1e-9);
    }
}
