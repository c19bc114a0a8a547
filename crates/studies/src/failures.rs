//! A study's failed cases, counted together where their reasons differ only in their
//! numbers (explore, robustness, drive check).

/// Failed cases of a study counted together where their reasons differ only in their
/// numbers, each group shown in its first case's own words.
#[derive(Debug, Clone)]
pub struct FailureGroup {
    /// The stage it failed at (explore's), empty where there is one.
    pub stage: String,
    /// The first case's reason, as it was said.
    pub example: String,
    /// The cases, by index, in order.
    pub cases: Vec<usize>,
}

impl FailureGroup {
    /// "12 cases (3, 17, 40, …), e.g. case 3: <reason>".
    pub fn line(&self) -> String {
        let shown: Vec<String> = self.cases.iter().take(5).map(usize::to_string).collect();
        let more = if self.cases.len() > 5 { ", …" } else { "" };
        let n = self.cases.len();
        let plural = if n == 1 { "case" } else { "cases" };
        format!(
            "{n} {plural} ({}{more}), e.g. case {}: {}",
            shown.join(", "),
            self.cases.first().copied().unwrap_or(0),
            self.example
        )
    }

    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "stage": self.stage,
            "reason": self.example,
            "cases": self.cases.len(),
            "case_indices": self.cases,
        })
    }
}

/// `(case, stage, reason)` of each failed case, grouped.
pub fn group_failures<'a>(
    failed: impl Iterator<Item = (usize, &'a str, &'a str)>,
) -> Vec<FailureGroup> {
    let mut groups: Vec<(String, FailureGroup)> = vec![];
    for (case, stage, reason) in failed {
        let key = format!("{stage}\u{0}{}", failure_pattern(reason));
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, g)) => g.cases.push(case),
            None => groups.push((
                key,
                FailureGroup {
                    stage: stage.to_string(),
                    example: reason.to_string(),
                    cases: vec![case],
                },
            )),
        }
    }
    groups.into_iter().map(|(_, g)| g).collect()
}

/// A failure's reason with its numbers taken out (each run of digits one `#`), so that
/// like failures of a study's cases count together; a key only, never shown.
fn failure_pattern(reason: &str) -> String {
    let mut key = String::new();
    for ch in reason.chars() {
        let digit = ch.is_ascii_digit() || ch == '.' || ch == '-' || ch == 'e';
        match (digit, key.ends_with('#')) {
            (true, true) => {}
            (true, false) if ch.is_ascii_digit() => key.push('#'),
            (true, false) => key.push(ch),
            (false, _) => key.push(ch),
        }
    }
    key
}
