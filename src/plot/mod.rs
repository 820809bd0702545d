//! Figures with plotters: the shipped font (assets/fonts, so plots look the same on every
//! machine and need no system font library), and the sizes and styles all figures share.

pub mod coalescence;
pub mod depth;
pub mod figure;
pub mod figures;
pub mod movie;
pub mod profile;
pub mod rod_angle;
pub mod slab;
pub mod slab_data;
pub mod slab_depth;
pub mod slab_movie;
pub mod slab_radial;
pub mod slab_section;
pub mod slab_top;
pub mod snapshot;
pub mod spacetime;

use std::sync::Once;

/// Font family name every figure uses.
pub const FONT: &str = "sans-serif";

/// Default figure size in pixels (PNG) and SVG user units.
pub const FIGURE_SIZE: (u32, u32) = (1200, 800);

static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the shipped font; call before drawing any text (cheap after the first call).
pub fn init_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [
            plotters::style::FontStyle::Normal,
            plotters::style::FontStyle::Bold,
            plotters::style::FontStyle::Italic,
            plotters::style::FontStyle::Oblique,
        ] {
            if plotters::style::register_font(FONT, style, FONT_BYTES).is_err() {
                panic!("the shipped font assets/fonts/DejaVuSans.ttf is not a valid font");
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// Text must render with the shipped font: a labelled chart changes pixels in the label area.
    #[test]
    fn shipped_font_draws_text() {
        init_fonts();
        let (w, h) = (200u32, 100u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.draw(&Text::new("Lc = 7.2", (10, 40), (FONT, 30).into_font().color(&BLACK))).unwrap();
            root.present().unwrap();
        }
        let dark = buf.chunks(3).filter(|p| p[0] < 128).count();
        assert!(dark > 100, "only {dark} dark pixels: the text was not drawn");
    }
}
