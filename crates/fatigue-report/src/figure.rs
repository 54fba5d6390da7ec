//! A figure as data (stacked panels sharing one time axis) and its drawing, the same code
//! for the PNG and the SVG so the two never disagree.

use crate::error::ReportError;
use crate::font::FAMILY;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Colours, chosen to stay distinct for the common colour-vision deficiencies (Tableau 10).
pub mod palette {
    use plotters::style::RGBColor;
    pub const SIGNAL: RGBColor = RGBColor(31, 119, 180);
    pub const R_PEAK: RGBColor = RGBColor(214, 39, 40);
    pub const PULSE: RGBColor = RGBColor(255, 127, 14);
    pub const BREATH: RGBColor = RGBColor(44, 160, 44);
    pub const PER_EVENT: RGBColor = RGBColor(127, 127, 127);
    pub const EXERCISE: RGBColor = RGBColor(148, 103, 189);
    pub const MOCAP: RGBColor = RGBColor(140, 86, 75);
    pub const TAG: RGBColor = RGBColor(188, 189, 34);
}

/// Pixel size of the drawing, shared by every figure of a report.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    pub width_px: u32,
    pub panel_height_px: u32,
}

impl Layout {
    /// Title line plus the key line above the panels.
    const HEADER_PX: u32 = 74;
    /// Room left of the plotting area for tick labels and the rotated unit label.
    const Y_LABEL_AREA_PX: u32 = 100;
    const RIGHT_MARGIN_PX: u32 = 28;

    /// How many pixel columns the plotting area has: the envelope resolution.
    pub fn plot_columns(&self) -> usize {
        self.width_px
            .saturating_sub(Self::Y_LABEL_AREA_PX + Self::RIGHT_MARGIN_PX + 10)
            .max(50) as usize
    }

    pub fn size_of(&self, figure: &Figure) -> (u32, u32) {
        (
            self.width_px,
            Self::HEADER_PX + self.panel_height_px * figure.panels.len() as u32,
        )
    }
}

#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem ("raw_channels" -> raw_channels.png, raw_channels.svg).
    pub name: &'static str,
    pub title: String,
    pub x_label: String,
    pub x_range: (f64, f64),
    pub panels: Vec<Panel>,
    /// Vertical lines through every panel (exercise start and end, mocap start).
    pub events: Vec<EventLine>,
    /// What each colour means, drawn once under the title.
    pub key: Vec<KeyEntry>,
}

#[derive(Debug, Clone)]
pub struct Panel {
    pub caption: String,
    /// The quantity and its unit, "skin conductance (µS)".
    pub y_label: String,
    pub traces: Vec<Trace>,
    pub markers: Vec<Markers>,
    /// A range the quantity is defined on (0..1 weights), kept even when the data spans less.
    pub fixed_y: Option<(f64, f64)>,
    /// Shown in the middle of a panel with nothing to draw.
    pub empty_note: String,
}

/// A curve, already reduced to polylines for the plot's pixel width.
#[derive(Debug, Clone)]
pub struct Trace {
    pub lines: Vec<Vec<(f64, f64)>>,
    pub color: RGBColor,
    pub width_px: u32,
}

/// Discrete events at (time, value): R peaks, pulse peaks, breath onsets, per-beat rates.
#[derive(Debug, Clone)]
pub struct Markers {
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    /// Drawn over the traces (events on a signal) or under them (scatter behind a curve).
    pub over_traces: bool,
}

impl Markers {
    /// Dots small enough that thousands of them over a long capture stay apart.
    fn radius(&self, x_range: (f64, f64), columns: usize) -> u32 {
        let shown = self
            .points
            .iter()
            .filter(|(t, _)| *t >= x_range.0 && *t <= x_range.1)
            .count();
        let per_column = shown as f64 / columns.max(1) as f64;
        if per_column > 1.0 {
            1
        } else if per_column > 0.15 {
            2
        } else {
            3
        }
    }
}

#[derive(Debug, Clone)]
pub struct EventLine {
    pub time_s: f64,
    pub color: RGBColor,
    /// Dashed and bold for the protocol's main moments, thin and solid for plain tags.
    pub dashed: bool,
}

#[derive(Debug, Clone)]
pub struct KeyEntry {
    pub label: String,
    pub color: RGBColor,
    pub glyph: Glyph,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Glyph {
    Line,
    ThinLine,
    DashedLine,
    Dot,
}

impl Panel {
    pub fn new(caption: impl Into<String>, y_label: impl Into<String>) -> Panel {
        Panel {
            caption: caption.into(),
            y_label: y_label.into(),
            traces: Vec::new(),
            markers: Vec::new(),
            fixed_y: None,
            empty_note: "no data in this span".into(),
        }
    }

    /// The value range to show: the data's (or the fixed range widened to hold the data),
    /// padded so no line touches the frame.
    fn y_range(&self) -> (f64, f64) {
        let data = crate::envelope::value_range(
            self.traces
                .iter()
                .flat_map(|t| t.lines.iter().flatten())
                .chain(self.markers.iter().flat_map(|m| m.points.iter())),
        );
        let (lo, hi) = match (self.fixed_y, data) {
            (Some((a, b)), Some((lo, hi))) => (a.min(lo), b.max(hi)),
            (Some(fixed), None) => fixed,
            (None, Some(range)) => range,
            (None, None) => (0.0, 1.0),
        };
        let span = hi - lo;
        if span > 0.0 {
            (lo - 0.06 * span, hi + 0.06 * span)
        } else {
            let half = (lo.abs() * 0.1).max(1e-3);
            (lo - half, hi + half)
        }
    }

    fn is_empty(&self) -> bool {
        self.traces.iter().all(|t| t.lines.is_empty())
            && self.markers.iter().all(|m| m.points.is_empty())
    }
}

/// Tick labels with as many decimals as the tick spacing needs, and no more.
fn tick_label(value: f64, span: f64) -> String {
    // Half the expected tick spacing: ticks fall on multiples of 1, 2, 2.5 or 5.
    let resolution = span / 12.0;
    let decimals = if resolution > 0.0 && resolution.is_finite() {
        (-resolution.log10()).ceil().clamp(0.0, 6.0) as usize
    } else {
        0
    };
    let text = format!("{value:.decimals$}");
    // "-0.0" reads as a different number from "0.0".
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

pub fn render_png(figure: &Figure, layout: &Layout) -> Result<Vec<u8>, ReportError> {
    let (width, height) = layout.size_of(figure);
    let mut pixels = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        draw(figure, layout, &root).map_err(|e| ReportError::draw(figure.name, e))?;
        root.present()
            .map_err(|e| ReportError::draw(figure.name, e))?;
    }
    let mut png = Vec::new();
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&pixels, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|e| ReportError::draw(figure.name, e))?;
    Ok(png)
}

pub fn render_svg(figure: &Figure, layout: &Layout) -> Result<String, ReportError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, layout.size_of(figure)).into_drawing_area();
        draw(figure, layout, &root).map_err(|e| ReportError::draw(figure.name, e))?;
        root.present()
            .map_err(|e| ReportError::draw(figure.name, e))?;
    }
    Ok(svg)
}

#[derive(Clone, Copy, PartialEq)]
enum Layer {
    MarkersUnder,
    Traces,
    MarkersOver,
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(
    figure: &Figure,
    layout: &Layout,
    root: &DrawingArea<DB, Shift>,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (header, body) = root.split_vertically(Layout::HEADER_PX);
    draw_header(figure, &header)?;
    if figure.panels.is_empty() {
        return Ok(());
    }
    let areas = body.split_evenly((figure.panels.len(), 1));
    for (panel, area) in figure.panels.iter().zip(&areas) {
        draw_panel(figure, panel, layout, area)?;
    }
    Ok(())
}

fn draw_header<DB: DrawingBackend>(
    figure: &Figure,
    header: &DrawingArea<DB, Shift>,
) -> DrawResult<DB> {
    header.draw_text(
        &figure.title,
        &(FAMILY, 26).into_font().color(&BLACK),
        (16, 8),
    )?;
    let style = (FAMILY, 16).into_font().color(&BLACK);
    let (mut x, y) = (18i32, 50i32);
    for entry in &figure.key {
        let stroke = entry.color.stroke_width(3);
        match entry.glyph {
            Glyph::Line => header.draw(&PathElement::new(vec![(x, y), (x + 28, y)], stroke))?,
            Glyph::ThinLine => header.draw(&PathElement::new(
                vec![(x, y), (x + 28, y)],
                entry.color.stroke_width(1),
            ))?,
            Glyph::DashedLine => {
                header.draw(&PathElement::new(vec![(x, y), (x + 10, y)], stroke))?;
                header.draw(&PathElement::new(vec![(x + 18, y), (x + 28, y)], stroke))?;
            }
            Glyph::Dot => header.draw(&Circle::new((x + 14, y), 5, entry.color.filled()))?,
        }
        x += 36;
        header.draw_text(
            &entry.label,
            &style.pos(Pos::new(HPos::Left, VPos::Center)),
            (x, y),
        )?;
        let (w, _) = header.estimate_text_size(&entry.label, &style)?;
        x += w as i32 + 30;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    figure: &Figure,
    panel: &Panel,
    layout: &Layout,
    area: &DrawingArea<DB, Shift>,
) -> DrawResult<DB> {
    let (x0, x1) = figure.x_range;
    // A capture of one sample still gets a readable (if empty) second of axis.
    let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
    let (y0, y1) = panel.y_range();
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, (FAMILY, 18))
        .margin_left(10)
        .margin_right(Layout::RIGHT_MARGIN_PX)
        .margin_top(2)
        .margin_bottom(6)
        .x_label_area_size(46)
        .y_label_area_size(Layout::Y_LABEL_AREA_PX)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let (x_span, y_span) = (x1 - x0, y1 - y0);
    let x_format = move |v: &f64| tick_label(*v, x_span);
    let y_format = move |v: &f64| tick_label(*v, y_span);
    chart
        .configure_mesh()
        .x_desc(figure.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_labels(14)
        .y_labels(if layout.panel_height_px >= 200 { 8 } else { 5 })
        .x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(RGBColor(245, 245, 245))
        .draw()?;
    for event in figure
        .events
        .iter()
        .filter(|e| e.time_s >= x0 && e.time_s <= x1)
    {
        let line = [(event.time_s, y0), (event.time_s, y1)];
        if event.dashed {
            chart.draw_series(DashedLineSeries::new(
                line,
                9,
                6,
                event.color.stroke_width(2),
            ))?;
        } else {
            chart.draw_series(LineSeries::new(line, event.color.stroke_width(1)))?;
        }
    }
    // Scatter behind the curves, then the curves, then the events detected on them.
    let columns = layout.plot_columns();
    for layer in [Layer::MarkersUnder, Layer::Traces, Layer::MarkersOver] {
        if layer == Layer::Traces {
            for trace in &panel.traces {
                for line in &trace.lines {
                    chart.draw_series(LineSeries::new(
                        line.iter().copied(),
                        trace.color.stroke_width(trace.width_px),
                    ))?;
                }
            }
            continue;
        }
        let over_traces = layer == Layer::MarkersOver;
        for markers in panel
            .markers
            .iter()
            .filter(|m| m.over_traces == over_traces)
        {
            let radius = markers.radius((x0, x1), columns);
            let inside = markers.points.iter().filter(|(t, _)| *t >= x0 && *t <= x1);
            chart.draw_series(inside.map(|&p| Circle::new(p, radius, markers.color.filled())))?;
        }
    }
    if panel.is_empty() {
        let style = (FAMILY, 18)
            .into_font()
            .color(&RGBColor(110, 110, 110))
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart.plotting_area().draw(&Text::new(
            panel.empty_note.clone(),
            (0.5 * (x0 + x1), 0.5 * (y0 + y1)),
            style,
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn tick_labels_carry_the_decimals_the_spacing_needs() {
        assert_eq!(tick_label(0.25, 1.0), "0.25");
        assert_eq!(tick_label(120.0, 600.0), "120");
        assert_eq!(tick_label(-0.0001, 1.0), "0.00");
        assert_eq!(tick_label(36.5, 3.0), "36.5");
    }
}
