//! The gallery of a published folder: `README.md` beside the figures, which a repository
//! browser renders: every figure (its SVG, which the browser draws, and links to its PDF
//! and data), its caption, and the tables (the claims, the out-of-sample readings).
//! Written by `publish` with the figures, from the same files, so it always shows the
//! folder's set.

/// How a gallery begins: a `README.md` that does not is someone's own and is not replaced.
pub const HEADING: &str = "# Figures of the `";

/// The file beside the figures that holds figure `f`'s caption (the claims table for
/// `claims`).
pub fn caption_file(f: &str) -> String {
    if f == crate::scene::CLAIMS {
        "claims.md".to_string()
    } else {
        format!("{f}.md")
    }
}

/// The gallery's Markdown. `description`: the profile's (none when empty); `figures`: the
/// published figures in drawing order (the tables, `crate::scene::TABLES`, among them);
/// `caption`: the text of a figure's `caption_file`, None where the folder has none.
pub fn gallery(
    profile: &str,
    description: &str,
    figures: &[String],
    caption: &dyn Fn(&str) -> Option<String>,
) -> String {
    let mut s = format!("{HEADING}{profile}` profile\n\n");
    if !description.is_empty() {
        s.push_str(&format!("{description}\n\n"));
    }
    s.push_str(
        "Written by `mikado run` with the figures (do not edit: the next run replaces it). \
         Each figure's numbers are in its CSV beside it, its caption in its `.md`, and \
         `audit.toml` lists the seeds, parameters and hashes to recompute and check every \
         file (`mikado audit`).\n\n",
    );
    // In drawing order, whatever order the runs that published them came in.
    let names = crate::scene::names();
    let tables = crate::scene::TABLES;
    let mut drawn: Vec<&String> = figures
        .iter()
        .filter(|f| !tables.contains(&f.as_str()))
        .collect();
    drawn.sort_by_key(|f| names.iter().position(|n| n == f));
    for f in drawn {
        s.push_str(&format!(
            "## {f}\n\n![{f}]({f}.svg)\n\n[SVG]({f}.svg) · [PDF]({f}.pdf) · [data]({f}.csv) · [caption]({f}.md)\n\n"
        ));
        if let Some(c) = caption(f) {
            s.push_str(c.trim_end());
            s.push_str("\n\n");
        }
    }
    for table in tables {
        if !figures.iter().any(|f| f == table) {
            continue;
        }
        if let Some(c) = caption(table) {
            // A table's own heading becomes a section of the gallery.
            let body = c
                .trim_start()
                .strip_prefix("# ")
                .map_or(c.as_str(), |rest| rest);
            s.push_str("## ");
            s.push_str(body.trim_end());
            s.push('\n');
        }
    }
    s
}
