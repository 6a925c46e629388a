use super::*;

#[test]
fn commands_parse_and_bad_ones_say_what_is_accepted() {
    assert_eq!(Command::parse(r#"{"cmd":"step"}"#), Ok(Command::Step));
    assert_eq!(Command::parse(r#"{"cmd":"pause"}"#), Ok(Command::Pause));
    assert_eq!(
        Command::parse(r#"{"cmd":"play","speed":2.5}"#),
        Ok(Command::Play { speed: 2.5 })
    );
    let e = Command::parse(r#"{"cmd":"jump"}"#).unwrap_err();
    assert!(e.contains("expected"), "{e}");
    assert!(Command::parse("not json").is_err());
    let e = Command::parse(r#"{"cmd":"play","speed":0}"#).unwrap_err();
    assert!(e.contains("speed"), "{e}");
}

#[test]
fn the_simulators_step_answers_are_read() {
    assert_eq!(
        parse_step_response("published the prediction: odom at t = 3.250000000 s"),
        Some((Phase::Prediction, 3.25))
    );
    assert_eq!(
        parse_step_response("published the observation: 2 detections at t = 4.000000000 s"),
        Some((Phase::Observation, 4.0))
    );
    assert_eq!(parse_step_response("resumed"), None);
}

#[test]
fn play_holds_each_phase_until_the_wall_clock_catches_up() {
    let now = Instant::now();
    let mut p = Player::new(2.0);
    assert_eq!(p.next_due(), None);
    // Prediction at t = 1 s: the origin; the observation may follow half a step later.
    p.published(Phase::Prediction, 1.0, 0.25, now);
    assert_eq!(p.next_due(), Some(now + Duration::from_secs_f64(0.0625)));
    // Its observation: the next prediction one step after t = 1 s at ×2.
    p.published(Phase::Observation, 1.0, 0.25, now);
    assert_eq!(p.next_due(), Some(now + Duration::from_secs_f64(0.125)));
    // Four steps later, wherever the wall clock is: t = 2 s maps to 0.5 s after the origin.
    p.published(Phase::Prediction, 2.0, 0.25, now + Duration::from_secs(3));
    assert_eq!(p.next_due(), Some(now + Duration::from_secs_f64(0.5625)));
}

fn attached(paused: Option<bool>) -> GateClient {
    let mut g = GateClient::new(paused);
    g.attached("/sim_node");
    g
}

const PREDICTION: &str = "published the prediction: odom at t = 0.250000000 s";

#[test]
fn without_a_simulator_commands_do_nothing_and_say_why() {
    let mut g = GateClient::new(None);
    assert_eq!(g.command(Command::Step), None);
    assert!(
        g.controls.status.contains("no simulator"),
        "{}",
        g.controls.status
    );
    assert!(!g.controls.available);
}

#[test]
fn play_pauses_an_unknown_simulator_first_then_steps_on_its_own() {
    let now = Instant::now();
    let mut g = attached(None);
    assert_eq!(
        g.command(Command::Play { speed: 2.0 }),
        Some(Service::Pause)
    );
    assert!(!g.play_ready(now), "no step before the pause is answered");
    assert_eq!(
        g.answered(Ok((false, "already paused".into())), 0.25, now),
        None
    );
    assert_eq!(g.controls.paused, Some(true));
    assert_eq!(g.controls.playing, Some(2.0));
    assert!(g.play_ready(now));
    assert_eq!(g.play_step(now), Some(Service::Step));
    assert_eq!(g.play_step(now), None, "one call at a time");
    g.answered(Ok((true, PREDICTION.into())), 0.25, now);
    // Half a step at ×2 after the origin.
    assert_eq!(g.play_due(), Some(now + Duration::from_secs_f64(0.0625)));
    assert!(!g.play_ready(now));
    assert!(g.play_ready(now + Duration::from_millis(70)));
}

#[test]
fn pause_stops_the_play_at_once_even_while_a_step_is_answered() {
    let now = Instant::now();
    let mut g = attached(Some(true));
    assert_eq!(g.command(Command::Play { speed: 10.0 }), None);
    assert_eq!(g.play_step(now), Some(Service::Step));
    // The page pauses while the step is in flight: no call is needed, none follows.
    assert_eq!(g.command(Command::Pause), None);
    assert_eq!(g.controls.playing, None);
    assert_eq!(g.answered(Ok((true, PREDICTION.into())), 0.25, now), None);
    assert!(!g.play_ready(now + Duration::from_secs(10)));
    assert_eq!(g.controls.paused, Some(true));
}

#[test]
fn a_command_during_a_call_waits_for_its_answer() {
    let now = Instant::now();
    let mut g = attached(Some(true));
    assert_eq!(g.command(Command::Step), Some(Service::Step));
    assert_eq!(g.command(Command::Resume), None);
    assert_eq!(
        g.answered(Ok((true, PREDICTION.into())), 0.25, now),
        Some(Service::Resume)
    );
    assert_eq!(g.answered(Ok((true, "resumed".into())), 0.25, now), None);
    assert_eq!(g.controls.paused, Some(false));
    // Stepping a running simulator is refused by it; the page shows why.
    assert_eq!(g.command(Command::Step), Some(Service::Step));
    g.answered(Ok((false, "not paused: ~/pause first".into())), 0.25, now);
    assert!(g.controls.status.contains("not paused"));
}

#[test]
fn a_call_without_answer_ends_the_play_and_says_why() {
    let now = Instant::now();
    let mut g = attached(Some(true));
    g.command(Command::Play { speed: 1.0 });
    assert_eq!(g.play_step(now), Some(Service::Step));
    g.answered(Err("no answer within 10 s".into()), 0.25, now);
    assert_eq!(g.controls.playing, None);
    assert!(g.controls.status.contains("no answer"));
    assert!(!g.play_ready(now));
}

#[test]
fn a_seed_is_read_from_text_or_an_integer_and_bad_ones_say_why() {
    let restart = |s: &str| Command::parse(&format!(r#"{{"cmd":"restart","seed":{s}}}"#));
    assert_eq!(restart(r#""42""#), Ok(Command::Restart { seed: 42 }));
    assert_eq!(restart(r#"" 7 ""#), Ok(Command::Restart { seed: 7 }));
    assert_eq!(restart("0"), Ok(Command::Restart { seed: 0 }));
    assert_eq!(
        restart(r#""9223372036854775807""#),
        Ok(Command::Restart { seed: MAX_SEED })
    );
    for (bad, why) in [
        (r#""9223372036854775808""#, "out of range"),
        (r#""99999999999999999999999""#, "out of range"),
        (r#""abc""#, "not a whole number"),
        (r#""-3""#, "not a whole number"),
        (r#""1.5""#, "not a whole number"),
        ("-3", "not a whole number"),
        ("2.5", "not a whole number"),
        (r#""""#, "enter a seed"),
        ("null", "no seed"),
        ("[1]", "not a number"),
    ] {
        let e = restart(bad).unwrap_err();
        assert!(e.contains(why), "{bad}: {e}");
        assert!(e.contains("0 to 9223372036854775807"), "{bad}: {e}");
    }
    let e = Command::parse(r#"{"cmd":"restart"}"#).unwrap_err();
    assert!(e.contains("no seed"), "{e}");
    // Not through serde's own tag: the seed is always validated.
    assert!(Command::parse(r#"{"cmd":"Restart","seed":1}"#).is_err());
}

#[test]
fn a_restart_goes_on_only_where_the_simulator_can_be_started_again() {
    let mut g = GateClient::new(Some(true));
    // No simulator: refused, and said so.
    assert!(!g.restart(5, true));
    assert!(g.controls.status.contains("only `ekf-slam demo --web`"));
    g.attached("/sim_node");
    // A live simulator that the view did not start (`ekf-slam view`).
    assert!(!g.restart(5, false));
    assert!(g.controls.status.contains("seed is fixed"));
    // The demo: passed on, and the view's play stops.
    assert_eq!(g.command(Command::Play { speed: 2.0 }), None);
    assert_eq!(g.controls.playing, Some(2.0));
    assert!(g.restart(5, true));
    assert_eq!(g.controls.playing, None);
    assert!(
        g.controls.status.contains("seed 5"),
        "{}",
        g.controls.status
    );
    assert!(!g.play_ready(Instant::now()));
}
