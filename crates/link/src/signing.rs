//! MAVLink 2 message signing (`--signing-key FILE`), with the `mavlink`
//! crate's SHA-256 signatures and timestamps: every frame the link sends is
//! signed; a frame that arrives signed with another key (or replayed: an
//! old timestamp) is refused, and so is an unsigned one when signing is
//! required (`--require-signing`). Refused frames are counted
//! ([`crate::Counters::unsigned_refused`]), never acted on.
//!
//! The key file holds the 32-byte secret as the ground stations share it:
//! 64 hexadecimal digits, or a passphrase, whose SHA-256 is the key (as
//! MAVProxy's `signing setup PASSPHRASE` and QGroundControl derive it).

use mavlink::{SigningConfig, SigningData};
use sha2::{Digest, Sha256};

/// The most a key file may hold (a passphrase of a line).
pub const MAX_KEY_FILE_BYTES: usize = 4096;

/// A key file that gives no key.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    #[error("empty: expected 64 hexadecimal digits or a passphrase")]
    Empty,
    #[error("{0} bytes: expected at most {MAX_KEY_FILE_BYTES} (64 hexadecimal digits or a passphrase)")]
    TooLong(usize),
    #[error("not text: expected 64 hexadecimal digits or a passphrase")]
    NotText,
}

/// The secret key a key file's bytes give: 64 hex digits as they are, any
/// other text (its first line, without the line end) through SHA-256.
pub fn key_from_file(bytes: &[u8]) -> Result<[u8; 32], KeyError> {
    if bytes.len() > MAX_KEY_FILE_BYTES {
        return Err(KeyError::TooLong(bytes.len()));
    }
    let text = std::str::from_utf8(bytes).map_err(|_| KeyError::NotText)?;
    let line = text.lines().next().unwrap_or("").trim_end_matches('\r');
    if line.trim().is_empty() {
        return Err(KeyError::Empty);
    }
    let hex = line.trim();
    if hex.len() == 64 && hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        let mut key = [0u8; 32];
        for (i, k) in key.iter_mut().enumerate() {
            // Two ASCII hex digits always parse.
            *k = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap_or_default();
        }
        return Ok(key);
    }
    Ok(Sha256::digest(line.as_bytes()).into())
}

/// How a link signs and checks.
pub struct Signing {
    data: SigningData,
    require: bool,
}

impl std::fmt::Debug for Signing {
    // The key is not shown.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Signing")
            .field("require", &self.require)
            .finish_non_exhaustive()
    }
}

impl Signing {
    /// Signs with `key` on link id 0; refuses unsigned frames when `require`.
    pub fn new(key: [u8; 32], require: bool) -> Signing {
        Signing {
            data: SigningData::from_config(SigningConfig::new(key, 0, true, !require)),
            require,
        }
    }

    /// Whether unsigned frames are refused.
    pub fn required(&self) -> bool {
        self.require
    }

    /// The crate's signing state (timestamps per stream).
    pub(crate) fn data(&self) -> &SigningData {
        &self.data
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_from_hex_and_from_a_passphrase() {
        let hex = "00112233445566778899aabbccddeeff00112233445566778899AABBCCDDEEFF\n";
        let k = key_from_file(hex.as_bytes()).expect("hex");
        assert_eq!(k[0], 0x00);
        assert_eq!(k[1], 0x11);
        assert_eq!(k[31], 0xff);
        // MAVProxy's `signing setup secret`: hashlib.sha256(b"secret").
        let p = key_from_file(b"secret\n").expect("passphrase");
        assert_eq!(p[..4], [0x2b, 0xb8, 0x0d, 0x53]);
        assert_eq!(key_from_file(b"\n"), Err(KeyError::Empty));
        assert_eq!(key_from_file(&[0xff, 0xfe]), Err(KeyError::NotText));
        assert!(matches!(key_from_file(&[b'a'; 5000]), Err(KeyError::TooLong(5000))));
    }
}
