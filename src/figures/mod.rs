//! Figures like the paper's Figs. 4–8, drawn from a run's CSV files with plotters.
//!
//! | file | figure | what |
//! |---|---|---|
//! | `fig4_paths.png` | Fig. 4 | 3D paths and top view, the formation at the final time |
//! | `fig5_errors.png` | Fig. 5 | formation errors \|ξ_i − ξ_id\| and attitude tracking errors \|η − η_d\| |
//! | `fig6_euler.png` | Fig. 6 | roll, pitch, yaw with their desired values |
//! | `fig7_ranges.png` | Fig. 7 | range estimation errors per receiving agent |
//! | `fig8_inputs.png` | Fig. 8 | thrust and torques |
//!
//! Axes carry units, each agent has one colour in every figure, and switching times are dashed
//! grey lines.

mod colour_scale;
mod data;
mod draw;
mod paths;
mod series;
mod sweep;

pub use sweep::draw_sweep;

use std::path::{Path, PathBuf};

pub use data::RunData;

/// The most agents (or receiving agents) a figure draws one by one: a larger network shows its
/// first ones, and Fig. 5 adds the maximum and the mean over all, so that a figure's size and
/// legend stay the same for any number of agents.
pub const MAX_SERIES: usize = 12;

/// Why figures could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// A CSV file is missing or malformed.
    #[error("{}: {message}", path.display())]
    Data {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Drawing or writing a PNG failed.
    #[error("drawing {}: {message}", path.display())]
    Draw {
        /// The figure.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

/// Whether some agent of the run turns or is asked to (point masses and chains do not).
fn has_attitudes(data: &RunData) -> bool {
    data.agents.iter().any(|a| {
        a.column("phi_d").is_some()
            || ["phi", "theta", "psi"].iter().any(|c| a.column(c).is_some_and(|v| v.iter().any(|x| *x != 0.0)))
    })
}

/// Draws the figures of the run in `run_dir` into `run_dir/figures`, returning their paths: the
/// paths and formation errors always, the attitudes, ranges and thrusts when the run has them.
pub fn draw_all(run_dir: &Path) -> Result<Vec<PathBuf>, FigureError> {
    let data = RunData::read(run_dir)?;
    let out = run_dir.join("figures");
    std::fs::create_dir_all(&out).map_err(|e| FigureError::Draw { path: out.clone(), message: e.to_string() })?;
    draw::register_fonts();
    type Draw = fn(&RunData, &Path) -> Result<(), String>;
    type Applies = fn(&RunData) -> bool;
    let always: Applies = |_| true;
    let figures: [(&str, Draw, Applies); 5] = [
        ("fig4_paths.png", paths::draw, always),
        ("fig5_errors.png", series::errors, always),
        ("fig6_euler.png", series::euler, has_attitudes),
        ("fig7_ranges.png", series::ranges, |data| !data.edges.is_empty()),
        ("fig8_inputs.png", series::inputs, |data| data.agents.iter().any(|a| a.column("thrust").is_some())),
    ];
    let mut written = Vec::new();
    for (name, draw, applies) in figures {
        let path = out.join(name);
        if !applies(&data) {
            // a figure of a run that has nothing to show in it (no attitudes, no range
            // observers, no thrust): none, rather than empty axes (or a stale one)
            let _ = std::fs::remove_file(&path);
            continue;
        }
        draw(&data, &path).map_err(|message| FigureError::Draw { path: path.clone(), message })?;
        written.push(path);
    }
    Ok(written)
}
