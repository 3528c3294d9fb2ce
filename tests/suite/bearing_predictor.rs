//! The inter-sample bearing predictor (`plugins/src/observers/bearing_predictor.rs`, issue 25):
//! the paper's range observer fed by a 30 Hz camera through it, the predicted bearing against
//! the true one between frames, and the located errors of a predictor that cannot work.

use cohort::prelude::*;

use crate::util;

/// The paper's observer, as both templates of the paper's spec write it.
const PAPER_OBSERVER: &str =
    "observer: {\"RangeObserver\": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}";

/// The paper's observer behind the predictor.
const PREDICTED_PAPER_OBSERVER: &str = "observer: {\"BearingPredictor\": (observer: {\"RangeObserver\": \
     (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)})}";

/// The paper scenario with bearings from a noise-free 30 Hz camera and every observer `observer`.
fn camera_30_hz(observer: &str) -> String {
    util::paper_variant(&[
        ("edge_sensors: [{\"Bearing\": ()}]", "edge_sensors: [{\"Noisy\": (sensor: {\"Bearing\": ()}, rate: 30.0)}]"),
        (PAPER_OBSERVER, observer),
    ])
}

#[test]
fn fed_by_the_predictor_the_paper_observer_forms_from_30_hz_bearings() {
    // Fed the held frames, the paper's observer is 32 m off at 20 s (docs/imperfections.md);
    // fed the prediction (P1)-(P2), it meets the first target: formation error < 1 cm
    // from 12 s on, every range error < 1 cm at 20 s. Measured: < 1 cm after 8.96 s, and
    // 2.5e-7 m of range error at 20 s, as with continuous bearings.
    let text = camera_30_hz(PREDICTED_PAPER_OBSERVER);
    assert_eq!(text.matches("BearingPredictor").count(), 2, "both templates use the predictor");
    let trace = util::run_text(&text);
    trace.assert_complete(20.0);
    let formation = util::max_of((trace.at(12.0)..trace.t.len()).map(|k| trace.max_formation_error(k)));
    let range = trace.max_active_range_error(trace.t.len() - 1);
    println!("formation error over [12, 20] s: {formation:.3e} m; range error at 20 s: {range:.3e} m");
    assert!(formation < 1e-2, "formation error {formation:e} m over [12, 20] s");
    assert!(range < 1e-5, "range error {range:e} m at 20 s");
}

/// The largest angle, after `from`, between the true bearing R(η_i)ᵀ(ξ_j − ξ_i)/|·| of every
/// observed edge and the one on its bus under `signal`, at every recorded sample.
struct BearingError {
    signal: &'static str,
    from: f64,
    offset: usize,
    edges: Vec<(usize, usize, usize)>,
    largest: f64,
}

impl Recorder for BearingError {
    fn start(&mut self, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        self.offset = net.layouts().edge.find(self.signal).expect("the signal is on the edge bus").offset;
        self.edges = util::observed_agent_edges(net);
        Ok(())
    }

    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        if t < self.from {
            return Ok(());
        }
        for &(k, i, j) in &self.edges {
            let (own, other) = (net.body(i), net.body(j));
            let truth = (own.rotation.transpose() * (other.position - own.position)).normalize();
            let bus = net.edge_bus(k);
            let on_bus = nalgebra::Vector3::from_column_slice(&bus[self.offset..self.offset + 3]);
            self.largest = self.largest.max(truth.angle(&on_bus));
        }
        Ok(())
    }
}

/// The largest angle from the truth, after 1 s, of the held frames and of the prediction.
fn bearing_errors(text: &str) -> (f64, f64) {
    let loaded = util::parse(text);
    let model = Model::assemble(&loaded).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(model, loaded.spec.time.clone());
    let error = |signal| BearingError { signal, from: 1.0, offset: 0, edges: Vec::new(), largest: 0.0 };
    let (mut held, mut predicted) = (error("bearing"), error("predicted_bearing"));
    sim.run(&mut [&mut held, &mut predicted], |_| {}).unwrap_or_else(|e| panic!("{e}"));
    (held.largest, predicted.largest)
}

#[test]
fn between_frames_the_predicted_bearing_follows_the_true_one() {
    // At every recorded sample from 1 s to 20 s (100 Hz, most of them between two frames), on
    // every observed edge. Measured: the held frame is up to 8.4 deg off, the prediction 0.0027
    // deg (its error is that of r̂ and of RK4 over a frame).
    let (held, predicted) = bearing_errors(&camera_30_hz(PREDICTED_PAPER_OBSERVER));
    let deg = 180.0 / std::f64::consts::PI;
    println!("largest angle to the true bearing: held {:.4} deg, predicted {:.6} deg", held * deg, predicted * deg);
    assert!(predicted * deg < 0.01, "the prediction is {} deg off", predicted * deg);
    assert!(predicted < held / 100.0, "held {held} rad, predicted {predicted} rad");
}

/// The assembly error of a spec.
fn assembly_error(text: &str) -> String {
    match Model::assemble(&util::parse(text)) {
        Ok(_) => panic!("the spec must be rejected"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_predictor_in_front_of_a_filter_that_updates_at_frames_is_an_error_that_says_what_to_do() {
    let filter = "observer: {\"BearingPredictor\": (observer: {\"SphericalKalman\": \
                  (bearing_std: 0.001, initial_range_std: 3.0, velocity_noise: 1e-8)})}";
    let err = assembly_error(&camera_30_hz(filter));
    assert!(err.contains("templates `quadrotor`.observer (BearingPredictor)"), "{err}");
    assert!(err.contains("observer (SphericalKalman) reads `bearing` at its samples"), "{err}");
    assert!(err.contains("reads the bearing continuously (RangeObserver)"), "{err}");
    assert!(err.contains("line ") && err.contains("column "), "located: {err}");
}

#[test]
fn a_predictor_on_a_continuous_bearing_or_with_a_gain_above_one_is_an_error_that_says_where() {
    let continuous = util::paper_variant(&[(PAPER_OBSERVER, PREDICTED_PAPER_OBSERVER)]);
    let err = assembly_error(&continuous);
    assert!(err.contains("(BearingPredictor)") && err.contains("reads `bearing` at its samples"), "{err}");
    assert!(err.contains("`Noisy` with a `rate`"), "{err}");
    let gain = PREDICTED_PAPER_OBSERVER.replace("(observer:", "(correction_gain: 1.5, observer:");
    let err = assembly_error(&camera_30_hz(&gain));
    assert!(err.contains("field `correction_gain` is 1.5") && err.contains("(0, 1]"), "{err}");
    assert!(err.contains("line ") && err.contains("column "), "located: {err}");
}
