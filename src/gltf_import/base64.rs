//! Base64 decoding (RFC 4648, standard alphabet) for glTF `data:` URIs.

use crate::error::Result;

use super::io_error;

/// Value of one base64 digit, `None` for a character outside the alphabet.
fn digit(c: u8) -> Option<u32> {
    match c {
        b'A'..=b'Z' => Some(u32::from(c - b'A')),
        b'a'..=b'z' => Some(u32::from(c - b'a') + 26),
        b'0'..=b'9' => Some(u32::from(c - b'0') + 52),
        b'+' | b'-' => Some(62),
        b'/' | b'_' => Some(63),
        _ => None,
    }
}

/// Decodes base64 text. Padding (`=`) is optional, ASCII whitespace is skipped, the URL-safe
/// digits `-` and `_` are accepted; any other character is an error.
pub(crate) fn decode(text: &str) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let mut accumulator = 0u32;
    let mut bits = 0u32;
    let body = text.trim_end_matches(|c: char| c == '=' || c.is_ascii_whitespace());
    for (position, c) in body.bytes().enumerate() {
        if c.is_ascii_whitespace() {
            continue;
        }
        let value = digit(c).ok_or_else(|| {
            io_error(format!(
                "invalid base64 character {:?} at offset {position} of a data: URI",
                c as char
            ))
        })?;
        accumulator = (accumulator << 6) | value;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((accumulator >> bits) as u8);
            accumulator &= (1 << bits) - 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::decode;

    #[test]
    fn decodes_rfc4648_vectors() {
        let cases = [
            ("", ""),
            ("Zg==", "f"),
            ("Zm8=", "fo"),
            ("Zm9v", "foo"),
            ("Zm9vYg==", "foob"),
            ("Zm9vYmE=", "fooba"),
            ("Zm9vYmFy", "foobar"),
        ];
        for (encoded, plain) in cases {
            assert_eq!(decode(encoded).unwrap(), plain.as_bytes(), "{encoded}");
        }
    }

    #[test]
    fn decodes_every_byte_value() {
        // "AAECAwQF...": bytes 0..=5, then 250..=255 ("+vv8/f7/").
        assert_eq!(decode("AAECAwQF").unwrap(), vec![0, 1, 2, 3, 4, 5]);
        assert_eq!(
            decode("+vv8/f7/").unwrap(),
            vec![250, 251, 252, 253, 254, 255]
        );
    }

    #[test]
    fn rejects_foreign_characters() {
        let error = decode("Zm9v*g==").unwrap_err();
        assert!(error.message.contains("'*'"), "{}", error.message);
    }
}
