//! The link's ages by the app's clock: they count on while nothing
//! arrives, the vehicle turns stale after the heartbeat timeout, and a
//! loss and a reconnect are said and kept.

use std::time::{Duration, Instant};

use super::ready;
use crate::app::link::{LinkAction, LinkNoteKind, LinkSnapshot, LinkView};
use crate::app::{Action, update};
use wxplan_link::{Connection, LinkState};

/// A connected vehicle whose last heartbeat and message came at `at`.
fn heard_at(at: Instant) -> LinkState {
    LinkState {
        connection: Connection::Connected,
        last_heartbeat: Some(at),
        last_message: Some(at),
        ..LinkState::default()
    }
}

fn copy(state: LinkState, now: Instant) -> Action {
    Action::Link(LinkAction::State(Box::new(LinkSnapshot::at(state, now))))
}

fn tick(now: Instant) -> Action {
    Action::Link(LinkAction::Tick(now))
}

#[test]
fn ages_count_on_by_the_clock_and_a_reconnect_is_kept() {
    let mut a = ready();
    a.link = Some(LinkView::new("udpout:127.0.0.1:14550"));
    let t0 = Instant::now();
    let s = Duration::from_secs;
    update(&mut a, copy(heard_at(t0), t0));
    let l = a.link.as_ref().expect("a link");
    assert_eq!(l.connection(), Connection::Connected);
    assert!(!l.stale());

    // Within the timeout: connected, the age as of the tick.
    update(&mut a, tick(t0 + s(2)));
    let l = a.link.as_ref().expect("a link");
    assert_eq!(l.snap.as_ref().and_then(|s| s.heartbeat_age_s), Some(2.0));
    assert_eq!(l.connection(), Connection::Connected);

    // 14 s of silence, and the link's own state still says connected (its
    // timer has not run): lost by the console's clock, stale, said once.
    update(&mut a, tick(t0 + s(14)));
    let l = a.link.as_ref().expect("a link");
    assert_eq!(l.connection(), Connection::Lost);
    assert!(l.stale());
    assert_eq!(l.lost_for_s(), Some(14.0));
    assert_eq!(l.snap.as_ref().and_then(|s| s.message_age_s), Some(14.0));
    assert!(
        a.message.as_deref().is_some_and(|m| m.contains("LOST")),
        "{:?}",
        a.message
    );
    assert_eq!(l.notes.len(), 1);
    assert_eq!(l.notes[0].kind, LinkNoteKind::Lost);
    update(&mut a, tick(t0 + s(15)));
    assert_eq!(a.link.as_ref().map(|l| l.notes.len()), Some(1), "said once");

    // A heartbeat again: regained, after how long without one.
    update(&mut a, copy(heard_at(t0 + s(16)), t0 + s(16)));
    let l = a.link.as_ref().expect("a link");
    assert_eq!(l.connection(), Connection::Connected);
    assert!(!l.stale());
    assert_eq!(l.notes.len(), 2);
    assert_eq!(l.notes[1].kind, LinkNoteKind::Regained { after_s: 15.0 });
    assert!(
        a.message.as_deref().is_some_and(|m| m.contains("regained after 15 s")),
        "{:?}",
        a.message
    );
}

#[test]
fn a_vehicle_never_heard_is_waiting_not_lost() {
    let mut a = ready();
    a.link = Some(LinkView::new("udpout:127.0.0.1:14550"));
    let t0 = Instant::now();
    update(&mut a, copy(LinkState::default(), t0));
    update(&mut a, tick(t0 + Duration::from_secs(60)));
    let l = a.link.as_ref().expect("a link");
    assert_eq!(l.connection(), Connection::Waiting);
    assert!(!l.stale());
    assert!(l.notes.is_empty());
}
