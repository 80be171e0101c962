//! The metrics pane and the convergence chart.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

use super::theme::{Role, Theme};
use crate::app::{App, OptimumState};
use crate::mission::{GlobalUpdate, Selection};
use crate::planner::Algorithm;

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

/// The variant text: the planner's own once it has finished, else the
/// mission's settings.
pub fn variant(app: &App) -> String {
    if let Some(v) = &app.run.variant {
        return v.clone();
    }
    match app.run.algorithm {
        Algorithm::Iiwd => {
            let p = &app.mission.iiwd;
            let update = match p.global_update {
                GlobalUpdate::Paper => "paper",
                GlobalUpdate::Shah2009 => "shah2009",
            };
            let sel = match p.selection {
                Selection::Inverse => "inverse",
                Selection::Literal => "literal",
            };
            let soil = if p.use_soil { "" } else { ", no soil" };
            format!("{update}, {sel}, eps {}{soil}", p.epsilon)
        }
        Algorithm::Optimal => "exact".into(),
        Algorithm::Aco => crate::planner::aco::Aco::new(app.mission.aco.clone()).variant(),
        Algorithm::Ga => crate::planner::ga::Ga::new(app.mission.ga.clone()).variant(),
        Algorithm::Qlearn | Algorithm::QlearnTime => {
            let reward = if app.run.algorithm == Algorithm::Qlearn {
                crate::planner::qlearn::Reward::Paper
            } else {
                crate::planner::qlearn::Reward::Time
            };
            crate::planner::qlearn::Qlearn::new(app.mission.qlearn.clone(), reward).variant()
        }
    }
}

/// The metrics lines.
pub fn metrics_lines(app: &App, theme: &Theme) -> Vec<Line<'static>> {
    let g = theme.glyphs();
    let r = &app.run;
    let mut lines = Vec::new();
    lines.push(Line::from(vec![
        label(theme, "algorithm"),
        value(theme, r.algorithm.name().to_string()),
    ]));
    lines.push(Line::from(vec![label(theme, "variant"), dim(theme, variant(app))]));
    let total = if r.total > 0 {
        r.total.to_string()
    } else if r.algorithm == Algorithm::Iiwd {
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
    lines.push(Line::from(vec![
        label(theme, "drops"),
        value(theme, drops),
        dim(theme, distinct),
    ]));
    let opt = match &app.optimum.state {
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
    };
    lines.push(Line::from(vec![label(theme, "optimum"), opt]));
    lines
}

pub fn render_metrics(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let block = theme.block(" metrics ".to_string(), Role::Dim);
    let inner = block.inner(area);
    block.render(area, buf);
    Paragraph::new(metrics_lines(app, theme)).render(inner, buf);
}

/// The best flight time per iteration, with the optimum as a line.
pub fn render_chart(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let g = theme.glyphs();
    let title = format!(" best time (h) per iteration  {} optimum ", g.hline.repeat(2));
    let block = theme.block(title, Role::Dim);
    let inner = block.inner(area);
    block.render(area, buf);
    const LABEL_W: u16 = 7;
    if inner.width <= LABEL_W + 2 || inner.height < 3 {
        return;
    }
    let hist = &app.run.history;
    let opt = app.optimum_found().map(|f| f.eval.metrics.flight_time_h);
    let finite: Vec<f64> = hist.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        let msg = match (app.running(), app.run.iteration) {
            (true, 0) => "waiting for the first iteration",
            (false, 0) => "no iterations reported",
            _ => "no path yet",
        };
        buf.set_string(inner.x, inner.y, msg, theme.style(Role::Dim));
        return;
    }
    let mut lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let mut hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if let Some(o) = opt {
        lo = lo.min(o);
        hi = hi.max(o);
    }
    if hi - lo < 1e-9 {
        let pad = (hi.abs() * 0.01).max(0.01);
        lo -= pad;
        hi += pad;
    }
    let plot = Rect::new(inner.x + LABEL_W, inner.y, inner.width - LABEL_W, inner.height - 1);
    let (pw, ph) = (usize::from(plot.width), usize::from(plot.height));
    let row_of = |v: f64| -> u16 {
        let t = ((hi - v) / (hi - lo)).clamp(0.0, 1.0);
        plot.y + (t * (ph - 1) as f64).round() as u16
    };
    buf.set_string(inner.x, plot.y, format!("{hi:>6.2}"), theme.style(Role::Label));
    buf.set_string(
        inner.x,
        plot.y + plot.height - 1,
        format!("{lo:>6.2}"),
        theme.style(Role::Label),
    );
    if let Some(o) = opt {
        let y = row_of(o);
        for x in plot.x..plot.x + plot.width {
            buf.set_string(x, y, g.hline, theme.style(Role::Optimum));
        }
    }
    let total = app.run.total.max(hist.len()).max(1);
    for col in 0..pw {
        // The iteration this column stands for (1-based).
        let it = if pw > 1 {
            col * (total - 1) / (pw - 1) + 1
        } else {
            total
        };
        if it > hist.len() {
            break;
        }
        let v = hist[it - 1];
        if v.is_finite() {
            buf.set_string(plot.x + col as u16, row_of(v), g.point, theme.style(Role::Path));
        }
    }
    let axis_y = inner.y + inner.height - 1;
    buf.set_string(plot.x, axis_y, "1", theme.style(Role::Label));
    let end = format!("{total}");
    let ex = plot.x + plot.width.saturating_sub(end.len() as u16);
    buf.set_string(ex, axis_y, end, theme.style(Role::Label));
}
