//! Every figure as PDF too: the SVG converted by `svg2pdf` (through `usvg`), vector graphics
//! with the text set in a font that ships with the tool (DejaVu Sans, `assets/fonts/`, its
//! licence beside it) and embedded in the PDF as a subset, so a PDF needs no font on the
//! machine that writes it or the one that reads it, and its text stays selectable.

use super::DrawError;

/// DejaVu Sans (Bitstream Vera licence: free to redistribute with its notice).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The PDF of an SVG drawing.
pub fn pdf(svg: &str) -> Result<Vec<u8>, DrawError> {
    use svg2pdf::usvg;
    let mut options = usvg::Options::default();
    {
        let db = options.fontdb_mut();
        db.load_font_data(FONT.to_vec());
        // Every generic family is the one font (the figures ask for sans-serif).
        db.set_sans_serif_family("DejaVu Sans");
        db.set_serif_family("DejaVu Sans");
        db.set_monospace_family("DejaVu Sans");
    }
    options.font_family = "DejaVu Sans".into();
    let tree = usvg::Tree::from_str(svg, &options)
        .map_err(|e| DrawError(format!("reading the SVG for its PDF: {e}")))?;
    let pdf = svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions::default(),
    )
    .map_err(|e| DrawError(format!("converting the SVG to PDF: {e}")))?;
    Ok(canonical(pdf))
}

/// The PDF with the entries of each resource dictionary in sorted order. svg2pdf writes
/// them (`/xo12 32 0 R`, one per line) in the order of a hash map, which differs from run to
/// run; the order means nothing to a reader, and sorting lines within their dictionary
/// keeps every byte offset, so the cross-reference table stays valid. Streams (binary) are
/// left as they are.
fn canonical(pdf: Vec<u8>) -> Vec<u8> {
    let mut out = Vec::with_capacity(pdf.len());
    let lines: Vec<&[u8]> = pdf.split_inclusive(|&b| b == b'\n').collect();
    let entry = |l: &[u8]| {
        let t = l.trim_ascii();
        t.first() == Some(&b'/') && t.ends_with(b" R") && !t.contains(&b'<')
    };
    let mut in_stream = false;
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i];
        let t = l.trim_ascii();
        if in_stream {
            out.extend_from_slice(l);
            in_stream = t != b"endstream";
            i += 1;
            continue;
        }
        out.extend_from_slice(l);
        i += 1;
        if t == b"stream" {
            in_stream = true;
            continue;
        }
        if t.ends_with(b"<<") {
            let start = i;
            while i < lines.len() && entry(lines[i]) {
                i += 1;
            }
            let closed = i < lines.len() && lines[i].trim_ascii() == b">>";
            let mut block: Vec<&[u8]> = lines[start..i].to_vec();
            if closed {
                block.sort();
            }
            for b in block {
                out.extend_from_slice(b);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pdf_embeds_its_font_for_the_text_and_is_the_same_bytes_each_time() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100"><text x="10" y="50" font-family="sans-serif" font-size="20">sigma_S</text><line x1="0" y1="0" x2="200" y2="100" stroke="black"/></svg>"#;
        let a = pdf(svg).unwrap();
        assert!(a.starts_with(b"%PDF-"));
        assert_eq!(a, pdf(svg).unwrap());
        // Many resources (a group per opacity): their dictionaries are written in hash-map
        // order unless sorted; from other threads (other hash seeds) the bytes are the same.
        let many: String = (0..24)
            .map(|i| {
                format!(
                    r#"<rect x="{i}" y="0" width="5" height="5" fill="red" fill-opacity="0.{}"/>"#,
                    i % 9 + 1
                )
            })
            .collect();
        let busy = svg.replace("</svg>", &format!("{many}</svg>"));
        let first = pdf(&busy).unwrap();
        for _ in 0..4 {
            let other = std::thread::spawn({
                let busy = busy.clone();
                move || pdf(&busy).unwrap()
            });
            assert_eq!(other.join().unwrap(), first);
        }
        // The text's font is embedded (a TrueType subset), not looked up on the reader's
        // machine; without text there is none.
        let has_font = |p: &[u8]| p.windows(10).any(|w| w == b"/FontFile2");
        assert!(has_font(&a));
        assert!(!has_font(&pdf(&svg.replace("sigma_S", "")).unwrap()));
    }
}
