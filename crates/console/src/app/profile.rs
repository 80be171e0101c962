//! The vertical profile (`V`): risk along the best path at each of the
//! mission's flight levels (`[route] levels_m`), in the product the map
//! shows, with the planned level drawn through it. The grids of the levels
//! are built on a worker; the view is drawn from them.

use super::*;

/// The profile pane's state.
#[derive(Debug, Clone)]
pub struct Profile {
    /// The levels, bottom up (m).
    pub levels_m: Vec<f64>,
    /// The grids' keys, one per level (the map's product, the hazards).
    pub keys: Vec<GridKey>,
    /// The grids, once built.
    pub grids: Option<Vec<Arc<PlanningGrid>>>,
}

impl App {
    /// The product the map shows (the time view's, or the run's).
    fn shown_product(&self) -> usize {
        self.time_view.as_ref().map_or(self.product, |v| v.product)
    }

    /// `V`: the profile on or off.
    pub(super) fn toggle_profile(&mut self) -> Vec<Effect> {
        if self.flying() {
            self.message = Some("the profile is of the plan: leave fly mode first (P)".into());
            return vec![];
        }
        if self.profile.take().is_some() {
            return vec![];
        }
        let (levels_m, _) = wxplan_core::evolve::levels(&self.mission);
        if levels_m.len() < 2 {
            self.message = Some(format!(
                "one flight level ({:.0} m): [route] levels_m gives the profile its levels",
                self.altitude_m
            ));
            return vec![];
        }
        self.profile = Some(Profile {
            levels_m,
            keys: vec![],
            grids: None,
        });
        self.reload_profile()
    }

    /// Asks for the profile's grids at the product the map shows, when the
    /// profile is on and they are not those already.
    pub(super) fn reload_profile(&mut self) -> Vec<Effect> {
        let product = self.shown_product();
        let hazards: Vec<usize> = self.hazards.iter().copied().collect();
        let Some(p) = self.profile.as_mut() else {
            return vec![];
        };
        let keys: Vec<GridKey> = p
            .levels_m
            .iter()
            .map(|&z| GridKey::new(product, z, hazards.iter().copied()))
            .collect();
        if keys == p.keys {
            return vec![];
        }
        p.keys = keys.clone();
        p.grids = None;
        vec![Effect::LoadProfile(keys)]
    }

    /// The profile's grids arrived (or failed).
    pub(super) fn profile_ready(&mut self, keys: Vec<GridKey>, grids: Result<Vec<Arc<PlanningGrid>>, String>) {
        let Some(p) = self.profile.as_mut().filter(|p| p.keys == keys) else {
            return;
        };
        match grids {
            Ok(g) => p.grids = Some(g),
            Err(e) => {
                self.message = Some(format!("no profile: {e}"));
                self.profile = None;
            }
        }
    }
}
