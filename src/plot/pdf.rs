//! Every figure as PDF too: the SVG converted by `svg2pdf` (through `usvg`), vector graphics
//! with the text turned into outlines of a font that ships with the tool (DejaVu Sans,
//! `assets/fonts/`, its licence beside it), so a PDF needs no font on the machine that writes
//! it or the one that reads it.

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
    svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions::default(),
    )
    .map_err(|e| DrawError(format!("converting the SVG to PDF: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pdf_keeps_the_text_as_outlines_and_is_the_same_bytes_each_time() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100"><text x="10" y="50" font-family="sans-serif" font-size="20">sigma_S</text><line x1="0" y1="0" x2="200" y2="100" stroke="black"/></svg>"#;
        let a = pdf(svg).unwrap();
        assert!(a.starts_with(b"%PDF-"));
        assert_eq!(a, pdf(svg).unwrap());
        // Without the text the page holds less: the glyphs were drawn (as outlines).
        let bare = pdf(&svg.replace("sigma_S", "")).unwrap();
        assert!(
            a.len() > bare.len() + 200,
            "{} against {}",
            a.len(),
            bare.len()
        );
    }
}
