//! Late frames (issue 25): a camera whose pipeline delivers each frame n samples after it was
//! taken (`Noisy`'s `latency_frames`), and the spherical filter that fuses such a frame at the
//! time it was taken (`frame_buffer`, `plugins/src/observers/spherical_kalman/frame_buffer.rs`).

use std::collections::HashMap;

use nalgebra::Vector3;

use cohort::prelude::*;

use crate::util;

/// The paper's observer, as both templates of the paper's spec write it.
const PAPER_OBSERVER: &str =
    "observer: {\"RangeObserver\": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}";

/// The paper scenario with a noise-free 30 Hz camera that delivers each frame `latency` frames
/// late, and every observer `observer`.
fn late_camera(latency: u32, observer: &str) -> String {
    util::paper_variant(&[
        (
            "edge_sensors: [{\"Bearing\": ()}]",
            &format!(
                "edge_sensors: [{{\"Noisy\": (sensor: {{\"Bearing\": ()}}, rate: 30.0, latency_frames: {latency})}}]"
            ),
        ),
        (PAPER_OBSERVER, observer),
    ])
}

/// The filter, fusing frames up to `buffer` frames late.
fn filter(buffer: u32) -> String {
    format!(
        "observer: {{\"SphericalKalman\": (bearing_std: 0.001, initial_range_std: 3.0, velocity_noise: 1e-8, \
         frame_buffer: {buffer})}}"
    )
}

/// At every recorded sample: the true bearing of every observed edge (kept by time), and the
/// bearing on the edge's bus with the time it says it was taken.
#[derive(Default)]
struct Frames {
    edges: Vec<(usize, usize, usize)>,
    bearing: usize,
    taken: usize,
    /// (edge, time in 10 ms) → the true bearing.
    truth: HashMap<(usize, i64), Vector3<f64>>,
    /// (t, edge, the bearing on the bus, when it was taken).
    delivered: Vec<(f64, usize, Vector3<f64>, f64)>,
}

impl Recorder for Frames {
    fn start(&mut self, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        let edge = &net.layouts().edge;
        self.bearing = edge.find("bearing").expect("σ").offset;
        self.taken = edge.find("bearing_taken").expect("the time a frame was taken").offset;
        self.edges = util::observed_agent_edges(net);
        Ok(())
    }

    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        for &(k, i, j) in &self.edges {
            let (own, other) = (net.body(i), net.body(j));
            let truth = (own.rotation.transpose() * (other.position - own.position)).normalize();
            self.truth.insert((k, (t * 100.0).round() as i64), truth);
            let bus = net.edge_bus(k);
            let on_bus = Vector3::from_column_slice(&bus[self.bearing..self.bearing + 3]);
            self.delivered.push((t, k, on_bus, bus[self.taken]));
        }
        Ok(())
    }
}

#[test]
fn a_camera_with_latency_delivers_each_frame_n_samples_after_it_was_taken() {
    // two frames late at 30 Hz: at any t the bus holds frame k − 2, k the latest frame time
    // ≤ t, taken at (k − 2)/30 s, and it is the true bearing of then
    let mut loaded = util::parse(&late_camera(2, &filter(2)));
    loaded.spec.time.duration = 3.0;
    let model = Model::assemble(&loaded).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(model, loaded.spec.time.clone());
    let mut frames = Frames::default();
    sim.run(&mut [&mut frames], |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let mut compared = 0;
    for &(t, k, on_bus, taken) in &frames.delivered {
        let latest = (t * 30.0 + 1e-6).floor();
        let expected = ((latest - 2.0).max(0.0)) / 30.0;
        assert!(
            (taken - expected).abs() < 1e-9,
            "at t = {t} s the frame on the bus was taken at {taken} s, not {expected} s"
        );
        // frames taken at multiples of 0.1 s were taken at a recorded sample
        if let Some(truth) = frames.truth.get(&(k, (taken * 100.0).round() as i64))
            && ((taken * 10.0).round() - taken * 10.0).abs() < 1e-9
        {
            assert!(truth.angle(&on_bus) < 1e-12, "at t = {t} s: {on_bus} against {truth} taken at {taken} s");
            compared += 1;
        }
    }
    assert!(compared > 200, "compared {compared} frames with the truth");
}

#[test]
fn the_filter_fuses_frames_two_frames_late_at_the_time_they_were_taken() {
    // 67 ms of camera latency, no noise. Fused at the time they were taken, the frames give
    // the first target (measured: < 1 cm after 8.98 s, 1.8e-3 m of range error at
    // 20 s; 1.8e-4 m with no latency). Taken as of their delivery (the pseudo-linear filter
    // does), the same frames leave the formation 15 m off.
    let trace = util::run_text(&late_camera(2, &filter(2)));
    trace.assert_complete(20.0);
    let formation = util::max_of((trace.at(12.0)..trace.t.len()).map(|k| trace.max_formation_error(k)));
    let range = trace.max_active_range_error(trace.t.len() - 1);
    println!("fused when taken: formation error over [12, 20] s {formation:.3e} m, range error at 20 s {range:.3e} m");
    assert!(formation < 1e-2, "formation error {formation:e} m over [12, 20] s");
    assert!(range < 1e-2, "range error {range:e} m at 20 s");
    let as_delivered =
        late_camera(2, "observer: {\"PseudoLinearKalman\": (bearing_std: 0.001, initial_range_std: 2.0)}");
    let trace = util::run_text(&as_delivered);
    let last = trace.t.len() - 1;
    let off = trace.max_formation_error(last);
    println!("taken as delivered: formation error {off:.3e} m at {:.2} s", trace.t[last]);
    assert!(off.is_nan() || off >= 100.0 * formation, "as delivered {off} m, when taken {formation} m");
}

#[test]
fn a_buffer_shorter_than_the_camera_latency_is_an_error_that_says_where_and_what_to_do() {
    let err = match Model::assemble(&util::parse(&late_camera(2, &filter(1)))) {
        Ok(_) => panic!("a buffer of 1 frame must not take frames 2 late"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("templates `quadrotor`.observer (SphericalKalman)"), "{err}");
    assert!(err.contains("fuses `bearing` at most 1 frame(s) late"), "{err}");
    assert!(err.contains("2 frame(s) after it was taken") && err.contains("buffer at least 2 frames"), "{err}");
    assert!(err.contains("line ") && err.contains("column "), "located: {err}");
}

#[test]
fn latency_on_a_sensor_without_a_rate_is_an_error_that_says_where() {
    let text = util::paper_variant(&[(
        "edge_sensors: [{\"Bearing\": ()}]",
        "edge_sensors: [{\"Noisy\": (sensor: {\"Bearing\": ()}, latency_frames: 1)}]",
    )]);
    let err = match Model::assemble(&util::parse(&text)) {
        Ok(_) => panic!("latency without frames must be rejected"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("field `latency_frames` is 1") && err.contains("give it a `rate`"), "{err}");
    assert!(err.contains("line ") && err.contains("column "), "located: {err}");
}

/// A second edge sensor, for the test below: the distance to the neighbour.
#[derive(Debug, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
struct ToyRangeSpec {}

struct ToyRange(Signal<f64, EdgeBus>);

#[cohort::plugin("ToyRange")]
impl EdgeSensorSpec for ToyRangeSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeSensor>, BuildError> {
        Ok(Box::new(ToyRange(ctx.write_edge("toy_range")?)))
    }
}

impl EdgeSensor for ToyRange {
    fn measure(&self, _t: f64, own: &BodyState, other: &BodyState, bus: &mut EdgeBus) {
        self.0.set(bus, (other.position - own.position).norm());
    }
}

#[test]
fn a_buffer_on_an_edge_with_two_sampled_sensors_is_an_error_that_names_them() {
    // the buffer keeps the edge's sample times: a second clock on the edge would fill it
    let text = late_camera(1, &filter(1)).replace(
        "rate: 30.0, latency_frames: 1)}]",
        "rate: 30.0, latency_frames: 1)}, {\"Noisy\": (sensor: {\"ToyRange\": ()}, rate: 100.0)}]",
    );
    assert!(text.contains("ToyRange"), "the second sensor is in the spec");
    let err = match Model::assemble(&util::parse(&text)) {
        Ok(_) => panic!("two clocks on a buffered edge must be rejected"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("(SphericalKalman)") && err.contains("has 2 sampled sensors"), "{err}");
    assert!(err.contains("edge_sensors[0]") && err.contains("edge_sensors[1]"), "{err}");
    assert!(err.contains("line ") && err.contains("column "), "located: {err}");
}
