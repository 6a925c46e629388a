//! CDR (de)serialization exactly as ros2-client puts messages on the wire: the 4-byte
//! encapsulation header (`00 01 00 00`, CDR little endian) followed by the body encoded by
//! RustDDS's serde CDR serializer, the same adapter ros2-client's publishers use.
//!
//! Use these for tests and recordings; nodes publish through ros2-client directly.

use std::fmt;

use ros2_client::dds::rustdds::{
    no_key::SerializerAdapter,
    serialization::{deserialize_from_cdr_with_rep_id, CDRSerializerAdapter},
    RepresentationIdentifier,
};
use serde::{de::DeserializeOwned, Serialize};

/// Error of [`to_cdr`] / [`from_cdr`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CdrError(String);

impl fmt::Display for CdrError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "CDR: {}", self.0)
    }
}

impl std::error::Error for CdrError {}

/// Serializes `value` as a complete serialized payload: encapsulation header + CDR LE body,
/// i.e. the same bytes as rclpy's `serialize_message`.
pub fn to_cdr<T: Serialize>(value: &T) -> Result<Vec<u8>, CdrError> {
    let rep_id = <CDRSerializerAdapter<T> as SerializerAdapter<T>>::output_encoding();
    let body = <CDRSerializerAdapter<T> as SerializerAdapter<T>>::to_bytes(value)
        .map_err(|e| CdrError(e.to_string()))?;
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&rep_id.to_bytes());
    out.extend_from_slice(&[0, 0]); // representation options
    out.extend_from_slice(&body);
    Ok(out)
}

/// Deserializes a complete serialized payload (encapsulation header + CDR body, either
/// endianness). More than 3 bytes left after the value are an error.
pub fn from_cdr<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CdrError> {
    if bytes.len() < 4 {
        return Err(CdrError(format!(
            "{} bytes, shorter than the header",
            bytes.len()
        )));
    }
    let rep_id =
        RepresentationIdentifier::from_bytes(&bytes[..2]).map_err(|e| CdrError(e.to_string()))?;
    if rep_id != RepresentationIdentifier::CDR_LE && rep_id != RepresentationIdentifier::CDR_BE {
        return Err(CdrError(format!("unsupported representation {rep_id:?}")));
    }
    let (value, used) = deserialize_from_cdr_with_rep_id::<T>(&bytes[4..], rep_id)
        .map_err(|e| CdrError(e.to_string()))?;
    // Some writers pad the payload to a multiple of 4 bytes: accept up to 3 trailing bytes.
    let extra = bytes.len() - 4 - used;
    if extra > 3 {
        return Err(CdrError(format!(
            "{extra} unexpected bytes after the value"
        )));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{builtin_interfaces::Time, std_msgs::Header};

    #[test]
    fn reads_both_endiannesses_and_rejects_garbage() {
        let h = Header::new(
            Time {
                sec: -2,
                nanosec: 3,
            },
            "ab",
        );
        let le = to_cdr(&h).unwrap();
        assert_eq!(
            le,
            [0, 1, 0, 0, 254, 255, 255, 255, 3, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0]
        );
        let be = [
            0, 0, 0, 0, 255, 255, 255, 254, 0, 0, 0, 3, 0, 0, 0, 3, b'a', b'b', 0,
        ];
        assert_eq!(from_cdr::<Header>(&be).unwrap(), h);
        let mut padded = le.clone();
        padded.push(0);
        assert_eq!(from_cdr::<Header>(&padded).unwrap(), h);
        padded.extend([0; 3]);
        assert!(from_cdr::<Header>(&padded).is_err());
        assert!(from_cdr::<Header>(&le[..3]).is_err());
        assert!(from_cdr::<Header>(&le[..10]).is_err());
        assert!(from_cdr::<Header>(&[0, 2, 0, 0, 0, 0, 0, 0]).is_err()); // PL_CDR_BE
    }
}
