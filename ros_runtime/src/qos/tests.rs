use super::*;

fn parts(q: &QosProfile) -> (bool, bool, usize) {
    let reliable = matches!(q.reliability, Reliability::Reliable { .. });
    let transient = q.durability == Durability::TransientLocal;
    let History::KeepLast { depth } = q.history else {
        panic!("keep all")
    };
    (reliable, transient, depth)
}

#[test]
fn presets() {
    assert_eq!(parts(&default_qos()), (true, false, 10));
    assert_eq!(parts(&sensor_reliable(200)), (true, false, 200));
    assert_eq!(parts(&sensor_reliable(0)), (true, false, 1));
    assert_eq!(parts(&sensor_input(true, 50)), (true, false, 50));
    assert_eq!(parts(&sensor_input(false, 0)), (false, false, 1));
    assert_eq!(parts(&latched()), (true, true, 1));
    assert_eq!(parts(&clock()), (false, false, 1));
    assert_eq!(parts(&tf()), (true, false, 100));
    assert_eq!(parts(&tf_listener()), (false, false, 100));
    assert_eq!(parts(&tf_static()), (true, true, 1));
    assert_eq!(parts(&tf_static_listener()), (true, true, 100));
    assert_eq!(parts(&diagnostics()), (true, false, 1));
    assert_eq!(default_qos().deadline, None);
    assert_eq!(default_qos().lifespan, None);
}
