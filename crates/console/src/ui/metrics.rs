//! The metrics pane and the convergence chart.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, Paragraph, Widget};

use super::theme::{Role, Theme};
use crate::app::{App, OptimumState};
use wxplan_core::planner::Algorithm;

/// Lines the metrics pane needs inside its border.
pub const METRICS_LINES: u16 = 11;

fn label<'a>(theme: &Theme, text: &'a str) -> Span<'a> {
    Span::styled(format!("{text:<12}"), theme.style(Role::Label))
}

fn value(theme: &Theme, text: String) -> Span<'static> {
    Span::styled(text, theme.style(Role::Strong))
}

fn dim(theme: &Theme, text: String) -> Span<'static> {
    Span::styled(text, theme.style(Role::Dim))
}

/// The variant text, the same while the run goes and once it has ended:
/// the planner's own label from the mission's settings (the exact
/// optimum adds the method it used once it knows it).
pub fn variant(app: &App) -> String {
    match app.run.algorithm {
        Algorithm::Iiwd => wxplan_core::planner::iiwd::Iiwd::new(app.mission.iiwd.clone()).variant(),
        Algorithm::IiwdPaper => wxplan_core::planner::iiwd::Iiwd::new(app.mission.iiwd.literal()).variant(),
        Algorithm::Optimal => match &app.run.variant {
            Some(v) => format!("exact: {v}"),
            None => "exact".into(),
        },
        Algorithm::Aco => wxplan_core::planner::aco::Aco::new(app.mission.aco.clone()).variant(),
        Algorithm::Ga => wxplan_core::planner::ga::Ga::new(app.mission.ga.clone()).variant(),
        Algorithm::Qlearn | Algorithm::QlearnTime => {
            let reward = if app.run.algorithm == Algorithm::Qlearn {
                wxplan_core::planner::qlearn::Reward::Paper
            } else {
                wxplan_core::planner::qlearn::Reward::Time
            };
            wxplan_core::planner::qlearn::Qlearn::new(app.mission.qlearn.clone(), reward).variant()
        }
    }
}

/// The metrics lines.
pub fn metrics_lines(app: &App, theme: &Theme) -> Vec<Line<'static>> {
    let mut lines = run_lines(app, theme);
    lines.extend(best_lines(app, theme));
    lines.push(drops_line(app, theme));
    lines.push(Line::from(vec![label(theme, "optimum"), optimum_span(app, theme)]));
    lines
}

/// The run: its algorithm, variant, iteration (and rate) and seed.
fn run_lines(app: &App, theme: &Theme) -> Vec<Line<'static>> {
    let r = &app.run;
    let mut lines = Vec::new();
    lines.push(Line::from(vec![
        label(theme, "algorithm"),
        value(theme, r.algorithm.name().to_string()),
    ]));
    lines.push(Line::from(vec![label(theme, "variant"), dim(theme, variant(app))]));
    let total = if r.total > 0 {
        r.total.to_string()
    } else if r.algorithm.is_iiwd() {
        app.mission.iiwd.i_max.to_string()
    } else {
        "-".into()
    };
    let ips = match r.ips {
        Some(x) => format!("{x:.1} it/s"),
        None => "- it/s".into(),
    };
    lines.push(Line::from(vec![
        label(theme, "iteration"),
        value(theme, format!("{}/{total}", r.iteration)),
        dim(theme, format!("  {ips}")),
    ]));
    lines.push(Line::from(vec![label(theme, "seed"), value(theme, r.seed.to_string())]));
    lines
}

/// The best path's metrics and constraints (dashes before there is one).
fn best_lines(app: &App, theme: &Theme) -> Vec<Line<'static>> {
    let g = theme.glyphs();
    let r = &app.run;
    let mut lines = Vec::new();
    let best = r.best.as_ref().map(|b| b.eval);
    match best {
        Some(e) => {
            let m = e.metrics;
            let mut time = vec![
                label(theme, "best time"),
                value(theme, format!("{:.2} h", m.flight_time_h)),
            ];
            if let Some(gap) = app.gap_pct() {
                time.push(dim(theme, format!("  gap {gap:+.2} %")));
            }
            lines.push(Line::from(time));
            lines.push(Line::from(vec![
                label(theme, "distance"),
                value(theme, format!("{:.1} km", m.distance_km)),
            ]));
            lines.push(Line::from(vec![
                label(theme, "avg speed"),
                value(theme, format!("{:.1} km/h", m.avg_speed_kmh)),
            ]));
            lines.push(Line::from(vec![
                label(theme, "risk degree"),
                value(theme, format!("{:.2}", m.risk_degree)),
            ]));
            let c = e.constraints;
            let mut spans = vec![label(theme, "constraints")];
            for (name, ok) in [
                ("C1", c.min_step),
                ("C2", c.max_turn),
                ("C3", c.max_range),
                ("C4", c.icing),
                ("C5", c.convection),
            ] {
                spans.push(Span::styled(
                    format!("{name}{} ", if ok { g.ok } else { g.fail }),
                    theme.style(if ok { Role::Good } else { Role::Bad }),
                ));
            }
            lines.push(Line::from(spans));
        }
        None => {
            lines.push(Line::from(vec![
                label(theme, "best time"),
                dim(theme, "no path yet".into()),
            ]));
            lines.push(Line::from(vec![label(theme, "distance"), dim(theme, "-".into())]));
            lines.push(Line::from(vec![label(theme, "avg speed"), dim(theme, "-".into())]));
            lines.push(Line::from(vec![label(theme, "risk degree"), dim(theme, "-".into())]));
            lines.push(Line::from(vec![
                label(theme, "constraints"),
                dim(theme, "C1-C5 -".into()),
            ]));
        }
    }
    lines
}

/// The iteration's drops: how many arrived, how many distinct paths.
fn drops_line(app: &App, theme: &Theme) -> Line<'static> {
    let r = &app.run;
    let f = r.fates;
    let drops = if f.launched() > 0 {
        format!("{}/{} arrived", f.arrived, f.launched())
    } else {
        "-".into()
    };
    let distinct = if f.launched() > 0 {
        format!("  {} distinct", r.distinct)
    } else {
        String::new()
    };
    Line::from(vec![label(theme, "drops"), value(theme, drops), dim(theme, distinct)])
}

/// The optimum of the grid in force: its time, whether proven or only
/// bounded, computing, failed, or none.
fn optimum_span(app: &App, theme: &Theme) -> Span<'static> {
    let r = &app.run;
    // Only the optimum of the grid in force: after a failed replan there is
    // none, and while a new grid builds it is not known yet.
    let current = app.optimum.key.is_some() && app.optimum.key == r.grid_key;
    match &app.optimum.state {
        _ if !current => dim(theme, "-".into()),
        OptimumState::None => dim(theme, "-".into()),
        OptimumState::Computing => dim(theme, "computing".into()),
        OptimumState::Failed(m) => Span::styled(format!("failed: {m}"), theme.style(Role::Bad)),
        OptimumState::Done {
            best,
            proven,
            lower_bound_h,
        } => match (best, lower_bound_h) {
            (Some(b), None) => value(
                theme,
                format!(
                    "{:.2} h{}",
                    b.eval.metrics.flight_time_h,
                    if *proven { " proven" } else { "" }
                ),
            ),
            (Some(b), Some(lb)) => value(
                theme,
                format!("{:.2} h (bound {lb:.2} h)", b.eval.metrics.flight_time_h),
            ),
            (None, _) => dim(theme, "no feasible path".into()),
        },
    }
}

pub fn render_metrics(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let block = theme.block(" metrics ".to_string(), Role::Dim);
    let inner = block.inner(area);
    block.render(area, buf);
    Paragraph::new(super::fit_lines(metrics_lines(app, theme), inner.width, theme)).render(inner, buf);
}

/// The best flight time per iteration, with the optimum as a line: a
/// ratatui [`Chart`] of the history (one mark per iteration) over the
/// optimum's level, the time axis from 1 to the run's iterations.
pub fn render_chart(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let g = theme.glyphs();
    let line = g.hline.repeat(2);
    let title = [
        format!(" best time (h) per iteration  {line} optimum "),
        format!(" best time (h)  {line} optimum "),
        format!(" best (h) {line} opt "),
    ]
    .into_iter()
    .find(|t| t.chars().count() + 2 <= usize::from(area.width))
    .unwrap_or_default();
    let block = theme.block(title, Role::Dim);
    let inner = block.inner(area);
    block.render(area, buf);
    const LABEL_W: u16 = 7;
    if inner.width <= LABEL_W + 2 || inner.height < 3 {
        return;
    }
    let hist = &app.run.history;
    let opt = app.optimum_found().map(|f| f.eval.metrics.flight_time_h);
    let points: Vec<(f64, f64)> = hist
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .map(|(i, &v)| ((i + 1) as f64, v))
        .collect();
    if points.is_empty() {
        let msg = match (app.running(), app.run.iteration) {
            (true, 0) => "waiting for the first iteration",
            (false, 0) => "no iterations reported",
            _ => "no path yet",
        };
        buf.set_string(inner.x, inner.y, msg, theme.style(Role::Dim));
        return;
    }
    let mut lo = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let mut hi = points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    if let Some(o) = opt {
        lo = lo.min(o);
        hi = hi.max(o);
    }
    if hi - lo < 1e-9 {
        let pad = (hi.abs() * 0.01).max(0.01);
        lo -= pad;
        hi += pad;
    }
    let total = app.run.total.max(hist.len()).max(1);
    let x_max = (total as f64).max(2.0);
    let mark = |s: &str| Marker::Custom(s.chars().next().unwrap_or('*'));
    let optimum = opt.map(|o| [(1.0, o), (x_max, o)]);
    let mut datasets = Vec::new();
    if let Some(line) = &optimum {
        datasets.push(
            Dataset::default()
                .marker(mark(g.hline))
                .graph_type(GraphType::Line)
                .style(theme.style(Role::Optimum))
                .data(line),
        );
    }
    datasets.push(
        Dataset::default()
            .marker(mark(g.point))
            .graph_type(GraphType::Line)
            .style(theme.style(Role::Path))
            .data(&points),
    );
    let label = |t: String| Span::styled(t, theme.style(Role::Label));
    Chart::new(datasets)
        .legend_position(None)
        .x_axis(
            Axis::default()
                .bounds([1.0, x_max])
                .labels([label("1".into()), label(total.to_string())])
                .style(theme.style(Role::Dim)),
        )
        .y_axis(
            Axis::default()
                .bounds([lo, hi])
                .labels([label(format!("{lo:>6.2}")), label(format!("{hi:>6.2}"))])
                .style(theme.style(Role::Dim)),
        )
        .render(inner, buf);
    if theme.ascii {
        super::theme::asciify(inner, buf);
    }
}
