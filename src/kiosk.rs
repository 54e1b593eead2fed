//! The kiosk's curator PIN, kept only as a salted, stretched hash (BLAKE3 keyed by a purpose
//! string, then iterated `rounds` times), so the config file never holds the PIN and a copy of
//! it does not give the PIN away cheaply. Bytes in, bytes out: the files are the callers'.

use serde::{Deserialize, Serialize};

/// Hash iterations: about a tenth of a second to check a PIN here (2 M BLAKE3 blocks), nothing for a
/// curator and makes trying all ten thousand 4-digit PINs take a quarter of an hour.
pub const ROUNDS: u32 = 2_000_000;

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PinLock {
    /// Hex.
    pub salt: String,
    /// Hex.
    pub hash: String,
    pub rounds: u32,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PinError {
    #[error("a PIN is 4 to 12 digits")]
    Shape,
    #[error(
        "the kiosk settings are not readable ({0}); set the PIN again with `hakka-museum kiosk-pin`"
    )]
    Corrupt(String),
}

fn stretch(salt: &[u8], pin: &str, rounds: u32) -> [u8; 32] {
    let mut h = blake3::Hasher::new_derive_key("hakka-museum kiosk curator PIN v1");
    h.update(salt);
    h.update(pin.as_bytes());
    let mut out = *h.finalize().as_bytes();
    for _ in 0..rounds {
        out = *blake3::hash(&out).as_bytes();
    }
    out
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(s: &str) -> Option<Vec<u8>> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(s.get(i..i + 2)?, 16).ok())
        .collect()
}

impl PinLock {
    /// A lock for `pin` with a fresh salt (from the system's randomness: 16 bytes, given).
    pub fn new(pin: &str, salt: [u8; 16]) -> Result<PinLock, PinError> {
        let pin = pin.trim();
        if !(4..=12).contains(&pin.len()) || !pin.chars().all(|c| c.is_ascii_digit()) {
            return Err(PinError::Shape);
        }
        Ok(PinLock {
            salt: hex(&salt),
            hash: hex(&stretch(&salt, pin, ROUNDS)),
            rounds: ROUNDS,
        })
    }

    /// Whether `pin` opens the lock (compared in constant time).
    pub fn opens(&self, pin: &str) -> bool {
        let (Some(salt), Some(want)) = (unhex(&self.salt), unhex(&self.hash)) else {
            return false;
        };
        let got = stretch(&salt, pin.trim(), self.rounds);
        want.len() == got.len() && want.iter().zip(&got).fold(0u8, |a, (x, y)| a | (x ^ y)) == 0
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("plain data")
    }

    pub fn from_json(text: &str) -> Result<PinLock, PinError> {
        let lock: PinLock =
            serde_json::from_str(text).map_err(|e| PinError::Corrupt(e.to_string()))?;
        if unhex(&lock.salt).is_none() || unhex(&lock.hash).map(|h| h.len()) != Some(32) {
            return Err(PinError::Corrupt("the hash is not 32 hex bytes".into()));
        }
        Ok(lock)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_right_pin_opens_and_the_file_never_holds_it() {
        let lock = PinLock::new("4711", [7; 16]).unwrap();
        assert!(lock.opens("4711"));
        assert!(!lock.opens("4712"));
        assert!(!lock.opens(""));
        let json = lock.to_json();
        assert!(!json.contains("4711"));
        let back = PinLock::from_json(&json).unwrap();
        assert!(back.opens("4711"));
        // The salt matters: the same PIN with another salt is another hash.
        assert_ne!(PinLock::new("4711", [8; 16]).unwrap().hash, lock.hash);
        assert_eq!(PinLock::new("12a4", [0; 16]), Err(PinError::Shape));
        assert_eq!(PinLock::new("123", [0; 16]), Err(PinError::Shape));
        assert!(matches!(PinLock::from_json("{"), Err(PinError::Corrupt(_))));
    }
}
