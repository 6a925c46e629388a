use super::*;

#[test]
fn running_admits_everything_and_refuses_a_step() {
    let mut g = StepGate::default();
    assert!(g.admit() && g.admit());
    assert!(g.step().unwrap_err().contains("not paused"));
    assert!(g.resume(Instant::now()).unwrap_err().contains("not paused"));
    assert_eq!(g.paused_total(Instant::now()), Duration::ZERO);
}

#[test]
fn paused_each_step_admits_exactly_one_phase() {
    let t0 = Instant::now();
    let mut g = StepGate::default();
    g.pause(t0).unwrap();
    assert!(g.pause(t0).unwrap_err().contains("already paused"));
    assert!(!g.admit(), "a paused gate let a phase out");
    g.step().unwrap();
    assert!(g.step().unwrap_err().contains("not been published"));
    assert!(g.admit());
    assert!(!g.admit(), "one step let two phases out");
    g.step().unwrap();
    assert!(g.admit());
    assert!(!g.admit());
}

#[test]
fn resume_goes_on_and_the_pacing_skips_the_pause() {
    let t0 = Instant::now();
    let mut g = StepGate::default();
    g.pause(t0).unwrap();
    let t1 = t0 + Duration::from_secs(3);
    assert_eq!(g.paused_total(t1), Duration::from_secs(3));
    g.step().unwrap();
    g.resume(t1).unwrap();
    assert!(g.admit() && g.admit(), "a resumed gate holds phases back");
    let t2 = t1 + Duration::from_secs(5);
    assert_eq!(g.paused_total(t2), Duration::from_secs(3));
    g.pause(t2).unwrap();
    assert_eq!(
        g.paused_total(t2 + Duration::from_secs(1)),
        Duration::from_secs(4)
    );
}

#[test]
fn a_gate_started_paused_holds_until_a_step_or_resume() {
    let t0 = Instant::now();
    let mut g = StepGate::new(true, t0);
    assert!(!g.admit());
    assert!(g.pause(t0).unwrap_err().contains("already paused"));
    g.step().unwrap();
    assert!(g.admit());
    assert!(!g.admit());
    g.resume(t0 + Duration::from_millis(5)).unwrap();
    assert!(g.admit());
    assert_eq!(
        g.paused_total(t0 + Duration::from_secs(1)),
        Duration::from_millis(5)
    );
    assert!(StepGate::new(false, t0).admit());
}
