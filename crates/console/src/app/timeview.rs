//! The map's time (`t` / `T`) when the plan is made on the time-dependent
//! graph: the products the plan uses, and which of them the map shows.
//!
//! A 4D plan (evolving weather) flies through several products; the map
//! shows one at a time, the product in force at the chosen time, while the
//! run keeps planning on all of them. A new run shows take-off's product
//! again. A frozen plan has one product: `t` / `T` only say so.

use super::*;

/// The product the map shows instead of the run's grid.
#[derive(Debug, Clone)]
pub struct TimeView {
    /// Index into [`App::plan_products`].
    pub index: usize,
    /// The product's index in the weather source.
    pub product: usize,
    /// Its valid time, hours after take-off.
    pub hours: f64,
    /// The grid it is drawn from, once built.
    pub key: GridKey,
    pub grid: Option<Arc<PlanningGrid>>,
}

impl App {
    /// The products the plan uses, as (source index, hours after take-off):
    /// every one from take-off's to the last with evolving weather, the one
    /// in force otherwise (see [`wxplan_core::evolve::build::products`]).
    pub fn plan_products(&self) -> Vec<(usize, f64)> {
        if !wxplan_core::evolve::active(&self.mission) {
            return vec![];
        }
        wxplan_core::evolve::build::products(&self.mission, &self.valid_times).unwrap_or_default()
    }

    /// The products the best path flies through: take-off's up to the first
    /// valid at or after its arrival (the last one its winds interpolate);
    /// empty before a 4D plan exists.
    pub fn flown_products(&self) -> Vec<(usize, f64)> {
        let Some(arrival) = self
            .run
            .best
            .as_ref()
            .and_then(|b| b.timing.as_ref())
            .and_then(|t| t.last())
            .map(|p| p.t_h)
        else {
            return vec![];
        };
        let mut products = self.plan_products();
        let end = products.iter().position(|p| p.1 >= arrival).unwrap_or(products.len());
        products.truncate(end + 1);
        products
    }

    /// Steps the map's product forward (`t`) or back (`T`).
    pub(super) fn step_time(&mut self, forward: bool) -> Vec<Effect> {
        if self.flying() {
            self.message = Some("in flight the map shows the flight's product in force".into());
            return vec![];
        }
        let products = self.plan_products();
        if products.len() < 2 {
            let when = self
                .valid_time()
                .map_or_else(String::new, |t| format!(" (valid {})", text::utc(t)));
            self.message = Some(format!(
                "the plan is frozen: one product{when}; [planning] weather = \"evolving\" plans through time"
            ));
            return vec![];
        }
        let products = self.flown_products();
        if products.is_empty() {
            self.message = Some("no plan yet: t / T step through the products its flight crosses".into());
            return vec![];
        }
        let cur = self.time_view.as_ref().map_or(0, |v| v.index);
        let last = products.len() - 1;
        // The best path may have got shorter since the last step.
        let cur = cur.min(last);
        if (forward && cur >= last) || (!forward && cur == 0) {
            let (product, hours) = products[cur];
            self.message = Some(format!(
                "{}: the {} product the plan uses ({} of {})",
                self.time_label(product, hours),
                if forward { "last" } else { "first" },
                cur + 1,
                products.len()
            ));
            return vec![];
        }
        let index = if forward { cur + 1 } else { cur - 1 };
        let (product, hours) = products[index];
        let key = GridKey::new(product, self.altitude_m, self.hazards.iter().copied());
        self.message = Some(format!(
            "map: {} ({} of {} the plan uses)",
            self.time_label(product, hours),
            index + 1,
            products.len()
        ));
        self.time_view = Some(TimeView {
            index,
            product,
            hours,
            key: key.clone(),
            grid: None,
        });
        vec![Effect::LoadView(key)]
    }

    /// "valid 2024-05-30 06:00Z, +6.0 h" for a product.
    pub fn time_label(&self, product: usize, hours: f64) -> String {
        let when = self
            .valid_times
            .get(product)
            .map_or_else(String::new, |t| format!("valid {}, ", text::utc(*t)));
        format!("{when}{hours:+.1} h")
    }

    /// The view's grid arrived (or failed).
    pub(super) fn view_ready(&mut self, key: GridKey, grid: Result<Arc<PlanningGrid>, String>) {
        let Some(v) = self.time_view.as_mut().filter(|v| v.key == key) else {
            return;
        };
        match grid {
            Ok(g) => v.grid = Some(g),
            Err(e) => {
                self.message = Some(format!("the map cannot show that product: {e}"));
                self.time_view = None;
            }
        }
    }

    /// Arrival band of each of the best path's points: the index (into
    /// [`App::plan_products`]) of the product in force at its arrival;
    /// `None` without times or with one product.
    pub fn arrival_bands(&self, found: &Found) -> Option<Vec<(usize, usize)>> {
        let timing = found.timing.as_ref()?;
        let products = self.plan_products();
        if products.len() < 2 {
            return None;
        }
        Some(
            timing
                .iter()
                .map(|p| {
                    let k = products.partition_point(|q| q.1 <= p.t_h).saturating_sub(1);
                    (p.cell, k)
                })
                .collect(),
        )
    }
}
