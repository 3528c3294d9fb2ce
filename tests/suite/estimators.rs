//! Range estimators against the paper's observer when the bearings come from a camera
//! (issue 25), with discrete updates at the frames: the Kalman filter in spherical coordinates
//! (`plugins/src/observers/spherical_kalman.rs`) and the pseudo-linear Kalman filter
//! (`plugins/src/observers/pseudo_linear_kalman.rs`).

use nalgebra::{Matrix3, Vector3};

use cohort::prelude::*;

use crate::util;

/// The paper's observer, as both templates of the paper's specs write it.
const PAPER_OBSERVER: &str =
    "observer: {\"RangeObserver\": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}";

/// The paper scenario with bearings sampled at `rate` Hz and every range observer replaced by
/// `observer`.
fn paper_with(rate: f64, observer: &str) -> String {
    util::paper_variant(&[
        (
            "edge_sensors: [{\"Bearing\": ()}]",
            &format!("edge_sensors: [{{\"Noisy\": (sensor: {{\"Bearing\": ()}}, rate: {rate:?})}}]"),
        ),
        (PAPER_OBSERVER, observer),
    ])
}

#[test]
fn the_pseudo_linear_filter_forms_the_formation_from_30_hz_bearings() {
    // the first target: formation error < 1 cm from 12 s on, and every range error
    // < 1 cm at 20 s (the paper's observer, fed the same frames, is 32 m off: docs/imperfections.md)
    let text = paper_with(30.0, "observer: {\"PseudoLinearKalman\": (bearing_std: 0.001, initial_range_std: 2.0)}");
    assert_eq!(text.matches("PseudoLinearKalman").count(), 2, "both templates use the filter");
    let trace = util::run_text(&text);
    trace.assert_complete(20.0);
    let from = trace.at(12.0);
    let formation = util::max_of((from..trace.t.len()).map(|k| trace.max_formation_error(k)));
    let last = trace.t.len() - 1;
    let range = trace.max_active_range_error(last);
    println!("formation error over [12, 20] s: {formation:.3e} m; range error at 20 s: {range:.3e} m");
    assert!(formation < 1e-2, "formation error {formation:e} m over [12, 20] s");
    assert!(range < 1e-2, "range error {range:e} m at 20 s");
}

#[test]
fn the_filter_on_a_continuous_bearing_is_an_error_that_says_where_and_what_to_do() {
    let text = util::paper_variant(&[(
        PAPER_OBSERVER,
        "observer: {\"PseudoLinearKalman\": (bearing_std: 0.001, initial_range_std: 2.0)}",
    )]);
    let err = match cohort::prelude::Model::assemble(&util::parse(&text)) {
        Ok(_) => panic!("a filter on continuous bearings must be rejected"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("templates `quadrotor`.observer (PseudoLinearKalman)"), "{err}");
    assert!(err.contains("reads `bearing` at its samples"), "{err}");
    assert!(err.contains("measures it continuously") && err.contains("`Noisy` with a `rate`"), "{err}");
    assert!(err.contains("line ") && err.contains("column "), "located: {err}");
}

#[test]
fn the_spherical_filter_forms_the_formation_from_30_hz_bearings() {
    // the first target with the filter: formation error < 1 cm from 12 s on, every
    // range error < 1 cm at 20 s
    let filter = "observer: {\"SphericalKalman\": (bearing_std: 0.001, initial_range_std: 3.0, velocity_noise: 1e-8)}";
    let trace = util::run_text(&paper_with(30.0, filter));
    trace.assert_complete(20.0);
    let formation = util::max_of((trace.at(12.0)..trace.t.len()).map(|k| trace.max_formation_error(k)));
    let range = trace.max_active_range_error(trace.t.len() - 1);
    println!("formation error over [12, 20] s: {formation:.3e} m; range error at 20 s: {range:.3e} m");
    assert!(formation < 1e-2, "formation error {formation:e} m over [12, 20] s");
    assert!(range < 1e-2, "range error {range:e} m at 20 s");
}

/// The RMS over the samples in [from, to] of an edge's range error.
fn range_rms(trace: &util::Trace, edge: &util::EdgeTrace, from: f64, to: f64) -> f64 {
    let errors: Vec<f64> = (0..trace.t.len())
        .filter(|&k| trace.t[k] >= from - 1e-9 && trace.t[k] <= to + 1e-9)
        .map(|k| edge.error(k))
        .collect();
    (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt()
}

#[test]
fn in_the_real_world_the_filter_forms_the_formation_where_the_paper_observer_diverges() {
    // specs/paper_section5_real_kalman.ron: 30 Hz, 0.5 deg, gyro noise and bias, 20 ms, 10 %
    // loss, thrust limit. The targets: the run completes; at 20 s the largest formation
    // error is <= 0.1 m for the quadrotors and <= 0.5 m for the AUV; the range RMS over
    // [15, 20] s is <= 0.1 m on quadrotor-quadrotor edges and <= 1 m on edges to the AUV
    // (measured: 0.022 m, 0.142 m, 0.033 m, 0.180 m; the paper's observer stops at 10.6 s,
    // tests/suite/imperfections.rs)
    let root = util::root().join("specs");
    let real = std::fs::read_to_string(root.join("paper_section5_real.ron")).unwrap();
    let kalman = std::fs::read_to_string(root.join("paper_section5_real_kalman.ron")).unwrap();
    let spec_lines = |text: &str| -> Vec<String> {
        text.lines()
            .map(str::trim)
            .filter(|l| {
                !l.is_empty() && !l.starts_with("//") && !l.starts_with("name:") && !l.starts_with("description:")
            })
            .map(|l| if l.starts_with("observer:") { "observer".to_string() } else { l.to_string() })
            .collect()
    };
    assert_eq!(spec_lines(&real), spec_lines(&kalman), "the two real-world specs differ only in their observers");
    assert_eq!(kalman.matches("observer: {\"SphericalKalman\"").count(), 2);

    let trace = util::run_text(&kalman);
    trace.assert_complete(20.0);
    let last = trace.t.len() - 1;
    let quads =
        util::max_of(trace.agents.iter().filter(|a| a.name.starts_with("uav")).map(|a| a.formation_error[last]));
    let auv = trace.agent("auv5").formation_error[last];
    let rms = |to_auv: bool| {
        util::max_of(
            trace
                .edges
                .iter()
                .filter(|e| (e.receiver == "auv5" || e.sender == "auv5") == to_auv)
                .map(|e| range_rms(&trace, e, 15.0, 20.0)),
        )
    };
    let (rms_quads, rms_auv) = (rms(false), rms(true));
    println!(
        "at 20 s: formation {quads:.3} m (quadrotors), {auv:.3} m (AUV); range RMS over [15, 20] s: {rms_quads:.3} m, {rms_auv:.3} m"
    );
    assert!(quads <= 0.1, "quadrotors' formation error {quads} m at 20 s");
    assert!(auv <= 0.5, "the AUV's formation error {auv} m at 20 s");
    assert!(rms_quads <= 0.1, "range RMS {rms_quads} m on quadrotor-quadrotor edges");
    assert!(rms_auv <= 1.0, "range RMS {rms_auv} m on edges to the AUV");
}

/// The normalised estimation error squared eᵀ Σ⁻¹ e of every observed edge at chosen times,
/// e = ζ − ζ̂ in the receiver's body frame and Σ the filter's `relative_position_covariance`.
#[derive(Default)]
struct Nees {
    times: Vec<f64>,
    /// Per time, the mean over the edges.
    mean: Vec<f64>,
    edges: Vec<(usize, usize, usize)>,
    estimate: usize,
    covariance: usize,
}

impl Recorder for Nees {
    fn start(&mut self, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        let edge = &net.layouts().edge;
        self.estimate = edge.find("relative_position").expect("ζ̂").offset;
        self.covariance = edge.find("relative_position_covariance").expect("Σ").offset;
        self.edges = util::observed_agent_edges(net);
        Ok(())
    }

    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        if !self.times.iter().any(|s| (s - t).abs() < 1e-9) {
            return Ok(());
        }
        let mut sum = 0.0;
        for &(k, i, j) in &self.edges {
            let (own, other) = (net.body(i), net.body(j));
            let truth = own.rotation.transpose() * (other.position - own.position);
            let bus = net.edge_bus(k);
            let estimate = Vector3::from_column_slice(&bus[self.estimate..self.estimate + 3]);
            let sigma = Matrix3::from_column_slice(&bus[self.covariance..self.covariance + 9]);
            let e = truth - estimate;
            let inverse = sigma.try_inverse().expect("a positive covariance");
            sum += (e.transpose() * inverse * e)[0];
        }
        self.mean.push(sum / self.edges.len() as f64);
        Ok(())
    }
}

/// The mean over 20 seeds of each run's mean NEES at 1, 2, 5 and 10 s of the paper's scenario
/// with `camera` and every observer `filter`, asserted in the 95 % interval for 20 runs.
fn assert_consistent_over_20_seeds(camera: &str, filter: &str) {
    // Consistent, each edge's NEES is chi-square with 3 degrees of freedom; its mean over
    // N = 20 independent runs lies in [chi2_0.025(3N), chi2_0.975(3N)] / N = [40.48, 83.30] / 20
    // = [2.02, 4.17] with probability 0.95. Averaging over the edges of a run first keeps the
    // mean 3 and shrinks the spread (the interval for fully correlated edges is the widest), so
    // the test is a 95 % one or stricter at each time.
    let base = util::paper_variant(&[("edge_sensors: [{\"Bearing\": ()}]", camera), (PAPER_OBSERVER, filter)]);
    let times = [1.0, 2.0, 5.0, 10.0];
    let (low, high) = (40.482 / 20.0, 83.298 / 20.0);
    let runs: Vec<Vec<f64>> = (1..=20)
        .map(|seed| {
            let text = base.replacen("(\n    name:", &format!("(\n    seed: {seed},\n    name:"), 1);
            assert!(text.contains(&format!("seed: {seed},")), "the seed is written");
            let mut loaded = util::parse(&text);
            loaded.spec.time.duration = 10.0;
            let model = Model::assemble(&loaded).unwrap_or_else(|e| panic!("{e}"));
            let mut sim = Simulation::new(model, loaded.spec.time.clone());
            let mut nees = Nees { times: times.to_vec(), ..Default::default() };
            sim.run(&mut [&mut nees], |_| {}).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            assert_eq!(nees.mean.len(), times.len(), "seed {seed} sampled every time");
            nees.mean
        })
        .collect();
    for (k, t) in times.iter().enumerate() {
        let anees = runs.iter().map(|r| r[k]).sum::<f64>() / runs.len() as f64;
        println!("t = {t} s: mean NEES {anees:.3} (95 % interval [{low:.3}, {high:.3}])");
        assert!(anees >= low && anees <= high, "at t = {t} s the mean NEES is {anees}, outside [{low}, {high}]");
    }
}

#[test]
fn the_filter_is_consistent_its_nees_over_20_seeds_lies_in_the_95_percent_chi_square_interval() {
    // The paper's scenario with a 30 Hz camera of 0.5 deg noise, where the filter's model holds
    // (exact velocities). Measured: 3.58, 3.24, 2.94, 3.18 (in ln r; in 1/r one run of the 20
    // flips a quadrotor at 0.55 s).
    assert_consistent_over_20_seeds(
        "edge_sensors: [{\"Noisy\": (sensor: {\"Bearing\": ()}, rate: 30.0, \
         noise: [(signal: \"bearing\", model: Direction(std_deg: 0.5))])}]",
        "observer: {\"SphericalKalman\": (bearing_std: 0.008727, initial_range_std: 3.0, velocity_noise: 1e-8)}",
    );
}

#[test]
fn with_frames_a_frame_late_the_filter_stays_consistent() {
    // The same camera delivering each frame 33 ms late, fused at the time it was taken
    // ((D1)-(D4), `frame_buffer: 1`). Measured: 3.90, 3.57, 3.12, 3.36, a little above the
    // on-time filter (the velocity noise of (D4) is taken as independent of the error it is
    // part of). Two frames late, 2 of the same 20 seeds flip the AUV before 1 s in this
    // scenario without thrust limits (docs/estimators.md).
    assert_consistent_over_20_seeds(
        "edge_sensors: [{\"Noisy\": (sensor: {\"Bearing\": ()}, rate: 30.0, latency_frames: 1, \
         noise: [(signal: \"bearing\", model: Direction(std_deg: 0.5))])}]",
        "observer: {\"SphericalKalman\": (bearing_std: 0.008727, initial_range_std: 3.0, velocity_noise: 1e-8, \
         frame_buffer: 1)}",
    );
}

#[test]
fn a_filter_with_no_velocity_noise_is_an_error_that_says_where() {
    let text = paper_with(
        30.0,
        "observer: {\"SphericalKalman\": (bearing_std: 0.001, initial_range_std: 3.0, velocity_noise: 0.0)}",
    );
    let err = match Model::assemble(&util::parse(&text)) {
        Ok(_) => panic!("a zero noise intensity must be rejected"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("velocity_noise"), "{err}");
    assert!(err.contains("SphericalKalman") && err.contains("line ") && err.contains("column "), "located: {err}");
}
