//! What every figure shares: the font, the agents' colours, axis ranges, switching lines.

use plotters::coord::CoordTranslate;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// Registers the embedded DejaVu Sans as `sans-serif` (no system font is needed).
pub fn register_fonts() {
    // registering twice is harmless; an error would only mean the font is already there
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
}

/// The colour of agent k (as in the Rerun recording).
pub fn agent_color(k: usize) -> RGBColor {
    let [r, g, b] = cohort::visual::agent_color(k);
    RGBColor(r, g, b)
}

/// A padded range holding every finite value (and 0 if `with_zero`).
pub fn range_of<'a>(values: impl IntoIterator<Item = &'a f64>, with_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    if with_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
    (lo - pad, hi + pad)
}

/// A decade range for a log axis holding the finite positive values, at most `decades` deep.
pub fn log_range<'a>(values: impl IntoIterator<Item = &'a f64>, decades: f64) -> (f64, f64) {
    let hi = values.into_iter().filter(|v| v.is_finite() && **v > 0.0).fold(0.0f64, |m, v| m.max(*v));
    let top = if hi > 0.0 { 10f64.powf(hi.log10().ceil()) } else { 1.0 };
    (top / 10f64.powf(decades), top)
}

/// Text style of captions and labels.
pub fn caption() -> TextStyle<'static> {
    ("sans-serif", 22).into_font().into()
}

/// Draws the switching times as dashed grey verticals.
pub fn draw_switches<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, impl Ranged<ValueType = f64>>>,
    switches: &[f64],
    y: (f64, f64),
) -> Result<(), String> {
    for &s in switches {
        chart
            .draw_series(DashedLineSeries::new(vec![(s, y.0), (s, y.1)], 8, 5, RGBColor(80, 80, 80).stroke_width(2)))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Draws the chart's series labels in a framed box: the legend of every figure.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}
