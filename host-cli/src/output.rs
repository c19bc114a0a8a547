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

pub use tailless_formats::atomic::write_atomic;
