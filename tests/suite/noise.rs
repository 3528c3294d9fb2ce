//! Sensor noise and sampling (`Noisy`): the same seed gives the same run, on any number of
//! threads; zero noise changes nothing; sampled values are held between samples; and the
//! paper's range observer under bearing noise (issue 9's study, numbers in docs/imperfections.md).

use crate::util;

use cohort::prelude::*;

const BEARING: &str = r#"edge_sensors: [{"Bearing": ()}]"#;

/// The paper's spec with every bearing sampled at `rate` Hz with tangent-plane noise of `deg`.
fn noisy_bearings(rate: f64, deg: f64, extra: &[(&str, &str)]) -> String {
    let noisy = format!(
        r#"edge_sensors: [{{"Noisy": (sensor: {{"Bearing": ()}}, rate: {rate:?}, noise: [(signal: "bearing", model: Direction(std_deg: {deg:?}))])}}]"#
    );
    let mut r = vec![(BEARING, noisy.as_str())];
    r.extend_from_slice(extra);
    util::paper_variant(&r)
}

fn final_state(text: &str, threads: usize) -> Vec<f64> {
    let loaded = util::parse(text);
    let net = Model::assemble(&loaded).unwrap();
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    sim.set_threads(Threads::Exactly(threads)).unwrap();
    let mut summary = SummaryRecorder::new("t", loaded.spec.report.clone());
    sim.run(&mut [&mut summary], |_| {}).unwrap();
    sim.state().to_vec()
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn zero_noise_without_a_rate_is_the_ideal_run_bit_for_bit() {
    let wrapped = util::paper_variant(&[
        (
            BEARING,
            r#"edge_sensors: [{"Noisy": (sensor: {"Bearing": ()}, noise: [(signal: "bearing", model: Direction(std_deg: 0.0))])}]"#,
        ),
        (
            r#"sensors: [{"Attitude": ()}, {"AngularRate": ()}, {"BodyVelocity": ()}]"#,
            r#"sensors: [{"Noisy": (sensor: {"Attitude": ()}, noise: [(signal: "euler", model: Gaussian(std: 0.0))])}, {"AngularRate": ()}, {"BodyVelocity": ()}]"#,
        ),
    ]);
    let short = |t: &str| t.replace("duration: 20.0", "duration: 3.0");
    assert_eq!(bits(&final_state(&short(&wrapped), 1)), bits(&final_state(&short(&util::paper_text()), 1)));
}

#[test]
fn the_same_seed_gives_the_same_run_on_any_number_of_threads_and_another_seed_another() {
    let text = noisy_bearings(30.0, 0.5, &[("duration: 20.0", "duration: 2.0")]);
    let with_seed =
        |s: u64| text.replacen("name: \"paper_section5\",", &format!("name: \"paper_section5\", seed: {s},"), 1);
    let a = final_state(&with_seed(1), 1);
    assert_eq!(bits(&a), bits(&final_state(&with_seed(1), 1)));
    assert_eq!(bits(&a), bits(&final_state(&with_seed(1), 2)));
    assert_ne!(bits(&a), bits(&final_state(&with_seed(2), 1)));
}

/// A bearing sampled at 30 Hz and recorded every millisecond changes only at t_k = k/30: it is
/// held, exactly, between samples, though the vehicles move.
#[test]
fn a_sampled_bearing_is_held_between_samples() {
    let text = noisy_bearings(
        30.0,
        0.5,
        &[("duration: 20.0", "duration: 0.5"), ("sample_period: 0.01", "sample_period: 0.001")],
    );
    let loaded = util::parse(&text);
    let net = Model::assemble(&loaded).unwrap();
    let bearing = net.layouts().edge.find("bearing").unwrap().offset;
    let first = &net.topologies()[net.schedule().graph_at(0.0)];
    let edge = (0..net.edge_count()).find(|&e| first.edge_active(e) && !net.edges()[e].from_reference).unwrap();
    struct Bearings(usize, usize, Vec<(f64, [f64; 3])>);
    impl Recorder for Bearings {
        fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
            let b = &net.edge_bus(self.0)[self.1..self.1 + 3];
            self.2.push((t, [b[0], b[1], b[2]]));
            Ok(())
        }
    }
    let mut rec = Bearings(edge, bearing, Vec::new());
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    sim.run(&mut [&mut rec], |_| {}).unwrap();
    let clock = SampleClock::from_rate(30.0);
    let mut changes = 0;
    for w in rec.2.windows(2) {
        let ((_, a), (t1, b)) = (w[0], w[1]);
        let same_sample = clock.index_at(w[0].0) == clock.index_at(t1);
        if same_sample {
            assert_eq!(a, b, "the bearing changed inside a sample interval, at {t1}");
        } else if a != b {
            changes += 1;
        }
    }
    assert_eq!(changes, 15, "one new bearing per sample: t_1 .. t_15 in (0, 0.5]");
}

/// The steady errors over [15, 20] s of a run that must reach 20 s.
fn steady_errors(text: &str) -> (f64, f64) {
    util::steady_errors(text, 15.0).unwrap_or_else(|(t, e)| panic!("the run stopped at {t} s: {e}"))
}

/// Whether `got` is within `share` of `want` (both relative).
fn near(got: f64, want: f64, share: f64) -> bool {
    (got - want).abs() <= share * want
}

/// Issue 9: how fast the paper's observers need their bearings. Bearings sampled and held
/// while the gyro and the velocities stay continuous break identity (18) (r Φ = a + α b holds for
/// the exact bearing only), and the sliding term turns the mismatch into range error: held for
/// 1 ms (1 kHz, the step) the formation is 1.46 m off at 20 s; at 4 kHz it forms (0.01 m at
/// 9.65 s, range error 3.4 mm at the end). At 30 Hz the run ends 32 m off.
#[test]
fn the_observers_need_bearings_at_kilohertz_rates() {
    let at = |rate: f64| steady_errors(&noisy_bearings(rate, 0.0, &[]));
    let (slow, fast) = (at(1000.0), at(4000.0));
    println!("1 kHz: range RMS {:.4} m, formation {:.4} m; 4 kHz: {:.4} m, {:.4} m", slow.0, slow.1, fast.0, fast.1);
    assert!(slow.1 > 0.5 && slow.1 < 3.0, "{slow:?}");
    assert!(fast.1 < 0.01 && fast.0 < 0.01, "{fast:?}");
    // the measured values (docs/imperfections.md), within 10 %: 1 kHz 1.48 m RMS range error and
    // 1.46 m formation error; 4 kHz 3.4 mm and 5.3 mm
    assert!(near(slow.0, 1.48, 0.1) && near(slow.1, 1.46, 0.1), "{slow:?}");
    assert!(near(fast.0, 3.4e-3, 0.1) && near(fast.1, 5.3e-3, 0.1), "{fast:?}");
}

/// Issue 9: the range observer under bearing noise of 0.1, 0.5 and 1 degree (bearings at 4 kHz,
/// the rate at which it forms without noise). The steady range error grows with the noise, and
/// even 0.1° ruins it (8.6 m RMS over [15, 20] s, formation 10 m off; at 0.5° and 1° a vehicle
/// pitches through 90° before 20 s, seed 0): in the steady formation the bearings hardly move,
/// so Φ of (18), a high-pass filter of σ, is mostly noise, and the sign term of (19) pushes r̂ by
/// ±γ on that noise's sign. A softer sign (tanh(100)) does not help: it also weakens the
/// correction, and at 0.5° a quadrotor pitches through 90° with it too.
#[test]
fn the_steady_range_error_grows_with_the_bearing_noise() {
    let mut rows = Vec::new();
    for &deg in &[0.0, 0.1, 0.5, 1.0] {
        let e = util::steady_errors(&noisy_bearings(4000.0, deg, &[]), 15.0);
        println!("noise {deg}°: {e:?}");
        rows.push(e);
    }
    let soft = util::steady_errors(&noisy_bearings(4000.0, 0.5, &[("sign: Tanh(1000.0)", "sign: Tanh(100.0)")]), 15.0);
    println!("noise 0.5°, tanh(100): {soft:?}");
    // no noise and 0.1° run their 20 s; the range error grows from 3.4 mm (formation 5.3 mm) to
    // 8.6 m (formation 10.2 m), the measured values of docs/imperfections.md, within 10 %
    let (none, small) = (rows[0].clone().expect("no noise runs 20 s"), rows[1].clone().expect("0.1° runs 20 s"));
    assert!(none.0 < 0.01 && small.0 > 1.0 && small.0 > none.0, "{rows:?}");
    assert!(near(none.0, 3.4e-3, 0.1) && near(none.1, 5.3e-3, 0.1), "no noise: {none:?}");
    assert!(near(small.0, 8.6, 0.1) && near(small.1, 10.2, 0.1), "0.1°: {small:?}");
    // at 0.5° and 1°, and at 0.5° with the softer sign, a quadrotor pitches through 90° and the run
    // stops there (measured: 10.32 s, 15.39 s and 15.26 s; bound ±0.5 s): a stopped run is the
    // worst outcome, not a number that "grows"
    let stopped = [(&rows[2], 10.32, "0.5°"), (&rows[3], 15.39, "1°"), (&soft, 15.26, "0.5°, tanh(100)")];
    for (outcome, measured, what) in stopped {
        let Err((t, e)) = outcome else { panic!("{what}: the run did not stop: {outcome:?}") };
        assert!(e.contains("singularity of its roll-pitch-yaw angles"), "{what}: {e}");
        assert!((t - measured).abs() < 0.5, "{what}: stopped at {t} s");
    }
}
