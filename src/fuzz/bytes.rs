//! Byte-level inputs: a valid sample of a kind serialized to CDR, then mutated (bits
//! flipped, bytes inserted, deleted or overwritten, lengths clobbered, truncated), or
//! random bytes altogether; decoded with the node's own decoder (`msgs::cdr::from_cdr`,
//! the RustDDS CDR deserializer the subscriptions use).

use msgs::cdr::{from_cdr, to_cdr, CdrError};
use rand::RngExt;

use super::inputs::{self, Episode, Input, Kind};
use super::values::Values;

/// The CDR payload of a clean sample of `kind` (the structured generator at its current
/// hostility: a mutated sample may start out hostile as well).
pub fn sample(v: &mut Values, ep: &mut Episode, kind: Kind) -> Vec<u8> {
    let encoded = match kind {
        Kind::SaveMap => to_cdr(&inputs::save_map(v)),
        Kind::LoadMap => to_cdr(&inputs::load_map(v)),
        Kind::Clock => to_cdr(&inputs::clock(v, ep)),
        Kind::ChangeState => to_cdr(&inputs::change_state(v)),
        Kind::Reset | Kind::Pause | Kind::Resume => to_cdr(&msgs::std_srvs::TriggerRequest {
            structure_needs_at_least_one_member: 0,
        }),
        _ => match inputs::generate(v, ep, Some(kind)).1 {
            Input::Odometry(m) => to_cdr(&*m),
            Input::Detections(m) => to_cdr(&m),
            Input::Tf(m, _) => to_cdr(&m),
            Input::InitialPose(m) => to_cdr(&*m),
            Input::SetPose(m) => to_cdr(&*m),
            Input::SetParameters(m) => to_cdr(&m),
            Input::SetParametersAtomically(m) => to_cdr(&m),
            // The generator's tick: an empty payload, as good a mutation seed as any.
            Input::Trigger(_) | Input::DecodeOnly(_) | Input::Tick => Ok(vec![0, 1, 0, 0]),
        },
    };
    encoded.expect("every generated message serializes")
}

/// `bytes` mutated one to four times, or replaced by random bytes.
pub fn mutate(v: &mut Values, mut bytes: Vec<u8>) -> Vec<u8> {
    let rng = &mut v.rng;
    if rng.random_bool(0.1) {
        let n = rng.random_range(0..300);
        let mut out: Vec<u8> = (0..n).map(|_| rng.random()).collect();
        // Half of them with a valid encapsulation header, so the body is parsed.
        if rng.random_bool(0.5) && out.len() >= 4 {
            out[..4].copy_from_slice(&[0, 1, 0, 0]);
        }
        return out;
    }
    for _ in 0..rng.random_range(1..5) {
        let len = bytes.len();
        let at = rng.random_range(0..len.max(1));
        match rng.random_range(0..7) {
            0 if len > 0 => bytes[at] ^= 1 << rng.random_range(0..8),
            1 => {
                let n = rng.random_range(1..16);
                let junk: Vec<u8> = (0..n).map(|_| rng.random()).collect();
                bytes.splice(at.min(len)..at.min(len), junk);
            }
            2 if len > 0 => {
                let end = (at + rng.random_range(1..16)).min(len);
                bytes.drain(at..end);
            }
            3 => bytes.truncate(rng.random_range(0..len.max(1))),
            // A length (or count) field clobbered with an extreme value.
            4 if len >= 4 => {
                let at = rng.random_range(0..=len - 4) & !3;
                let n: u32 = [u32::MAX, 0x7fff_ffff, 0x0100_0000, 0, 1][rng.random_range(0..5)];
                bytes[at..at + 4].copy_from_slice(&n.to_le_bytes());
            }
            // A float overwritten with NaN or ∞.
            5 if len >= 8 => {
                let at = rng.random_range(0..=len - 8) & !7;
                let f = [f64::NAN, f64::INFINITY, -f64::MAX][rng.random_range(0..3)];
                bytes[at..at + 8].copy_from_slice(&f.to_le_bytes());
            }
            _ if len > 0 => bytes[at] = rng.random(),
            _ => bytes.push(rng.random()),
        }
    }
    bytes
}

/// `bytes` decoded as `kind`, with the input it becomes.
pub fn decode(kind: Kind, bytes: &[u8]) -> Result<Input, CdrError> {
    Ok(match kind {
        Kind::Odometry => Input::Odometry(Box::new(from_cdr(bytes)?)),
        Kind::Detections => Input::Detections(from_cdr(bytes)?),
        Kind::Tf => Input::Tf(from_cdr(bytes)?, false),
        Kind::TfStatic => Input::Tf(from_cdr(bytes)?, true),
        Kind::InitialPose => Input::InitialPose(Box::new(from_cdr(bytes)?)),
        Kind::SetPose => Input::SetPose(Box::new(from_cdr(bytes)?)),
        Kind::Reset | Kind::Pause | Kind::Resume => {
            from_cdr::<msgs::std_srvs::TriggerRequest>(bytes)?;
            Input::Trigger(kind)
        }
        Kind::SetParameters => Input::SetParameters(from_cdr(bytes)?),
        Kind::SetParametersAtomically => Input::SetParametersAtomically(from_cdr(bytes)?),
        Kind::SaveMap => {
            from_cdr::<msgs::ekf_slam_msgs::SaveMapRequest>(bytes)?;
            Input::DecodeOnly(kind)
        }
        Kind::LoadMap => {
            from_cdr::<msgs::ekf_slam_msgs::LoadMapRequest>(bytes)?;
            Input::DecodeOnly(kind)
        }
        Kind::Clock => {
            from_cdr::<msgs::rosgraph_msgs::Clock>(bytes)?;
            Input::DecodeOnly(kind)
        }
        Kind::ChangeState => {
            from_cdr::<msgs::lifecycle_msgs::ChangeStateRequest>(bytes)?;
            Input::DecodeOnly(kind)
        }
    })
}
