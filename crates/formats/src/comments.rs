//! `# key = value` comment lines: what CSV-like files (a propeller map's diameter and
//! density, a discharge log's pack and gap charges) say beside their columns.

/// Every `# key = value` line for `key`, in order: its 1-based line number and the value's
/// text, trimmed.
pub fn directives<'a>(text: &'a str, key: &'a str) -> impl Iterator<Item = (usize, &'a str)> {
    text.lines().enumerate().filter_map(move |(i, l)| {
        let rest = l.trim().strip_prefix('#')?.trim().strip_prefix(key)?;
        Some((i + 1, rest.trim().strip_prefix('=')?.trim()))
    })
}

/// The first `# key = value` line whose key is a slip for one of `known` (near it but not
/// it): its line, the key as written and the key meant. Free comments are left alone; a
/// misspelt directive would otherwise be one silently, and the file read without it.
pub fn misspelt<'a>(text: &str, known: &[&'a str]) -> Option<(usize, String, &'a str)> {
    text.lines().enumerate().find_map(|(i, l)| {
        let (key, _) = l.trim().strip_prefix('#')?.split_once('=')?;
        let key = key.trim();
        if key.is_empty() || key.contains(char::is_whitespace) || known.contains(&key) {
            return None;
        }
        crate::keys::closest(key, known).map(|near| (i + 1, key.to_string(), near))
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_slip_in_a_directive_is_found_and_free_comments_are_not() {
        let text = "# Panasonic 18650PF, 25 C\n# source = lab\n# pakc = 4S2P\n";
        assert_eq!(
            super::misspelt(text, &["pack", "chamber_c"]),
            Some((3, "pakc".to_string(), "pack"))
        );
        assert_eq!(
            super::misspelt("# pack = 4S2P\n# note = x\n", &["pack"]),
            None
        );
    }
}
