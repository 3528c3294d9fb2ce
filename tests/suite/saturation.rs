//! Actuator saturation on the paper's scenario: `specs/studies/thrust_limit.ron` holds the
//! quadrotors' thrust to 1.5 times their weight (14.715 N; the ideal run asks for up to 19.08 N
//! in its first 0.3 s). The numbers asserted here were measured on this machine and are those of
//! `docs/imperfections.md`; every run is deterministic, so the tolerances only allow for another
//! platform's last bits.

use crate::util;

use cohort::prelude::*;
use cohort::record::Summary;

const QUADROTORS: [&str; 4] = ["uav1", "uav2", "uav3", "uav4"];
/// 1.5 m |g| for m = 1 kg, g = 9.81 m/s², N.
const THRUST_MAX: f64 = 1.5 * 9.81;

/// Per sample: each agent's applied thrust, saturation flag (NaN without a limiter) and
/// formation error, and the whole state vector.
#[derive(Default)]
struct Histories {
    t: Vec<f64>,
    names: Vec<String>,
    thrust: Vec<Vec<f64>>,
    flag: Vec<Vec<f64>>,
    error: Vec<Vec<f64>>,
    states: Vec<Vec<f64>>,
    thrust_at: usize,
    flag_at: Option<usize>,
}

impl Histories {
    fn agent(&self, name: &str) -> usize {
        self.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no agent {name}"))
    }
}

impl Recorder for Histories {
    fn start(&mut self, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        self.names = net.agent_names().to_vec();
        let agent = &net.layouts().agent;
        self.thrust_at = agent.find("actuation").expect("vehicles read `actuation`").offset;
        self.flag_at = agent.find("actuator_saturated").map(|e| e.offset);
        let n = self.names.len();
        (self.thrust, self.flag, self.error) = (vec![Vec::new(); n], vec![Vec::new(); n], vec![Vec::new(); n]);
        Ok(())
    }

    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        let x = net.x();
        self.t.push(t);
        for i in 0..self.names.len() {
            let bus = net.agent_bus(i);
            self.thrust[i].push(bus[self.thrust_at]);
            let limited = self.flag_at.is_some() && net.agent_writes(i, "actuator_saturated");
            self.flag[i].push(if limited { bus[self.flag_at.unwrap_or(0)] } else { f64::NAN });
            self.error[i].push(net.formation_error(i, t).map(|e| e.norm()).unwrap_or(f64::NAN));
        }
        self.states.push(x.to_vec());
        Ok(())
    }
}

fn run(loaded: &LoadedSpec) -> (Histories, Summary) {
    let net = Model::assemble(loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    let mut histories = Histories::default();
    let mut summary = SummaryRecorder::new(loaded.name(), loaded.spec.report.clone());
    sim.run(&mut [&mut histories, &mut summary], |_| {}).unwrap_or_else(|e| panic!("the run completes: {e}"));
    assert_eq!(histories.t.last(), Some(&loaded.spec.time.duration), "the run reached its end");
    (histories, summary.into_summary().expect("a summary"))
}

fn study() -> LoadedSpec {
    load_spec(util::root().join("specs/studies/thrust_limit.ron")).unwrap_or_else(|e| panic!("{e}"))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

fn settle(s: &Summary, tolerance: f64) -> f64 {
    let f = s.formation.iter().find(|f| f.tolerance == tolerance).expect("the report's tolerance");
    f.after.expect("the formation settles")
}

/// The quadrotors' inner loop of the paper spec, wrapped in limits.
fn paper_with_limits(limits: &str) -> String {
    let cascade = "inner_loop: {\"AttitudeCascade\": (\n                lambda_1: 3.0, k_3: 20.0,\n                lambda_2: 3.0, k_4: 20.0,\n                sign: Tanh(50.0),\n                desired_rate: DirtyDerivative(time_constant: 0.01),\n            )},";
    let wrapped = format!(
        "inner_loop: {{\"ActuatorLimits\": (inner: {{\"AttitudeCascade\": (lambda_1: 3.0, k_3: 20.0, lambda_2: 3.0, k_4: 20.0, sign: Tanh(50.0), desired_rate: DirtyDerivative(time_constant: 0.01))}}, {limits})}},"
    );
    let text = util::paper_text();
    assert_eq!(text.matches(cascade).count(), 1, "the quadrotor's cascade, once");
    text.replace(cascade, &wrapped)
}

#[test]
fn thrust_held_to_one_and_a_half_weights_saturates_briefly_and_the_formation_still_forms() {
    let (limited, s) = run(&study());
    let (ideal, s_ideal) = run(&util::parse(&util::paper_text()));
    assert_eq!(limited.t, ideal.t);

    // the time each quadrotor spent saturated (measured: 0.105, 0.305, 0.295, 0.205 s, each from
    // t = 0, when every quadrotor asks for more than 14.715 N to climb 0.5 to 3 m), within one
    // sample; the AUV has no limiter and raises nothing
    let expected = [("uav1", 0.105, 0.10), ("uav2", 0.305, 0.30), ("uav3", 0.295, 0.29), ("uav4", 0.205, 0.20)];
    assert_eq!(s.flags.len(), 4, "{:?}", s.flags);
    for (name, time, last) in expected {
        let f = s.flags.iter().find(|f| f.agent == name && f.flag == "actuator_saturated").expect("raised");
        assert!(close(f.time_raised, time, 0.011), "{name} saturated for {} s", f.time_raised);
        assert!(close(f.last, last, 0.011), "{name} last saturated at {} s", f.last);
        assert_eq!(f.first, 0.0);
        // the summary's time is the trapezoidal integral of the flag over the samples
        let flag = &limited.flag[limited.agent(name)];
        let integral: f64 =
            (1..limited.t.len()).map(|k| 0.5 * (limited.t[k] - limited.t[k - 1]) * (flag[k - 1] + flag[k])).sum();
        assert!(close(f.time_raised, integral, 1e-12), "{name}: {} vs {integral}", f.time_raised);
        assert_eq!(f.samples, flag.iter().filter(|&&v| v == 1.0).count() as u64);
    }

    // the applied thrust never exceeds the limit, and reaches it; the largest demand beyond it is
    // reported (uav1's at t = 0 is the ideal run's first demand, 16.092 N, less 14.715 N)
    for name in QUADROTORS {
        let a = &s.agents[limited.agent(name)];
        assert_eq!(a.peak_inputs["thrust"], THRUST_MAX, "{name}");
        assert!(limited.thrust[limited.agent(name)].iter().all(|&f| f <= THRUST_MAX));
    }
    let uav1 = limited.agent("uav1");
    assert!(close(s.agents[uav1].peaks["thrust_excess"], ideal.thrust[uav1][0] - THRUST_MAX, 1e-12));
    assert!(close(s.agents[uav1].peaks["thrust_excess"], 1.3771, 1e-4));
    let excess: Vec<f64> = QUADROTORS.iter().map(|n| s.agents[limited.agent(n)].peaks["thrust_excess"]).collect();
    for (got, want) in excess.iter().zip([1.3771, 3.2132, 1.1583, 0.5321]) {
        assert!(close(*got, want, 1e-3), "thrust excess {excess:?}");
    }
    assert_eq!(s.agents[limited.agent("uav2")].peaks["torque_excess"], 0.0, "no torque limit");

    // the formation still forms: at the end every error is 3.5e-4 m as in the ideal run (the
    // circle's steady lag), and it settles 0.14 s sooner (5 cm: 6.92 s against 7.06 s; 1 cm: 8.82
    // against 8.96 s; the AUV, the slowest, is the one that settles sooner)
    let last = limited.t.len() - 1;
    for i in 0..limited.names.len() {
        assert!(limited.error[i][last] < 4e-4, "{}: {}", limited.names[i], limited.error[i][last]);
        assert!(close(limited.error[i][last], ideal.error[i][last], 1e-7));
    }
    assert!(close(settle(&s, 0.05), 6.92, 0.015) && close(settle(&s_ideal, 0.05), 7.06, 0.015));
    assert!(close(settle(&s, 0.01), 8.82, 0.015) && close(settle(&s_ideal, 0.01), 8.96, 0.015));

    // the transient: the limit changes a quadrotor's formation error by at most 6.9 cm (uav2 at
    // 0.57 s, which is held longest), and the AUV's, which follows them, by 16 cm (at 0.50 s)
    let largest_change = |name: &str| {
        let i = limited.agent(name);
        (0..=last)
            .map(|k| ((limited.error[i][k] - ideal.error[i][k]).abs(), limited.t[k]))
            .fold((0.0, 0.0), |m: (f64, f64), v| if m.0.is_nan() || v.0.is_nan() || v.0 > m.0 { v } else { m })
    };
    let (uav2, at) = largest_change("uav2");
    assert!(close(uav2, 0.0686, 0.002) && close(at, 0.57, 0.015), "uav2: {uav2} m at {at} s");
    for name in ["uav1", "uav3", "uav4"] {
        assert!(largest_change(name).0 < uav2, "{name}");
    }
    let (auv, at) = largest_change("auv5");
    assert!(close(auv, 0.164, 0.003) && close(at, 0.50, 0.015), "auv5: {auv} m at {at} s");
}

#[test]
fn limits_beyond_every_demand_give_the_ideal_runs_bits() {
    // the ideal run asks at most 19.08 N and 0.28 N m of a quadrotor
    let text = paper_with_limits("thrust_min: Newtons(-1e6), thrust_max: Weight(1e5), torque_max: (1e3, 1e3, 1e3)");
    let (limited, s) = run(&util::parse(&text));
    let (ideal, _) = run(&util::parse(&util::paper_text()));
    assert_eq!((limited.states.len(), ideal.states.len()), (2001, 2001));
    assert_eq!(limited.states[0].len(), ideal.states[0].len(), "no state is added without a rate limit");
    for (k, (a, b)) in limited.states.iter().zip(&ideal.states).enumerate() {
        let same = a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "the states differ at t = {} s", limited.t[k]);
    }
    assert!(s.flags.is_empty(), "{:?}", s.flags);
    for name in QUADROTORS {
        let peaks = &s.agents[limited.agent(name)].peaks;
        assert_eq!((peaks["thrust_excess"], peaks["torque_excess"], peaks["thrust_lag"]), (0.0, 0.0, 0.0));
    }
}

#[test]
fn a_thrust_rate_limit_ramps_the_thrust_at_its_bound() {
    // 1.5 weights and 20 N/s: the thrust then changes at most 20 N/s between samples (measured:
    // exactly 20.0 N/s for uav2, uav3 and uav4, 16.4 N/s for uav1, which drops from the bound
    // first), the quadrotors stay saturated longer (uav4 0.475 s, not 0.205 s) and the
    // formation settles as with the thrust bound alone
    let (h, s) = run(&util::parse(&paper_with_limits("thrust_max: Weight(1.5), thrust_rate_max: 20.0")));
    let (plain, _) = run(&util::parse(&paper_with_limits("thrust_max: Weight(1.5)")));
    for name in QUADROTORS {
        let i = h.agent(name);
        assert_eq!(h.thrust[i][0], THRUST_MAX, "{name}: s(0) is the bounded demand at t = 0");
        let slope =
            util::max_of((1..h.t.len()).map(|k| (h.thrust[i][k] - h.thrust[i][k - 1]).abs() / (h.t[k] - h.t[k - 1])));
        assert!(slope <= 20.0 * (1.0 + 1e-9), "{name} ramps at {slope} N/s");
        assert!(name == "uav1" || slope > 20.0 * (1.0 - 1e-9), "{name} ramps at {slope} N/s");
        // uav1 drops from the bound first: measured 16.4 N/s, bound ±2 %
        assert!(name != "uav1" || close(slope, 16.4, 0.02 * 16.4), "{name} ramps at {slope} N/s");
    }
    let times: Vec<f64> =
        QUADROTORS.iter().map(|n| s.flags.iter().find(|f| f.agent == *n).map_or(0.0, |f| f.time_raised)).collect();
    for (got, want) in times.iter().zip([0.105, 0.435, 0.555, 0.475]) {
        assert!(close(*got, want, 0.011), "saturated for {times:?} s");
    }
    assert!(close(settle(&s, 0.05), 6.92, 0.015) && close(settle(&s, 0.01), 8.82, 0.015));
    // the lag τ_a = 10 ms changes the end by less than a micrometre
    let last = h.t.len() - 1;
    for i in 0..h.names.len() {
        assert!(close(h.error[i][last], plain.error[i][last], 1e-6), "{}", h.names[i]);
    }
}

#[test]
fn a_wrong_limit_is_refused_where_it_is_written() {
    let text = paper_with_limits("thrust_min: Weight(2.0), thrust_max: Weight(1.5)");
    let loaded = util::parse(&text);
    let e = Model::assemble(&loaded).err().expect("refused").to_string();
    assert!(e.contains("field `thrust_min` must be below `thrust_max` (14.715 N), got 19.62 N"), "{e}");
    let line = text.lines().position(|l| l.contains("thrust_min: Weight(2.0)")).unwrap() + 1;
    assert!(e.contains(&format!("(line {line}, column")), "line {line} in {e}");
    // an error of the wrapped loop names its field under `inner`
    let text = paper_with_limits("thrust_max: Weight(1.5)")
        .replace("lambda_1: 3.0, k_3: 20.0, lambda_2", "lambda_1: -3.0, k_3: 20.0, lambda_2");
    let e = Model::assemble(&util::parse(&text)).err().expect("refused").to_string();
    assert!(e.contains("field `inner.lambda_1` must be a positive number, got -3"), "{e}");
}
