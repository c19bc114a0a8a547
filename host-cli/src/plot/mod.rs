//! Charts (the shared [`tailless_chart`], which the browser page draws with too), the
//! planform drawings, and the report pages' head.

pub mod drawing;

use tailless_chart::esc;

/// The opening of a static report page (the design study's and the robustness study's):
/// its title, `max_width_px` wide, one style for the tables and images, then `css`.
pub(crate) fn page_head(title: &str, max_width_px: u32, css: &str) -> String {
    format!(
        r#"<!doctype html><html><head><meta charset="utf-8"><title>{}</title>
<style>body{{font-family:Helvetica,Arial,sans-serif;max-width:{max_width_px}px;margin:24px auto;padding:0 16px;color:#222}}
table{{border-collapse:collapse;margin:8px 0 20px}}td,th{{border:1px solid #ccc;padding:4px 10px;text-align:right}}
th{{background:#f2f5f9}}td:first-child,th:first-child{{text-align:left}}img{{max-width:100%;border:1px solid #ddd}}{css}</style></head><body>
"#,
        esc(title)
    )
}
