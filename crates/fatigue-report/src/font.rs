//! The one typeface every figure uses, compiled into the binary so a bare machine (no
//! fontconfig, no system fonts) draws the same glyphs as a desktop.

use crate::error::ReportError;
use plotters::style::FontStyle;
use std::sync::OnceLock;

/// DejaVu Sans (Bitstream Vera licence, see fonts/LICENSE-DejaVu.txt).
static DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The family name figures ask for. SVG viewers substitute their own sans-serif for it;
/// PNGs are rasterized with the embedded face.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers the embedded face with plotters once per process.
pub(crate) fn ensure_registered() -> Result<(), ReportError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok()
            && plotters::style::register_font(FAMILY, FontStyle::Bold, DEJAVU_SANS).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(ReportError::Font)
    }
}
