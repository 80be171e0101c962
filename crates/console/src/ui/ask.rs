//! The open question (`app::ask`) in a box over the panes; the message
//! line under the status line says it too, for text output.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};

use super::theme::{Role, Theme};
use crate::app::App;

pub fn render_ask(app: &App, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let Some(a) = &app.asking else {
        return;
    };
    let text = a.question();
    let (q, how) = text.split_once("? ").map_or((text.as_str(), ""), |(q, h)| (q, h));
    let lines = vec![
        Line::from(Span::styled(format!("{q}?"), theme.style(Role::Strong))),
        Line::from(Span::styled(how.to_string(), theme.style(Role::Label))),
    ];
    let w = (q.chars().count().max(how.chars().count()) + 4).min(usize::from(area.width)) as u16;
    let inner_w = usize::from(w.saturating_sub(2)).max(1);
    let rows: usize = lines.iter().map(|l| l.width().div_ceil(inner_w).max(1)).sum();
    let popup = super::centered(area, w, rows as u16 + 2);
    Clear.render(popup, buf);
    let block = theme.block(" ? ".to_string(), Role::Warn);
    let inner = block.inner(popup);
    block.render(popup, buf);
    Paragraph::new(lines).wrap(Wrap { trim: true }).render(inner, buf);
}
