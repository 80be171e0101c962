//! Where the flight's forecasts come from: a product issued every
//! `forecast_every_h` hours, from the mission's weather source.

use super::*;

/// Where forecasts come from during the flight.
pub trait Forecasts {
    /// The grid valid `t_h` hours after take-off of the product issued
    /// `issue_h` hours after take-off (the newest issued by then, or one
    /// released early: `issue_h` may be later than `t_h`). Its endpoints
    /// are the mission's; they are not checked (the flight moves the start).
    fn grid(&self, t_h: f64, issue_h: f64) -> Result<PlanningGrid, FlightError>;

    /// The reference (issue) time of the product issued `issue_h` hours
    /// after take-off, when known (the console's status line shows it).
    fn reference_time(&self, _issue_h: f64) -> Option<DateTime<Utc>> {
        None
    }

    /// The whole source as issued `issue_h` hours after take-off (every
    /// valid time of its own evolution), for planning on the evolving
    /// weather; `None` when the forecasts are single grids only.
    fn issued(&self, _issue_h: f64) -> Option<Arc<dyn WeatherSource>> {
        None
    }
}

/// Forecasts from the mission's weather source, reissued at each product
/// time ([`WeatherSource::reissued`]: the synthetic source's forecast error
/// grows with lead time, so a later issue revises the weather; a GRIB file
/// gives the product valid at that time).
pub struct SourceForecasts {
    source: Arc<dyn WeatherSource>,
    layout: Layout,
    /// The mission's limits at the flight altitude.
    params: GridParams,
    takeoff: DateTime<Utc>,
    forecast_every_h: f64,
    origin: String,
}

impl SourceForecasts {
    /// Forecasts at the mission's altitude, from its weather opened now.
    pub fn new(mission: &Mission) -> anyhow::Result<SourceForecasts> {
        Ok(SourceForecasts::with_source(mission, world::open_weather(mission)?))
    }

    /// Forecasts at the mission's altitude from its weather, already open.
    pub fn with_source(mission: &Mission, source: Arc<dyn WeatherSource>) -> SourceForecasts {
        SourceForecasts {
            source,
            layout: Layout::from_mission(mission),
            params: GridParams::from_mission(mission, mission.route.takeoff),
            takeoff: mission.route.takeoff,
            forecast_every_h: mission.flight.forecast_every_h,
            origin: mission.origin(),
        }
    }

    /// The same forecasts at another altitude (whose levels a GRIB source
    /// must reach).
    pub fn at_altitude(
        mission: &Mission,
        source: Arc<dyn WeatherSource>,
        altitude_m: f64,
    ) -> anyhow::Result<SourceForecasts> {
        world::check_weather_at(mission, source.as_ref(), altitude_m)?;
        let mut f = SourceForecasts::with_source(mission, source);
        f.params.altitude_m = altitude_m;
        Ok(f)
    }
}

/// `t_h` hours after `t0`, to the millisecond.
fn after_hours(t0: DateTime<Utc>, t_h: f64) -> DateTime<Utc> {
    t0 + Duration::milliseconds((t_h * 3.6e6).round() as i64)
}

impl SourceForecasts {
    /// The source of the product issued `issue_h` hours after take-off
    /// (the last issue at or before it).
    fn issued_by(&self, issue_h: f64) -> Arc<dyn WeatherSource> {
        let every = self.forecast_every_h;
        let issue = after_hours(self.takeoff, (issue_h / every + 1e-9).floor() * every);
        weather::reissue(&self.source, issue)
    }
}

impl Forecasts for SourceForecasts {
    fn reference_time(&self, issue_h: f64) -> Option<DateTime<Utc>> {
        self.issued_by(issue_h).info().reference_time
    }

    fn issued(&self, issue_h: f64) -> Option<Arc<dyn WeatherSource>> {
        Some(self.issued_by(issue_h))
    }

    fn grid(&self, t_h: f64, issue_h: f64) -> Result<PlanningGrid, FlightError> {
        let t = after_hours(self.takeoff, t_h);
        let src = self.issued_by(issue_h);
        PlanningGrid::build(
            &self.layout,
            self.params.clone(),
            src.as_ref(),
            src.product_at(t),
            false,
        )
        .map_err(|err| FlightError::Grid {
            origin: self.origin.clone(),
            err,
        })
    }
}
