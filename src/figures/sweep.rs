//! Figures of a sweep folder: a metric against one or two varied values (a line or a heat
//! map), its distribution over random draws (a histogram), the kept runs' formation errors.
//!
//! | file | when | what |
//! |---|---|---|
//! | `heatmap_<metric>.png` | two varied values on a grid | the metric in each cell; a diverged or failed run's cell crossed out and left out of the colours, which span the values within Tukey's far fences ([`ColourScale`]) |
//! | `<metric>_vs_<value>.png` | one varied value on a grid | the metric against it |
//! | `hist_<metric>.png` | random draws | the metric's distribution, with its mean and range |
//! | `kept_formation_errors.png` | kept runs | max_i \|ξ_i − ξ_id\| over time, one line per run |

use std::path::{Path, PathBuf};

use cohort::sweep::output::read_table;
use cohort::sweep::table::{Table, cell_text};
use cohort::sweep::value::ColumnKind;
use plotters::prelude::*;

use super::FigureError;
use super::colour_scale::ColourScale;
use super::data::RunData;
use super::draw::{agent_color, caption, range_of, register_fonts};
use super::series::{Axis, Line, panel};

/// The metrics drawn when none is named: settle times, the final error, the arcsin peak.
fn default_metrics(table: &Table) -> Vec<String> {
    table
        .columns
        .iter()
        .filter(|c| {
            c.kind == ColumnKind::Float
                && (c.name.starts_with("formation_settle_")
                    || c.name == "range_settle"
                    || c.name == "formation_final_error"
                    || c.name == "peak_asin_argument")
        })
        .map(|c| c.name.clone())
        .collect()
}

fn file_name(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' { c } else { '_' }).collect()
}

fn values(table: &Table, col: usize) -> Vec<Option<f64>> {
    table.rows.iter().map(|r| r[col].as_f64().filter(|v| v.is_finite())).collect()
}

fn distinct(v: &[Option<f64>]) -> Vec<f64> {
    let mut d: Vec<f64> = v.iter().flatten().copied().collect();
    d.sort_by(f64::total_cmp);
    d.dedup();
    d
}

fn draw_error(path: &Path, e: impl ToString) -> FigureError {
    FigureError::Draw { path: path.to_path_buf(), message: e.to_string() }
}

/// Draws the figures of the sweep in `dir` into `dir/figures`; `metric` chooses the metric
/// (default: the settle times, the final formation error and the arcsin peak).
pub fn draw_sweep(dir: &Path, metric: Option<&str>) -> Result<Vec<PathBuf>, FigureError> {
    let (record, table) =
        read_table(dir).map_err(|e| FigureError::Data { path: dir.to_path_buf(), message: e.to_string() })?;
    let out = dir.join("figures");
    std::fs::create_dir_all(&out).map_err(|e| draw_error(&out, e))?;
    register_fonts();
    let metrics = match metric {
        Some(m) => {
            if table.column(m).is_none() {
                return Err(FigureError::Data {
                    path: dir.join("runs.csv"),
                    message: format!("has no column `{m}`; the metrics are {}", default_metrics(&table).join(", ")),
                });
            }
            vec![m.to_string()]
        }
        None => default_metrics(&table),
    };
    // varied values with few distinct values are grid axes; the others are random draws
    let axes: Vec<(String, usize, Vec<f64>)> = record
        .varied
        .iter()
        .filter_map(|name| {
            let col = table.column(name)?;
            let d = distinct(&values(&table, col));
            (d.len() > 1 && d.len() <= 30 && d.len() < table.rows.len()).then(|| (name.clone(), col, d))
        })
        .collect();
    let mut written = Vec::new();
    for m in &metrics {
        let Some(mc) = table.column(m) else { continue };
        let y = values(&table, mc);
        let path = match axes.as_slice() {
            [a, b, ..] => {
                let path = out.join(format!("heatmap_{}.png", file_name(m)));
                heatmap(&path, m, a, b, &table, &y).map_err(|e| draw_error(&path, e))?;
                path
            }
            [a] => {
                let path = out.join(format!("{}_vs_{}.png", file_name(m), file_name(&a.0)));
                line(&path, m, a, &table, &y).map_err(|e| draw_error(&path, e))?;
                path
            }
            [] => {
                let path = out.join(format!("hist_{}.png", file_name(m)));
                histogram(&path, m, &y).map_err(|e| draw_error(&path, e))?;
                path
            }
        };
        written.push(path);
    }
    if !record.kept.is_empty() {
        let path = out.join("kept_formation_errors.png");
        let labels: Vec<String> = record.kept.iter().map(|&k| run_label(&table, &record.varied, k)).collect();
        kept_errors(dir, &record.kept, &labels, &path)?;
        written.push(path);
    }
    Ok(written)
}

fn short(name: &str) -> String {
    // `templates.*.observer.RangeObserver.gamma` → `RangeObserver.gamma`
    let parts: Vec<&str> = name.split('.').collect();
    if parts.len() > 2 { parts[parts.len() - 2..].join(".") } else { name.to_string() }
}

fn label(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-2) {
        format!("{v:.1e}")
    } else {
        format!("{v:.3}").trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The colour of t in [0, 1]: dark blue to yellow (viridis-like).
fn ramp(t: f64) -> RGBColor {
    let stops =
        [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (253.0, 231.0, 37.0)];
    let x = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let (k, f) = ((x.floor() as usize).min(stops.len() - 2), x - x.floor().min((stops.len() - 2) as f64));
    let (a, b) = (stops[k], stops[k + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn heatmap(
    path: &Path,
    metric: &str,
    a: &(String, usize, Vec<f64>),
    b: &(String, usize, Vec<f64>),
    table: &Table,
    y: &[Option<f64>],
) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1100, 940)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (chart_area, legend) = root.split_vertically(880);
    let (nx, ny) = (a.2.len(), b.2.len());
    // a run that did not end `ok`: its value is what it saw until it stopped
    let status = table.column("status");
    let stopped: Vec<Option<String>> =
        table.rows.iter().map(|r| status.map(|c| cell_text(&r[c])).filter(|s| s != "ok" && !s.is_empty())).collect();
    let ok_values: Vec<f64> = y.iter().zip(&stopped).filter(|(_, s)| s.is_none()).filter_map(|(v, _)| *v).collect();
    let scale = ColourScale::of(&ok_values);
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(format!("{metric} (grey: none; a run without a value never reached it)"), caption())
        .margin(16)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
        .map_err(|e| e.to_string())?;
    let (ax, bx) = (a.2.clone(), b.2.clone());
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nx * 2 + 1)
        .y_labels(ny * 2 + 1)
        .x_label_formatter(&|v| {
            let k = v.floor() as usize;
            if (v - v.floor() - 0.5).abs() < 0.01 && k < ax.len() { label(ax[k]) } else { String::new() }
        })
        .y_label_formatter(&|v| {
            let k = v.floor() as usize;
            if (v - v.floor() - 0.5).abs() < 0.01 && k < bx.len() { label(bx[k]) } else { String::new() }
        })
        .x_desc(short(&a.0))
        .y_desc(short(&b.0))
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| e.to_string())?;
    let centred = |size: u32, ink: &RGBColor| {
        ("sans-serif", size).into_font().color(ink).pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ))
    };
    let mut crossed = 0usize;
    for ((r, v), stop) in table.rows.iter().zip(y).zip(&stopped) {
        let (Some(va), Some(vb)) = (r[a.1].as_f64(), r[b.1].as_f64()) else { continue };
        let (Some(i), Some(j)) = (a.2.iter().position(|x| *x == va), b.2.iter().position(|x| *x == vb)) else {
            continue;
        };
        let (i, j) = (i as f64, j as f64);
        if let Some(stop) = stop {
            // crossed out, in no colour of the scale, its status above what it saw
            crossed += 1;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(i, j), (i + 1.0, j + 1.0)],
                    RGBColor(235, 235, 235).filled(),
                )))
                .map_err(|e| e.to_string())?;
            let red = RGBColor(200, 30, 30).stroke_width(3);
            let (p, q) = (0.12, 0.88);
            chart
                .draw_series([
                    PathElement::new(vec![(i + p, j + p), (i + q, j + q)], red),
                    PathElement::new(vec![(i + p, j + q), (i + q, j + p)], red),
                ])
                .map_err(|e| e.to_string())?;
            let text = v.map(|v| format!("({})", label(v))).unwrap_or_else(|| "(none)".into());
            chart
                .draw_series([
                    Text::new(stop.clone(), (i + 0.5, j + 0.64), centred(15, &BLACK)),
                    Text::new(text, (i + 0.5, j + 0.36), centred(14, &BLACK)),
                ])
                .map_err(|e| e.to_string())?;
            continue;
        }
        let color = match v {
            Some(v) => ramp(scale.position(*v)),
            None => RGBColor(190, 190, 190),
        };
        chart
            .draw_series(std::iter::once(Rectangle::new([(i, j), (i + 1.0, j + 1.0)], color.filled())))
            .map_err(|e| e.to_string())?;
        let text = v.map(|v| format!("{}{}", label(v), scale.mark(v))).unwrap_or_else(|| "none".into());
        let ink = if v.is_some_and(|v| scale.position(v) > 0.6) { BLACK } else { WHITE };
        chart
            .draw_series(std::iter::once(Text::new(text, (i + 0.5, j + 0.5), centred(15, &ink))))
            .map_err(|e| e.to_string())?;
    }
    // the legend: what the colours span, and what a crossed-out cell is
    let mut lines = vec![if scale.clipped() {
        format!(
            "colours: {} (dark) to {} (yellow), the ok runs within 3 interquartile ranges of the quartiles; {} beyond drawn at the ends (▲ above, ▼ below)",
            label(scale.lo),
            label(scale.hi),
            scale.above + scale.below
        )
    } else {
        format!(
            "colours: {} (dark) to {} (yellow), the smallest to the largest of the ok runs",
            label(scale.lo),
            label(scale.hi)
        )
    }];
    if crossed > 0 {
        lines.push(format!(
            "× {crossed} run(s) diverged or failed: their status, and in parentheses the value they reached before stopping (not in the colours)"
        ));
    }
    for (k, line) in lines.iter().enumerate() {
        legend
            .draw(&Text::new(line.clone(), (20, 4 + 24 * k as i32), ("sans-serif", 16).into_font()))
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

fn line(
    path: &Path,
    metric: &str,
    a: &(String, usize, Vec<f64>),
    table: &Table,
    y: &[Option<f64>],
) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut points: Vec<(f64, f64)> =
        table.rows.iter().zip(y).filter_map(|(r, v)| Some((r[a.1].as_f64()?, (*v)?))).collect();
    points.sort_by(|p, q| p.0.total_cmp(&q.0));
    let xr = range_of(points.iter().map(|p| &p.0), false);
    let yr = range_of(points.iter().map(|p| &p.1), true);
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{metric} against {}", short(&a.0)), caption())
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc(short(&a.0))
        .y_desc(metric)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    chart.draw_series(LineSeries::new(points.clone(), agent_color(0).stroke_width(2))).map_err(|e| e.to_string())?;
    chart.draw_series(points.iter().map(|p| Circle::new(*p, 4, agent_color(0).filled()))).map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

fn histogram(path: &Path, metric: &str, y: &[Option<f64>]) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let v: Vec<f64> = y.iter().flatten().copied().collect();
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    let (min, max) =
        (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    // the bins span the middle 99 % (a lone outlier would squash the rest into one bin); the
    // runs outside go to the end bins and the caption says so
    let mut sorted = v.clone();
    sorted.sort_by(f64::total_cmp);
    let q = |p: f64| sorted.get(((sorted.len().max(1) - 1) as f64 * p).round() as usize).copied().unwrap_or(0.0);
    let (lo, hi) = if v.is_empty() {
        (0.0, 1.0)
    } else if q(0.995) > q(0.005) {
        (q(0.005), q(0.995))
    } else {
        (min - 0.5, max + 0.5)
    };
    let outside = v.iter().filter(|x| **x < lo || **x > hi).count();
    let bins = 30usize;
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for x in &v {
        counts[(((x - lo) / width).max(0.0) as usize).min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1) as f64 * 1.1;
    let none = y.len() - v.len();
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{metric}: {} runs, mean {}, sd {}, range [{}, {}]{}{}",
                y.len(),
                label(mean),
                label(sd),
                label(min),
                label(max),
                if outside > 0 { format!(", {outside} outside the axis in the end bins") } else { String::new() },
                if none > 0 { format!(", {none} without a value") } else { String::new() }
            ),
            ("sans-serif", 19),
        )
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(lo..hi, 0.0..top)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc(metric)
        .y_desc("runs")
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(counts.iter().enumerate().map(|(k, &c)| {
            let x0 = lo + k as f64 * width;
            Rectangle::new([(x0, 0.0), (x0 + width, c as f64)], agent_color(0).mix(0.8).filled())
        }))
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// `run k`, with the run's varied values when they are short enough for a legend
/// (`run 1: consensus = FiniteTime(gain: 1.0, exponent: 0.5)`).
fn run_label(table: &Table, varied: &[String], k: usize) -> String {
    let index = table.column("index");
    let row = table.rows.iter().find(|r| index.is_some_and(|c| cell_text(&r[c]) == k.to_string()));
    let values: Vec<String> = varied
        .iter()
        .filter_map(|name| {
            let cell = &row?[table.column(name)?];
            let text = cell_text(cell);
            // a value the runs share says nothing about the run
            let shared = table.rows.iter().all(|r| table.column(name).is_some_and(|c| cell_text(&r[c]) == text));
            (!shared).then(|| format!("{} = {text}", name.rsplit('.').next().unwrap_or(name)))
        })
        .collect();
    let label = format!("run {k}: {}", values.join(", "));
    if values.is_empty() || label.chars().count() > 80 { format!("run {k}") } else { label }
}

fn kept_errors(dir: &Path, kept: &[usize], labels: &[String], path: &Path) -> Result<(), FigureError> {
    let runs: Vec<(usize, RunData)> = kept
        .iter()
        .map(|k| Ok((*k, RunData::read(&dir.join("runs").join(k.to_string()))?)))
        .collect::<Result<_, FigureError>>()?;
    let maxima: Vec<(usize, Vec<f64>, Vec<f64>)> = runs
        .iter()
        .map(|(k, d)| {
            let t = d.agents.first().map(|a| a.t.clone()).unwrap_or_default();
            let y = (0..t.len())
                .map(|s| {
                    d.agents.iter().filter_map(|a| a.column("formation_error").map(|e| e[s])).fold(0.0f64, f64::max)
                })
                .collect();
            (*k, t, y)
        })
        .collect();
    let lines: Vec<Line<'_>> = maxima
        .iter()
        .enumerate()
        .zip(labels)
        .map(|((c, (_, t, y)), label)| Line {
            t,
            y: y.clone(),
            color: agent_color(c),
            dashed: false,
            label: Some(label.clone()),
        })
        .collect();
    let mut data = RunData::default();
    if let Some((_, d)) = runs.first() {
        data.span = d.span;
        data.switches = d.switches.clone();
    }
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw_error(path, e))?;
    panel(&root, "Kept runs: largest formation error max_i |ξ_i − ξ_id|", "error (m)", &lines, &data, Axis::Log(7.0))
        .map_err(|e| draw_error(path, e))?;
    root.present().map_err(|e| draw_error(path, e))
}
