use super::*;

fn ids(steps: &[Step]) -> Vec<u8> {
    steps.iter().map(|s| s.id).collect()
}

#[test]
fn starts_unconfigured_with_configure_and_shutdown_available() {
    let m = Lifecycle::new();
    assert_eq!(m.state(), State::Unconfigured);
    assert_eq!(ids(&m.available()), [1, 5]);
    let configure = &m.available()[0];
    assert_eq!(
        (configure.label, configure.start, configure.goal),
        ("configure", State::Unconfigured, State::Configuring)
    );
}

#[test]
fn full_cycle_walks_the_rep_2002_states_and_steps() {
    let mut m = Lifecycle::new();
    let mut walk = |id: u8, ok: bool| {
        let t = m.resolve(id, "").unwrap();
        let steps = m.take(t, |_| ok).unwrap();
        (steps, m.state())
    };
    let (s, st) = walk(1, true);
    assert_eq!(st, State::Inactive);
    assert_eq!(
        s.iter()
            .map(|s| (s.id, s.label, s.start, s.goal))
            .collect::<Vec<_>>(),
        [
            (1, "configure", State::Unconfigured, State::Configuring),
            (
                10,
                "transition_success",
                State::Configuring,
                State::Inactive
            ),
        ]
    );
    assert_eq!(walk(3, true).1, State::Active);
    assert_eq!(walk(4, true).1, State::Inactive);
    assert_eq!(walk(2, true).1, State::Unconfigured);
    let (s, st) = walk(5, true);
    assert_eq!(st, State::Finalized);
    assert_eq!(ids(&s), [5, 50]);
    assert!(m.available().is_empty());
}

#[test]
fn a_failed_callback_returns_to_the_start_except_for_shutdown() {
    let mut m = Lifecycle::new();
    let [_, leave] = m.take(Transition::Configure, |_| false).unwrap();
    assert_eq!(
        (leave.id, leave.label, leave.goal),
        (11, "transition_failure", State::Unconfigured)
    );
    assert_eq!(m.state(), State::Unconfigured);
    m.take(Transition::Configure, |_| true).unwrap();
    m.take(Transition::Activate, |_| false).unwrap();
    assert_eq!(m.state(), State::Inactive);
    let [_, leave] = m.take(Transition::InactiveShutdown, |_| false).unwrap();
    assert_eq!((leave.id, leave.goal), (51, State::Finalized));
}

#[test]
fn invalid_transitions_are_refused_and_leave_the_state() {
    let mut m = Lifecycle::new();
    assert_eq!(
        m.resolve(3, ""),
        Err(Refused::NotAvailable {
            transition: "activate",
            state: "unconfigured"
        })
    );
    assert!(matches!(
        m.resolve(77, ""),
        Err(Refused::Unknown { id: 77, .. })
    ));
    assert!(matches!(
        m.resolve(0, "explode"),
        Err(Refused::Unknown { .. })
    ));
    // By ID: the active shutdown is not the unconfigured one.
    assert!(m.resolve(7, "").is_err());
    let mut called = false;
    assert!(m
        .take(Transition::Deactivate, |_| {
            called = true;
            true
        })
        .is_err());
    assert!(!called, "a refused transition runs no callback");
    assert_eq!(m.state(), State::Unconfigured);
}

#[test]
fn labels_resolve_from_the_current_state() {
    let mut m = Lifecycle::new();
    assert_eq!(
        m.resolve(0, "shutdown"),
        Ok(Transition::UnconfiguredShutdown)
    );
    m.take(m.resolve(0, "configure").unwrap(), |_| true)
        .unwrap();
    assert_eq!(m.resolve(0, "shutdown"), Ok(Transition::InactiveShutdown));
    m.take(m.resolve(0, "activate").unwrap(), |_| true).unwrap();
    assert_eq!(m.resolve(0, "shutdown"), Ok(Transition::ActiveShutdown));
    assert_eq!(ids(&m.available()), [4, 7]);
}

#[test]
fn graph_lists_every_step_once() {
    let g = Lifecycle::graph();
    // 7 primary transitions, success and failure of 4 callbacks + the shared shutdown one.
    assert_eq!(g.len(), 7 + 2 * 5);
    for s in &g {
        assert_eq!(g.iter().filter(|o| *o == s).count(), 1);
    }
    assert!(g.contains(&Step {
        id: 41,
        label: "transition_failure",
        start: State::Deactivating,
        goal: State::Active
    }));
    assert_eq!(State::ALL.len(), 10);
    assert_eq!(State::Active.to_msg().label, "active");
}
