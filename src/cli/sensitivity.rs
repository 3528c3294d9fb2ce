//! `cohort sensitivity`: the exact derivatives of a run's metric with respect to spec numbers.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use cohort::sensitivity::{Derivative, SensitivityError, SensitivityMetric, finite_differences, sensitivity};
use cohort::sweep::path::SpecPath;
use cohort::sweep::texts::SpecTexts;

use super::report::Failure;

/// The arguments of `cohort sensitivity`.
#[derive(Args)]
pub struct SensitivityArgs {
    /// The spec (RON).
    pub spec: PathBuf,
    /// The numbers to differentiate with respect to, as spec paths (as a sweep writes them):
    /// gains such as `templates.quadrotor.protocol.SlotineLiFormation.k_1`, initial conditions
    /// such as `agents[c0].initial.position[0]`; `[*]` stands for every index.
    #[arg(long, required = true, num_args = 1.., value_name = "PATH")]
    pub wrt: Vec<String>,
    /// The metric: `formation_final_error` (max_i |e_i(T)|) or `formation_integrated_error`
    /// (∫ Σ_i |e_i|² dt over the run).
    #[arg(long, value_name = "METRIC", default_value = "formation_integrated_error")]
    pub of: String,
    /// Also compute central finite differences (two more runs per parameter) and show how far
    /// the exact derivatives are from them.
    #[arg(long)]
    pub check: bool,
    /// The relative step h / max(|p|, 1) of `--check`'s differences.
    #[arg(long, default_value_t = 1e-4, value_name = "H")]
    pub step: f64,
    /// Where to write the derivatives as CSV (default: `runs/<spec stem>/sensitivity.csv`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn failure(e: SensitivityError) -> Failure {
    match e {
        SensitivityError::Spec(e) => Failure::Spec(e),
        SensitivityError::Run(error) => Failure::Run { error, kept: None },
        e => Failure::Sweep(e.to_string()),
    }
}

/// Runs `cohort sensitivity`.
pub fn sensitivity_command(args: SensitivityArgs) -> Result<(), Failure> {
    let metric = SensitivityMetric::parse(&args.of).map_err(|e| Failure::Sweep(format!("--of {e}")))?;
    if !(args.step > 0.0 && args.step < 1.0) {
        return Err(Failure::Sweep(format!("--step must be in (0, 1), got {}", args.step)));
    }
    let texts = SpecTexts::read(&args.spec).map_err(Failure::Spec)?;
    let wrt = args
        .wrt
        .iter()
        .map(|p| SpecPath::parse(p).map_err(|e| Failure::Sweep(format!("--wrt {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    let exact = sensitivity(&texts, &wrt, metric).map_err(failure)?;
    let differences =
        if args.check { Some(finite_differences(&texts, &wrt, metric, args.step).map_err(failure)?) } else { None };

    let mut table = format!("{} = {:.9e}\n\n", metric, exact.value);
    let width = exact.derivatives.iter().map(|d| d.path.len()).max().unwrap_or(4).max(9);
    let _ = write!(table, "{:<width$}  {:>14}  {:>16}", "parameter", "value", "∂m/∂p");
    if differences.is_some() {
        let _ = write!(table, "  {:>16}  {:>9}", "central diff.", "rel. diff");
    }
    table.push('\n');
    let mut csv = String::from("parameter,value,derivative");
    if differences.is_some() {
        csv.push_str(",finite_difference,relative_difference");
    }
    csv.push('\n');
    for (k, d) in exact.derivatives.iter().enumerate() {
        let _ = write!(table, "{:<width$}  {:>14.6e}  {:>16.9e}", d.path, d.value, d.derivative);
        let _ = write!(csv, "{},{:?},{:?}", d.path, d.value, d.derivative);
        if let Some(fd) = &differences {
            let Derivative { derivative: f, .. } = &fd[k];
            let rel = relative_difference(d.derivative, *f);
            let _ = write!(table, "  {:>16.9e}  {:>9.2e}", f, rel);
            let _ = write!(csv, ",{f:?},{rel:?}");
        }
        table.push('\n');
        csv.push('\n');
    }
    let per_run = exact.runs.iter().map(|r| r.wall_time.as_secs_f64()).sum::<f64>();
    let _ = writeln!(
        table,
        "\n{} dual run(s) of four tangents, {:.2} s; {} s simulated each",
        exact.runs.len(),
        per_run,
        exact.runs.first().map_or(0.0, |r| r.t_final)
    );
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = args.spec.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "spec".into());
        PathBuf::from("runs").join(stem).join("sensitivity.csv")
    });
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Failure::Output(format!("cannot create {}: {e}", dir.display())))?;
    }
    std::fs::write(&out, csv).map_err(|e| Failure::Output(format!("cannot write {}: {e}", out.display())))?;
    let _ = writeln!(table, "wrote {}", out.display());
    super::say(table);
    Ok(())
}

/// |a − b| / max(|a|, |b|), 0 when both are 0.
pub fn relative_difference(a: f64, b: f64) -> f64 {
    let scale = a.abs().max(b.abs());
    if scale == 0.0 { 0.0 } else { (a - b).abs() / scale }
}
