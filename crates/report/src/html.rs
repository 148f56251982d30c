//! `report.html`: a report's Markdown as one self-contained HTML page that
//! any browser opens offline — the same sections and tables, every figure
//! inline (its file as a data URI), links to the run folder's other files
//! (tables as CSV, the SVG of each figure) kept relative.
//!
//! Once the page has loaded, a short script counts the figures that did
//! not decode and writes the count into the page (`data-broken-images` of
//! `<body>`), so that a browser test can tell a page with a missing figure
//! from a good one.

use anyhow::{Context, Result, bail};
use base64::Engine as _;
use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd, html};
use std::path::{Path, PathBuf};

/// Write `report.html` beside the Markdown file `markdown`, its figures
/// read from the folder of `markdown`. Returns its path.
pub fn write(markdown: &Path) -> Result<PathBuf> {
    let text = std::fs::read_to_string(markdown)
        .with_context(|| format!("reading {}", markdown.display()))?;
    let base = markdown.parent().unwrap_or(Path::new("."));
    let page = render(&text, base)?;
    let out = markdown.with_extension("html");
    run_folder::write_atomic(&out, page.as_bytes())?;
    Ok(out)
}

/// The page of the Markdown `text`, whose relative image paths are read
/// from `base`. A figure the Markdown names and `base` lacks is an error
/// naming it: the page would show a hole.
pub fn render(text: &str, base: &Path) -> Result<String> {
    let options = Options::ENABLE_TABLES | Options::ENABLE_STRIKETHROUGH;
    let mut events: Vec<Event<'_>> = Vec::new();
    let mut image: Option<(String, String)> = None;
    for event in Parser::new_ext(text, options) {
        match (&mut image, event) {
            (None, Event::Start(Tag::Image { dest_url, .. })) => {
                image = Some((dest_url.to_string(), String::new()));
            }
            (Some((_, alt)), Event::Text(t) | Event::Code(t)) => alt.push_str(&t),
            (Some(_), Event::End(TagEnd::Image)) => {
                let (src, alt) = image.take().expect("an image is open");
                let data = inline(&src, base)?;
                events.push(Event::InlineHtml(
                    format!("<img src=\"{data}\" alt=\"{}\">", escape(&alt)).into(),
                ));
            }
            (Some(_), _) => {}
            (None, e) => events.push(e),
        }
    }
    let mut body = String::new();
    html::push_html(&mut body, events.into_iter());
    let title = text
        .lines()
        .find_map(|l| l.strip_prefix("# "))
        .unwrap_or("noncoax report");
    Ok(format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
body {{ font-family: sans-serif; max-width: 70em; margin: 2em auto; padding: 0 1em; line-height: 1.45; color: #222; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }}
th {{ background: #f3f3f3; }}
img {{ max-width: 100%; height: auto; display: block; margin: 1em 0; }}
code {{ background: #f5f5f5; padding: 0 0.2em; }}
pre {{ background: #f5f5f5; padding: 0.6em; overflow-x: auto; }}
</style>
</head>
<body>
{body}<script>
window.addEventListener("load", function () {{
  var broken = 0;
  for (var i = 0; i < document.images.length; i++) {{
    var img = document.images[i];
    if (!img.complete || img.naturalWidth === 0) broken++;
  }}
  document.body.setAttribute("data-images", document.images.length);
  document.body.setAttribute("data-broken-images", broken);
}});
</script>
</body>
</html>
"#,
        title = escape(title)
    ))
}

/// The data URI of the image file `src` (relative to `base`), or `src`
/// itself where it is already a URI.
fn inline(src: &str, base: &Path) -> Result<String> {
    if src.starts_with("data:") || src.contains("://") {
        return Ok(src.to_owned());
    }
    let path = base.join(src);
    let mime = match path.extension().and_then(|e| e.to_str()) {
        Some("png") => "image/png",
        Some("svg") => "image/svg+xml",
        Some("jpg" | "jpeg") => "image/jpeg",
        _ => bail!(
            "{}: a figure of the report is not PNG, SVG or JPEG",
            path.display()
        ),
    };
    let bytes = std::fs::read(&path)
        .with_context(|| format!("reading the figure {} of the report", path.display()))?;
    Ok(format!(
        "data:{mime};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    ))
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_are_inline_and_tables_are_tables() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("figures")).unwrap();
        std::fs::write(
            dir.path().join("figures/a.svg"),
            "<svg xmlns=\"http://www.w3.org/2000/svg\"/>",
        )
        .unwrap();
        let md = "# Report of run `x`\n\n![K1 \"against\" η](figures/a.svg)\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n[CSV](tables/t.csv)\n";
        let page = render(md, dir.path()).unwrap();
        assert!(page.contains("<title>Report of run `x`</title>"), "{page}");
        assert!(page.contains("<img src=\"data:image/svg+xml;base64,"));
        assert!(page.contains("alt=\"K1 &quot;against&quot; η\""));
        assert!(page.contains("<table>") && page.contains("<td>2</td>"));
        assert!(page.contains("href=\"tables/t.csv\""));
        // A figure the Markdown names and the folder lacks is an error.
        let err = render("![gone](figures/b.png)", dir.path()).unwrap_err();
        assert!(format!("{err:#}").contains("figures/b.png"), "{err:#}");
    }
}
