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
