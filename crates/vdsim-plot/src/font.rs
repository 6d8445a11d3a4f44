//! The embedded font: DejaVu Sans (Bitstream Vera licence, see
//! `fonts/LICENSE-DejaVu.txt`), so figures never depend on the fonts installed
//! on the machine or the viewer's.
//!
//! The file is a subset of DejaVu Sans 2.37 (81 kB instead of 760 kB): Basic
//! Latin, Latin-1 and Latin Extended-A, Greek, general punctuation,
//! super- and subscripts, arrows, mathematical operators and geometric
//! shapes, without hinting, made with fontTools:
//!
//! ```text
//! pyftsubset DejaVuSans.ttf --no-hinting --desubroutinize --layout-features=kern \
//!   --unicodes="U+0020-007E,U+00A0-017F,U+0391-03A9,U+03B1-03C9,U+03D1,U+03D5,U+2010-2027,\
//!   U+2030-203A,U+2070-209F,U+2190-2199,U+2200-22FF,U+25A0-25CF"
//! ```
//!
//! PNG figures are rasterised with it (plotters and ab_glyph); SVG figures
//! carry it inside, as an `@font-face` rule whose source is the font's data
//! ([`embed_in_svg`]), so the text stays text and looks the same in every
//! viewer.

use crate::PlotError;
use std::sync::OnceLock;

/// Font family name the figures use, registered to the embedded font and
/// declared by the `@font-face` of every SVG figure.
pub const FONT: &str = "DejaVu Sans";

static DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans-subset.ttf");
static REGISTERED: OnceLock<bool> = OnceLock::new();
static FACE_RULE: OnceLock<String> = OnceLock::new();

/// Registers the embedded font with plotters (once per process).
pub fn ensure_font() -> Result<(), PlotError> {
    let ok = *REGISTERED
        .get_or_init(|| plotters::style::register_font(FONT, plotters::style::FontStyle::Normal, DEJAVU_SANS).is_ok());
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// The `<style>` element that declares [`FONT`] with the embedded font's data
/// (base64 in a `data:` URL).
fn face_rule() -> &'static str {
    FACE_RULE.get_or_init(|| {
        use base64::Engine;
        let data = base64::engine::general_purpose::STANDARD.encode(DEJAVU_SANS);
        format!(
            "<defs><style type=\"text/css\">@font-face {{ font-family: \"{FONT}\"; font-style: normal; \
             font-weight: normal; src: url(data:font/ttf;base64,{data}) format(\"truetype\"); }}</style></defs>"
        )
    })
}

/// `svg` (a document plotters wrote) with the embedded font declared right
/// after the opening `<svg ...>` tag, so that its `font-family="DejaVu Sans"`
/// text draws with the font inside the file. A document without an `<svg`
/// tag is returned as it is.
pub fn embed_in_svg(svg: String) -> String {
    let Some(open) = svg.find("<svg") else { return svg };
    let Some(end) = svg[open..].find('>').map(|e| open + e + 1) else { return svg };
    let rule = face_rule();
    let mut out = String::with_capacity(svg.len() + rule.len() + 1);
    out.push_str(&svg[..end]);
    out.push('\n');
    out.push_str(rule);
    out.push_str(&svg[end..]);
    out
}

/// `svg` without the `@font-face` rule [`embed_in_svg`] put in: for an SVG
/// inlined in a page whose other SVG (or style) already declares the font.
pub fn without_embedded_font(svg: &str) -> String {
    svg.replacen(&format!("\n{}", face_rule()), "", 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_font_rule_goes_in_once_and_comes_out_again() {
        let plain =
            "<svg width=\"10\" height=\"10\">\n<text font-family=\"DejaVu Sans\">x</text>\n</svg>\n".to_string();
        let with = embed_in_svg(plain.clone());
        assert_eq!(with.matches("@font-face").count(), 1);
        assert!(with.find("@font-face").unwrap() < with.find("<text").unwrap());
        assert_eq!(without_embedded_font(&with), plain);
    }

    #[test]
    fn the_embedded_font_covers_the_figures_characters() {
        use ab_glyph::{Font, FontRef};
        let font = FontRef::try_from_slice(DEJAVU_SANS).expect("a TrueType font");
        for c in " AZaz09[]()/^_.,:;=+-*%<>'\"°²αβδκλμψωσΔ±≤≥·–—×√".chars() {
            assert_ne!(font.glyph_id(c).0, 0, "the font lacks {c:?}");
        }
    }
}
