//! What a command produces: one JSON object for machines and text for people.

use anyhow::Result;
use std::io::Write;

#[derive(Debug)]
pub struct Output {
    pub json: serde_json::Value,
    pub text: String,
}

impl Output {
    pub fn print(&self, json: bool) -> Result<()> {
        let mut out = std::io::stdout().lock();
        if json {
            serde_json::to_writer(&mut out, &self.json)?;
            writeln!(out)?;
        } else {
            write!(out, "{}", self.text)?;
        }
        Ok(())
    }
}

/// An error as the CLI prints it: its chain of reasons, each said once (a context that
/// repeats its cause's words, or a cause already inside its context, is dropped), and the
/// core's long decimals (`0.7156899 V`) to four significant figures.
pub fn error_text(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for reason in e.chain().map(|r| r.to_string()) {
        if out.contains(reason.trim()) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&reason);
    }
    tidy_numbers(&out)
}

/// Decimals with more than five significant digits, standing alone (not in a path, a
/// version or a name), to four.
pub fn tidy_numbers(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = String::with_capacity(s.len());
    let mut i = 0;
    while i < b.len() {
        // A number starts after a space or punctuation, or after a sign that does.
        let starts = b[i].is_ascii_digit()
            && match i.checked_sub(1).map(|k| b[k]) {
                None => true,
                Some(b'-') => i < 2 || !b[i - 2].is_ascii_alphanumeric(),
                Some(p) => !(p.is_ascii_alphanumeric() || b"._/\\".contains(&p)),
            };
        if !starts {
            let ch = s[i..].chars().next().unwrap_or(' ');
            out.push(ch);
            i += ch.len_utf8();
            continue;
        }
        let mut j = i;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        let mut dots = 0;
        while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
            dots += usize::from(b[j] == b'.');
            j += 1;
        }
        let token = &s[i..j];
        let next_ok = j >= b.len() || !(b[j] == b'_' || b[j] == b'/' || b[j].is_ascii_digit());
        let significant = token.trim_start_matches(['0', '.']).replace('.', "").len();
        match token.parse::<f64>() {
            Ok(v) if dots == 1 && next_ok && significant > 5 => {
                out.push_str(&tailless_flight::flown::sig(v))
            }
            _ => out.push_str(token),
        }
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_decimals_are_rounded_and_names_left_alone() {
        assert_eq!(
            tidy_numbers("the cells would sag to 0.7156899 V, below their cutoff 2.75 V"),
            "the cells would sag to 0.7157 V, below their cutoff 2.75 V"
        );
        assert_eq!(
            tidy_numbers("X = -0.03881234 in [0.05, 1.3]"),
            "X = -0.03881 in [0.05, 1.3]"
        );
        assert_eq!(
            tidy_numbers("/tmp/a1.234567/b v0.9.12 pan18650.123456x 1.2345678.9"),
            "/tmp/a1.234567/b v0.9.12 pan18650.123456x 1.2345678.9"
        );
        assert_eq!(tidy_numbers("16697.4321 s"), "16697 s");
    }

    #[test]
    fn a_reason_is_said_once() {
        let e = anyhow::anyhow!("No such file or directory (os error 2)")
            .context("cannot read log.csv: No such file or directory (os error 2)");
        assert_eq!(
            error_text(&e),
            "cannot read log.csv: No such file or directory (os error 2)"
        );
        let e = anyhow::anyhow!("bad value").context("drive file d.toml");
        assert_eq!(error_text(&e), "drive file d.toml: bad value");
    }
}
