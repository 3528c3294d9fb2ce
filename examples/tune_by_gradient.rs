//! Tune the paper's gains by gradient descent on exact derivatives.
//!
//! The objective is the integrated formation error J = ∫₀ᵀ Σ_i ‖e_i(t)‖² dt of the paper's
//! Section 5 (`formation_integrated_error`), a smooth function of the quadrotors' four
//! Slotine–Li gains θ = (α_1, k_1, α_2, k_2) of (44)–(45). Each iteration is one run over dual
//! numbers (`cohort::sensitivity`), which gives J and its exact gradient ∇J together; central
//! differences would take eight runs more. The descent steps in log-gains (u = ln θ, so that a
//! gain stays positive and each moves by a relative amount) along −∇_u J / ‖∇_u J‖: a step that
//! lowers J is taken and the next one is 1.5 times longer, one that does not is halved and
//! retried. It stops after `--iterations` or when the step falls below 1e-3.
//!
//! ```text
//! cargo run --release --example tune_by_gradient                  # T = 10 s, 12 iterations
//! cargo run --release --example tune_by_gradient -- --duration 20 --iterations 20
//! ```
//!
//! Writes `runs/tune_by_gradient/descent.csv` (one row per trial: J, the gains, ∂J/∂θ) and
//! `descent.png`: J over the iterations, the gains, and the integrand Σ_i ‖e_i(t)‖² over time
//! with the paper's gains and with the tuned ones (J is the area under it).

use std::error::Error;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use plotters::style::FontStyle;

use cohort::prelude::*;
use cohort::sensitivity::{SensitivityMetric, sensitivity};
use cohort::sweep::path::SpecPath;
use cohort::sweep::texts::SpecTexts;
use cohort::sweep::value::Value;
use cohort_plugins as _;

const GAINS: [&str; 4] = ["alpha_1", "k_1", "alpha_2", "k_2"];
const LAW: &str = "templates.quadrotor.protocol.SlotineLiFormation";

fn arg(name: &str) -> Option<f64> {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok())
}

/// The spec with the gains `theta` and the duration `duration`.
fn with_gains(base: &SpecTexts, paths: &[SpecPath], theta: &[f64; 4]) -> Result<SpecTexts, Box<dyn Error>> {
    let mut texts = base.clone();
    for (path, g) in paths.iter().zip(theta) {
        texts.set(path, &Value::Float(*g))?;
    }
    Ok(texts)
}

/// J and ∂J/∂θ at `theta`, or `None` if the run stops (a gain that destabilises it).
fn evaluate(base: &SpecTexts, paths: &[SpecPath], theta: &[f64; 4]) -> Result<Option<(f64, [f64; 4])>, Box<dyn Error>> {
    let texts = with_gains(base, paths, theta)?;
    match sensitivity(&texts, paths, SensitivityMetric::FormationIntegratedError) {
        Ok(s) => Ok(Some((s.value, std::array::from_fn(|k| s.derivatives[k].derivative)))),
        Err(cohort::sensitivity::SensitivityError::Run(_)) => Ok(None),
        Err(e) => Err(e.into()),
    }
}

/// The integrand of J over time, (t, Σ_i ‖e_i(t)‖²).
#[derive(Default)]
struct SquaredErrors(Vec<(f64, f64)>);

impl Recorder for SquaredErrors {
    fn sample(&mut self, t: f64, run: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        let sum = (0..run.agent_count()).filter_map(|i| run.formation_error(i, t)).map(|e| e.norm_squared()).sum();
        self.0.push((t, sum));
        Ok(())
    }
}

fn squared_errors_over_time(texts: &SpecTexts) -> Result<Vec<(f64, f64)>, Box<dyn Error>> {
    let loaded = texts.load()?;
    let mut sim = Simulation::new(Model::assemble(&loaded)?, loaded.spec.time.clone());
    let mut errors = SquaredErrors::default();
    sim.run(&mut [&mut errors], |_| {})?;
    Ok(errors.0)
}

struct Trial {
    iteration: usize,
    theta: [f64; 4],
    value: f64,
    gradient: [f64; 4],
    accepted: bool,
}

fn main() -> Result<(), Box<dyn Error>> {
    let duration = arg("--duration").unwrap_or(10.0);
    let iterations = arg("--iterations").map_or(12, |n| n as usize);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let spec = root.join("specs/paper_section5.ron");
    let text = std::fs::read_to_string(&spec)?.replace("duration: 20.0", &format!("duration: {duration:?}"));
    let base = SpecTexts::from_text(text, &spec);
    let paths: Vec<SpecPath> =
        GAINS.iter().map(|g| SpecPath::parse(&format!("{LAW}.{g}"))).collect::<Result<_, _>>()?;
    let start: [f64; 4] = std::array::from_fn(|k| base.numbers(&paths[k]).ok().flatten().map_or(1.0, |v| v[0]));

    let mut theta = start;
    let Some((mut value, mut gradient)) = evaluate(&base, &paths, &theta)? else {
        return Err("the paper's own gains do not run".into());
    };
    println!("J = ∫ Σ|e_i|² dt over {duration} s; gains (α_1, k_1, α_2, k_2) of the quadrotors\n");
    println!("iter  {:>12}  {:>8} {:>8} {:>8} {:>8}  {:>7}", "J", "α_1", "k_1", "α_2", "k_2", "step");
    println!("{:>4}  {value:>12.6e}  {:>8.4} {:>8.4} {:>8.4} {:>8.4}", 0, theta[0], theta[1], theta[2], theta[3]);
    let mut trials = vec![Trial { iteration: 0, theta, value, gradient, accepted: true }];
    let mut step = 0.2;
    let mut iteration = 0;
    while iteration < iterations && step >= 1e-3 {
        // ∂J/∂u_k = θ_k ∂J/∂θ_k for u = ln θ
        let g_u: [f64; 4] = std::array::from_fn(|k| theta[k] * gradient[k]);
        let norm = g_u.iter().map(|g| g * g).sum::<f64>().sqrt();
        if norm == 0.0 {
            break;
        }
        let trial: [f64; 4] = std::array::from_fn(|k| theta[k] * (-step * g_u[k] / norm).exp());
        let result = evaluate(&base, &paths, &trial)?;
        let accepted = result.is_some_and(|(v, _)| v < value);
        let (v, g) = result.unwrap_or((f64::NAN, [f64::NAN; 4]));
        trials.push(Trial { iteration: iteration + 1, theta: trial, value: v, gradient: g, accepted });
        if accepted {
            (theta, value, gradient) = (trial, v, g);
            iteration += 1;
            println!(
                "{iteration:>4}  {value:>12.6e}  {:>8.4} {:>8.4} {:>8.4} {:>8.4}  {step:>7.4}",
                theta[0], theta[1], theta[2], theta[3]
            );
            step *= 1.5;
        } else {
            step *= 0.5;
        }
    }
    let first = trials[0].value;
    println!(
        "\nJ: {first:.6e} → {value:.6e} ({:.1} % lower), {} dual runs",
        100.0 * (1.0 - value / first),
        trials.len()
    );

    let out = PathBuf::from("runs/tune_by_gradient");
    std::fs::create_dir_all(&out)?;
    let mut csv =
        String::from("iteration,accepted,J,alpha_1,k_1,alpha_2,k_2,dJ_dalpha_1,dJ_dk_1,dJ_dalpha_2,dJ_dk_2\n");
    for t in &trials {
        csv.push_str(&format!("{},{},{:?}", t.iteration, t.accepted, t.value));
        for x in t.theta.iter().chain(&t.gradient) {
            csv.push_str(&format!(",{x:?}"));
        }
        csv.push('\n');
    }
    std::fs::write(out.join("descent.csv"), csv)?;

    let before = squared_errors_over_time(&with_gains(&base, &paths, &start)?)?;
    let after = squared_errors_over_time(&with_gains(&base, &paths, &theta)?)?;
    let accepted: Vec<&Trial> = trials.iter().filter(|t| t.accepted).collect();
    draw(&out.join("descent.png"), &accepted, &before, &after)?;
    println!("wrote {0}/descent.csv and {0}/descent.png", out.display());
    Ok(())
}

/// Three panels: J over the iterations, the gains, the integrand of J before and after.
fn draw(file: &Path, accepted: &[&Trial], before: &[(f64, f64)], after: &[(f64, f64)]) -> Result<(), Box<dyn Error>> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    let root = BitMapBackend::new(file, (1500, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 3));
    let n = accepted.len().max(2) as f64 - 1.0;
    let font = ("sans-serif", 18);

    let values: Vec<f64> = accepted.iter().map(|t| t.value).collect();
    let hi = values.iter().copied().fold(0.0, f64::max) * 1.05;
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min) * 0.95;
    let mut c = ChartBuilder::on(&panels[0])
        .caption("J = ∫ Σ|e_i|² dt by iteration", font)
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..n, lo..hi)?;
    c.configure_mesh().x_desc("iteration").y_desc("J (m² s)").label_style(font).draw()?;
    c.draw_series(LineSeries::new(
        accepted.iter().enumerate().map(|(k, t)| (k as f64, t.value)),
        BLUE.stroke_width(3),
    ))?;
    c.draw_series(accepted.iter().enumerate().map(|(k, t)| Circle::new((k as f64, t.value), 4, BLUE.filled())))?;

    let gains: Vec<f64> = accepted.iter().flat_map(|t| t.theta).collect();
    let g_hi = gains.iter().copied().fold(0.0, f64::max) * 1.1;
    let mut c = ChartBuilder::on(&panels[1])
        .caption("gains by iteration", font)
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..n, 0.0..g_hi)?;
    c.configure_mesh().x_desc("iteration").label_style(font).draw()?;
    let colours = [RED, BLUE, GREEN, MAGENTA];
    for (k, name) in GAINS.iter().enumerate() {
        let colour = colours[k];
        c.draw_series(LineSeries::new(
            accepted.iter().enumerate().map(|(i, t)| (i as f64, t.theta[k])),
            colour.stroke_width(3),
        ))?
        .label(*name)
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    c.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(font).draw()?;

    let t_end = before.last().map_or(1.0, |p| p.0);
    let e_hi = before.iter().chain(after).map(|p| p.1).fold(0.0, f64::max).max(1e-9);
    let mut c = ChartBuilder::on(&panels[2])
        .caption("Σ_i |e_i(t)|², the integrand of J", font)
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, (1e-6 * e_hi..e_hi * 2.0).log_scale())?;
    c.configure_mesh().x_desc("t (s)").y_desc("m²").label_style(font).draw()?;
    let floor = 1e-6 * e_hi;
    for (series, colour, name) in [(before, BLACK, "paper's gains"), (after, RED, "tuned gains")] {
        c.draw_series(LineSeries::new(series.iter().map(|&(t, e)| (t, e.max(floor))), colour.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    c.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(font).draw()?;
    root.present()?;
    Ok(())
}
