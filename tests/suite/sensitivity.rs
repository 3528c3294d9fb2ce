//! Sensitivities (`cohort::sensitivity`): the exact derivatives of a run's metric, computed in
//! one run over dual numbers, agree with central finite differences of the same metric: to 1e-6
//! on Theorem 1's integrator chains (smooth), to 1e-4 on the paper scenario's final formation
//! error with respect to its four Slotine–Li gains. Theory fixes some derivatives exactly: the
//! chains start on their sliding surfaces (s(0) = 0 and no disturbance), so s ≡ 0 and the gains k
//! of (40) do not move the run at all. The value a dual run computes is the run's own. What
//! cannot be differentiated is refused, saying why.

use cohort::sensitivity::{Derivative, SensitivityError, SensitivityMetric, finite_differences, sensitivity};
use cohort::sweep::path::SpecPath;
use cohort::sweep::texts::SpecTexts;

use crate::util;

fn texts(spec: &str) -> SpecTexts {
    SpecTexts::read(&util::root().join(spec)).unwrap_or_else(|e| panic!("{spec} reads: {e}"))
}

fn paths(paths: &[&str]) -> Vec<SpecPath> {
    paths.iter().map(|p| SpecPath::parse(p).unwrap_or_else(|e| panic!("{p}: {e}"))).collect()
}

fn relative(a: f64, b: f64) -> f64 {
    let scale = a.abs().max(b.abs());
    if scale == 0.0 { 0.0 } else { (a - b).abs() / scale }
}

fn show(exact: &[Derivative], fd: &[Derivative]) -> String {
    exact
        .iter()
        .zip(fd)
        .map(|(e, f)| format!("{}: exact {:e}, central {:e}\n", e.path, e.derivative, f.derivative))
        .collect()
}

const CHAIN: &str = "templates.chain.protocol.GeneralizedSlotineLi";

#[test]
fn on_theorem_1s_chains_the_derivatives_are_central_differences_to_1e_6() {
    let texts = texts("specs/integrator_chains.ron");
    let wrt = paths(&[
        &format!("{CHAIN}.alpha[0]"),
        &format!("{CHAIN}.alpha[1]"),
        "agents[c0].initial.position[0]",
        "groups[c].initial.position[1]",
        "agents[c0].initial.velocity[1]",
    ]);
    // the final error after 3 s, while the chains still converge (at 20 s it is 1e-8, and its
    // central differences lose their digits to rounding)
    let short = SpecTexts::from_text(
        texts.text.replace("duration: 20.0", "duration: 3.0"),
        &util::root().join("specs/integrator_chains.ron"),
    );
    for (texts, metric) in
        [(&texts, SensitivityMetric::FormationIntegratedError), (&short, SensitivityMetric::FormationFinalError)]
    {
        let exact = sensitivity(&texts, &wrt, metric).expect("the chains differentiate");
        assert_eq!(exact.runs.len(), 2, "five parameters take two dual runs of four");
        let fd = finite_differences(&texts, &wrt, metric, 1e-4).expect("the differences run");
        let mut zeros = 0;
        for (e, f) in exact.derivatives.iter().zip(&fd) {
            if f.derivative == 0.0 {
                // a structural zero: moving the group sideways leaves the largest final error's
                // agent and its neighbour moved alike
                assert_eq!(e.derivative, 0.0, "{metric}: {}", show(&exact.derivatives, &fd));
                zeros += 1;
                continue;
            }
            assert!(
                e.derivative.abs() > 1e-3,
                "{metric}: ∂m/∂{} = {:e} should be far from zero\n{}",
                e.path,
                e.derivative,
                show(&exact.derivatives, &fd)
            );
            assert!(relative(e.derivative, f.derivative) <= 1e-6, "{metric}: {}", show(&exact.derivatives, &fd));
        }
        assert!(zeros <= 1, "{metric}: {}", show(&exact.derivatives, &fd));
        assert!(exact.value.is_finite() && exact.value > 0.0, "{metric} = {}", exact.value);
    }
}

/// Starting on the sliding surface (z^(k)(0) = x^(k+1)(0)) with no disturbance, s ≡ 0 and the
/// input u is the same whatever the gains k of (40): every derivative with respect to them is 0.
#[test]
fn on_the_chains_the_sliding_gains_have_no_effect_as_s_stays_zero() {
    let texts = texts("specs/integrator_chains.ron");
    let wrt = paths(&[&format!("{CHAIN}.k[0]"), &format!("{CHAIN}.k[1]")]);
    let exact = sensitivity(&texts, &wrt, SensitivityMetric::FormationIntegratedError).unwrap();
    for d in &exact.derivatives {
        assert_eq!(d.derivative, 0.0, "∂m/∂{} = {:e}", d.path, d.derivative);
    }
}

/// The value of a dual run is the run's: the final formation error equals the largest error the
/// `f64` run records at its last sample.
#[test]
fn the_metric_of_a_dual_run_is_the_runs_own() {
    let texts = texts("specs/integrator_chains.ron");
    let exact = sensitivity(&texts, &[], SensitivityMetric::FormationFinalError).unwrap();
    let trace = util::run(&texts.load().unwrap());
    let last = trace.t.len() - 1;
    let recorded = trace.max_formation_error(last);
    assert!(relative(exact.value, recorded) <= 1e-14, "dual run {:e}, f64 run {:e}", exact.value, recorded);
}

/// The paper's four gains of the quadrotors' position and yaw loops, (44)–(45). The yaw loop's
/// gains barely move the final position error (|∂m/∂k_2| ≈ 1e-10, below what central differences
/// resolve), so each derivative is compared on the scale of the gradient, and the two position
/// gains each on its own.
#[test]
fn on_the_paper_the_four_slotine_li_gains_match_central_differences_to_1e_4() {
    let texts = texts("specs/paper_section5.ron");
    let p = "templates.quadrotor.protocol.SlotineLiFormation";
    let wrt = paths(&[&format!("{p}.alpha_1"), &format!("{p}.k_1"), &format!("{p}.alpha_2"), &format!("{p}.k_2")]);
    let metric = SensitivityMetric::FormationFinalError;
    let exact = sensitivity(&texts, &wrt, metric).expect("the paper differentiates");
    assert_eq!(exact.runs.len(), 1);
    assert!((exact.runs[0].t_final - 20.0).abs() < 1e-9, "the dual run reaches the end");
    let fd = finite_differences(&texts, &wrt, metric, 1e-4).unwrap();
    let scale = fd.iter().map(|d| d.derivative.abs()).fold(0.0, f64::max);
    assert!(scale > 1e-5, "the gradient is not trivial\n{}", show(&exact.derivatives, &fd));
    for (e, f) in exact.derivatives.iter().zip(&fd) {
        assert!(
            (e.derivative - f.derivative).abs() <= 1e-4 * scale,
            "on the gradient's scale {scale:e}:\n{}",
            show(&exact.derivatives, &fd)
        );
    }
    for k in 0..2 {
        assert!(
            relative(exact.derivatives[k].derivative, fd[k].derivative) <= 1e-4,
            "{}",
            show(&exact.derivatives, &fd)
        );
    }
}

/// The chains' line formation written as offsets p_i = (i, 0, 0), each a parameter.
fn chains_with_offsets(duration: &str) -> SpecTexts {
    let texts = texts("specs/integrator_chains.ron");
    let line = r#"formation: {"Line": (spacing: 1.0, direction: (1.0, 0.0, 0.0))},"#;
    assert!(texts.text.contains(line), "the chains' spec has its line formation");
    let offsets: String = (0..6).map(|i| format!(r#""c{i}": ({i}.0, 0.0, 0.0), "#)).collect();
    SpecTexts::from_text(
        texts
            .text
            .replace(line, &format!(r#"formation: {{"Offsets": (offsets: {{{offsets}}})}},"#))
            .replace("duration: 20.0", duration),
        &util::root().join("specs/integrator_chains.ron"),
    )
}

/// Formation offsets are parameters: d_ij = p_i − p_j on the edges and the error e_i carry their
/// tangents. On the chains (smooth) they agree with central differences to 1e-6, for the root's
/// offset (the edge from the reference, d = p_0) and for followers', along every axis.
#[test]
fn formation_offsets_differentiate_like_central_differences() {
    let wrt = paths(&[
        "formation.Offsets.offsets.c0[0]",
        "formation.Offsets.offsets.c1[0]",
        "formation.Offsets.offsets.c3[1]",
        "formation.Offsets.offsets.c5[2]",
    ]);
    // the largest error at 3 s is the root's, which hears only the reference: its e_0 depends on
    // p_0 alone, and the followers' offsets give exactly 0
    for (texts, metric, moving) in [
        (chains_with_offsets("duration: 20.0"), SensitivityMetric::FormationIntegratedError, 4),
        (chains_with_offsets("duration: 3.0"), SensitivityMetric::FormationFinalError, 1),
    ] {
        let exact = sensitivity(&texts, &wrt, metric).expect("offsets differentiate");
        let fd = finite_differences(&texts, &wrt, metric, 1e-4).unwrap();
        for (e, f) in exact.derivatives.iter().zip(&fd) {
            if f.derivative == 0.0 {
                assert_eq!(e.derivative, 0.0, "{metric}: {}", show(&exact.derivatives, &fd));
                continue;
            }
            assert!(relative(e.derivative, f.derivative) <= 1e-6, "{metric}: {}", show(&exact.derivatives, &fd));
        }
        let nonzero = exact.derivatives.iter().filter(|d| d.derivative.abs() > 1e-3).count();
        assert_eq!(nonzero, moving, "{metric}: {}", show(&exact.derivatives, &fd));
    }
}

/// On the paper, the integrated formation error's derivatives with respect to offsets of a
/// quadrotor and of the AUV agree with central differences to 1e-5.
#[test]
fn on_the_paper_the_offsets_match_central_differences() {
    let texts = texts("specs/paper_section5.ron");
    let wrt = paths(&[
        "formation.Offsets.offsets.uav2[0]",
        "formation.Offsets.offsets.uav3[1]",
        "formation.Offsets.offsets.auv5[2]",
    ]);
    let metric = SensitivityMetric::FormationIntegratedError;
    let exact = sensitivity(&texts, &wrt, metric).unwrap();
    let fd = finite_differences(&texts, &wrt, metric, 1e-4).unwrap();
    for (e, f) in exact.derivatives.iter().zip(&fd) {
        assert!(e.derivative.abs() > 1.0, "{}", show(&exact.derivatives, &fd));
        assert!(relative(e.derivative, f.derivative) <= 1e-5, "{}", show(&exact.derivatives, &fd));
    }
}

#[test]
fn a_step_like_metric_is_refused_saying_why() {
    let e = SensitivityMetric::parse("formation_settle_0.01").unwrap_err().to_string();
    assert!(e.contains("settle time") && e.contains("formation_integrated_error"), "{e}");
    let e = SensitivityMetric::parse("formation_peak").unwrap_err().to_string();
    assert!(e.contains("formation_final_error"), "{e}");
}

#[test]
fn a_number_its_part_reads_as_f64_is_named() {
    let texts = texts("specs/paper_section5.ron");
    let wrt = paths(&["templates.quadrotor.plant.SpatialVehicle.mass"]);
    match sensitivity(&texts, &wrt, SensitivityMetric::FormationFinalError) {
        Err(SensitivityError::NotAParameter { path, .. }) => {
            assert_eq!(path, "templates.quadrotor.plant.SpatialVehicle.mass")
        }
        other => panic!("expected NotAParameter, got {other:?}"),
    }
    let wrt = paths(&["agents[uav1].initial.position"]);
    let e = sensitivity(&texts, &wrt, SensitivityMetric::FormationFinalError).unwrap_err().to_string();
    assert!(e.contains("must name one number") && e.contains("3 numbers"), "{e}");
}

#[test]
fn a_model_a_dual_run_cannot_hold_is_refused_naming_the_part_or_the_integrator() {
    // a noisy camera is written for f64 alone
    let noisy = util::paper_text().replacen(
        r#"edge_sensors: [{"Bearing": ()}],"#,
        r#"edge_sensors: [{"Noisy": (sensor: {"Bearing": ()}, rate: 30.0,
            noise: [(signal: "bearing", model: Direction(std_deg: 0.5))])}],"#,
        1,
    );
    let noisy = SpecTexts::from_text(noisy, &util::root().join("specs/paper_section5.ron"));
    let e = sensitivity(&noisy, &[], SensitivityMetric::FormationFinalError).unwrap_err();
    assert!(matches!(e, SensitivityError::Mismatch(_)), "{e}");
    assert!(e.to_string().contains("`Noisy`") && e.to_string().contains("carry no derivative"), "{e}");
    // the real-world variant's links lose and delay packets
    let e = sensitivity(&texts("specs/paper_section5_real.ron"), &[], SensitivityMetric::FormationFinalError)
        .unwrap_err()
        .to_string();
    assert!(e.contains("links"), "{e}");
    let text = util::paper_text().replace(
        "time: (step: 0.001, duration: 20.0, sample_period: 0.01)",
        "time: (step: 0.001, duration: 20.0, sample_period: 0.01, integrator: DormandPrince(rtol: 1e-6, atol: 1e-9))",
    );
    assert!(text.contains("DormandPrince"), "the variant sets the adaptive integrator");
    let adaptive = SpecTexts::from_text(text, &util::root().join("specs/paper_section5.ron"));
    let e = sensitivity(&adaptive, &[], SensitivityMetric::FormationFinalError).unwrap_err().to_string();
    assert!(e.contains("adaptive integrator"), "{e}");
}

/// A sweep's `sensitivity` adds to each row the metric and its derivatives, the very numbers
/// `sensitivity` gives for that run's spec; across the grid of `gain_sensitivity.ron`, J is
/// convex and decreasing in α_1, so each secant of J between two grid points lies between the
/// derivatives at its ends (the mean value theorem).
#[test]
fn a_sweeps_rows_carry_each_runs_derivatives() {
    use cohort::sweep::value::Cell;
    use cohort::sweep::{PreparedSweep, SweepFile};

    let file = util::root().join("specs/sweeps/gain_sensitivity.ron");
    let p = PreparedSweep::new(SweepFile::read(&file).unwrap()).unwrap();
    let dir = std::env::temp_dir().join(format!("cohort-sensitivity-sweep-{}", std::process::id()));
    let table = p.table(&p.run_all(2, |_| true, &dir, || {}).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
    let alpha = "templates.quadrotor.protocol.SlotineLiFormation.alpha_1";
    let col = |name: &str| table.column(name).unwrap_or_else(|| panic!("no column {name}"));
    let (a, j) = (col(alpha), col("formation_integrated_error"));
    let dj = col(&format!("d(formation_integrated_error)/d({alpha})"));
    let dk = col("d(formation_integrated_error)/d(templates.quadrotor.protocol.SlotineLiFormation.k_1)");
    let num = |c: &Cell| match c {
        Cell::Float(x) => *x,
        other => panic!("not a number: {other:?}"),
    };
    let points: Vec<(f64, f64, f64)> = table.rows.iter().map(|r| (num(&r[a]), num(&r[j]), num(&r[dj]))).collect();
    assert_eq!(points.len(), 6);
    for w in points.windows(2) {
        let ((a0, j0, d0), (a1, j1, d1)) = (w[0], w[1]);
        let secant = (j1 - j0) / (a1 - a0);
        assert!(d0 < secant && secant < d1, "α_1 {a0} → {a1}: J' {d0:e}, secant {secant:e}, J' {d1:e}");
    }
    // the row of α_1 = 2 is the paper's gains over 10 s: the numbers `sensitivity` gives
    let row = table.rows.iter().find(|r| num(&r[a]) == 2.0).unwrap();
    let paper = SpecTexts::from_text(
        util::paper_text().replace("duration: 20.0", "duration: 10.0"),
        &util::root().join("specs/paper_section5.ron"),
    );
    let wrt = paths(&[alpha, "templates.quadrotor.protocol.SlotineLiFormation.k_1"]);
    let s = sensitivity(&paper, &wrt, SensitivityMetric::FormationIntegratedError).unwrap();
    assert_eq!(num(&row[j]), s.value);
    assert_eq!(num(&row[dj]), s.derivatives[0].derivative);
    assert_eq!(num(&row[dk]), s.derivatives[1].derivative);
}

#[test]
fn a_sweep_files_step_like_sensitivity_metric_is_located() {
    let text = "(\n    base: \"../paper_section5.ron\",\n    sensitivity: (of: \"formation_settle_0.05\", wrt: [\"seed\"]),\n)\n";
    let e = cohort::sweep::SweepFile::parse(text.into(), &util::root().join("specs/sweeps/x.ron")).unwrap_err();
    assert_eq!(e.location.line, 3, "{e}");
    assert!(e.message.contains("settle time"), "{e}");
}

/// `cohort sensitivity` prints the table and writes it as CSV; a metric or a path it cannot
/// differentiate is exit code 2 with the reason.
#[test]
fn the_command_prints_writes_and_refuses() {
    use std::process::Command;
    let dir = std::env::temp_dir().join(format!("cohort-sensitivity-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("d.csv");
    let spec = util::root().join("specs/integrator_chains.ron");
    let alpha = format!("{CHAIN}.alpha[0]");
    let out = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["sensitivity", spec.to_str().unwrap(), "--wrt", &alpha, "agents[c0].initial.position[0]", "--check"])
        .args(["--out", csv.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("formation_integrated_error = ") && text.contains("central diff."), "{text}");
    let written = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = written.lines().collect();
    assert_eq!(lines[0], "parameter,value,derivative,finite_difference,relative_difference");
    assert_eq!(lines.len(), 3, "{written}");
    for line in &lines[1..] {
        let rel: f64 = line.rsplit(',').next().unwrap().parse().unwrap();
        assert!(rel <= 1e-6, "{line}");
    }
    for (args, expected) in [
        (vec!["--wrt", &alpha, "--of", "formation_settle_0.01"], "settle time"),
        (vec!["--wrt", "templates.chain.plant.IntegratorChain.order"], "is not a number cohort can differentiate"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_cohort"))
            .args(["sensitivity", spec.to_str().unwrap()])
            .args(&args)
            .args(["--out", csv.to_str().unwrap()])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stderr).into_owned();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {text}");
        assert!(text.contains(expected), "{args:?}: {text}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
