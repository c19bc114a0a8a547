//! The golden vectors computed inside a wasm32 module. Two plain exports, no bindings
//! generator: `golden_len()` is the length of the rendered text and `golden_byte(i)` its
//! i-th byte, so `tests/wasm/golden.mjs` can print it under node for CI to diff against
//! `tests/golden/core-f32.txt`.

use std::sync::OnceLock;

fn text() -> &'static [u8] {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| {
        let mut s = String::new();
        if tailless_tests::render(&mut s).is_err() {
            s.clear();
        }
        s
    })
    .as_bytes()
}

/// Bytes in the rendered golden text.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub extern "C" fn golden_len() -> usize {
    text().len()
}

/// Byte `i` of the rendered golden text (0 past its end).
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub extern "C" fn golden_byte(i: usize) -> u8 {
    text().get(i).copied().unwrap_or(0)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_exports_spell_the_host_rendering() {
        let bytes: Vec<u8> = (0..super::golden_len())
            .map(|i| super::golden_byte(i))
            .collect();
        let mut host = String::new();
        tailless_tests::render(&mut host).unwrap();
        assert_eq!(String::from_utf8(bytes).unwrap(), host);
        assert_eq!(super::golden_byte(usize::MAX), 0);
    }
}
