//! Imperfect links (`topology: (link: (...))`): packets at a rate, delays and losses. The ages
//! of the messages are what the models say; the same seed gives the same run on any number of
//! threads; and the paper's claims under delay (Remark 5) and loss, as issue 9 asks (numbers in
//! docs/imperfections.md).

use crate::util;

use cohort::prelude::*;

/// The paper's spec with `link` as every edge's link.
fn paper_with_link(link: &str, extra: &[(&str, &str)]) -> String {
    let topology = format!("    topology: (link: {link},");
    let mut r = vec![("    topology: (", topology.as_str())];
    r.extend_from_slice(extra);
    util::paper_variant(&r)
}

/// At every sample: (t, message age, packet lost) of every edge between agents that a link
/// serves, with the network's traffic at the end.
struct Ages(Vec<(f64, f64, f64)>);

impl Recorder for Ages {
    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        let age = net.layouts().edge.find("message_age").unwrap().offset;
        let lost = net.layouts().edge.find("packet_lost").unwrap().offset;
        for (e, info) in net.edges().iter().enumerate() {
            if !info.from_reference && net.edge_active(e) {
                self.0.push((t, net.edge_bus(e)[age], net.edge_bus(e)[lost]));
            }
        }
        Ok(())
    }
}

fn ages(text: &str) -> (Vec<(f64, f64, f64)>, Model) {
    let loaded = util::parse(text);
    let net = Model::assemble(&loaded).unwrap();
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    let mut rec = Ages(Vec::new());
    sim.run(&mut [&mut rec], |_| {}).unwrap();
    let net = Model::assemble(&loaded).unwrap();
    (rec.0, net)
}

#[test]
fn an_ideal_link_is_the_ideal_run() {
    let loaded = util::parse(&paper_with_link("(delay: Constant(0.0), loss: None)", &[]));
    assert!(!Model::assemble(&loaded).unwrap().has_links());
    let loaded = util::parse(&paper_with_link("(loss: Bernoulli(0.0))", &[]));
    assert!(Model::assemble(&loaded).unwrap().has_links(), "a zero loss is still a link: packets every step");
}

/// A constant delay of 20 ms with packets every step (1 ms): at every sample after 20 ms the
/// message an edge holds is exactly 20 ms old (a sample is a step's start, where packets arrive).
#[test]
fn a_constant_delay_gives_messages_of_that_age() {
    let (rows, _) = ages(&paper_with_link("(delay: Constant(0.02))", &[("duration: 20.0", "duration: 2.0")]));
    // 201 samples (every 10 ms over 2 s) of the 4 active edges between agents (a spanning tree of 5)
    assert_eq!(rows.len(), 201 * 4);
    for &(t, age, lost) in &rows {
        let expected = if t < 0.02 { t } else { 0.02 };
        assert!((age - expected).abs() < 1e-9, "age {age} at {t}");
        assert_eq!(lost, 0.0);
    }
}

/// Packets at 50 Hz with no delay: an edge's message is at most one packet period old (plus
/// the step in which it arrives), and the age is a sawtooth of period 20 ms.
#[test]
fn packets_at_a_rate_age_in_a_sawtooth() {
    let (rows, _) = ages(&paper_with_link("(rate: 50.0)", &[("duration: 20.0", "duration: 2.0")]));
    assert_eq!(rows.len(), 201 * 4);
    let max = util::max_of(rows.iter().map(|r| r.1));
    assert!((max - 0.02).abs() < 1e-9, "{max}");
    // packet m, sent at t_m = m/50, is used from t_m + 1 ms (the next step) until t_m + 21 ms:
    // a sample at phase φ = t − t_m sees it φ old, except at φ = 0, where packet m − 1 is 20 ms old
    let later: Vec<_> = rows.iter().filter(|r| r.0 > 0.03).collect();
    assert_eq!(later.len(), 197 * 4, "the samples from 0.04 s on");
    for &&(t, age, _) in &later {
        let phase = t - (t * 50.0 + 1e-6).floor() / 50.0;
        let expected = if phase < 5e-4 { 0.02 } else { phase };
        assert!((age - expected).abs() < 1e-9, "age {age} at {t}");
    }
}

/// Bernoulli loss p with packets every step h and no delay: a packet sent at t_m is used from
/// t_m + h unless lost, so the age at a step's start is h (1 + G), G geometric: E[age] = h/(1−p).
/// Over 20 s the loss fraction is p within 5 standard errors, and the mean age h/(1−p) within
/// 3 % (the ages at 10 ms samples are nearly independent: a loss run of 10 steps has p^10 ≈ 10^-7).
#[test]
fn bernoulli_loss_loses_its_fraction_and_ages_messages_geometrically() {
    let p = 0.2;
    let (rows, _) = ages(&paper_with_link(&format!("(loss: Bernoulli({p}))"), &[]));
    assert_eq!(rows.len(), 2001 * 4);
    let later: Vec<f64> = rows.iter().filter(|r| r.0 > 0.0).map(|r| r.1).collect();
    let mean = later.iter().sum::<f64>() / later.len() as f64;
    let h = 0.001;
    assert!((mean - h / (1.0 - p)).abs() < 0.03 * h / (1.0 - p), "mean age {mean} vs {}", h / (1.0 - p));
    let lost = rows.iter().filter(|r| r.2 == 1.0).count() as f64 / rows.len() as f64;
    assert!((lost - p).abs() < 5.0 * (p * (1.0 - p) / rows.len() as f64).sqrt(), "{lost}");
}

fn final_state(text: &str, threads: usize) -> Vec<u64> {
    let loaded = util::parse(text);
    let net = Model::assemble(&loaded).unwrap();
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    sim.set_threads(Threads::Exactly(threads)).unwrap();
    sim.run(&mut [], |_| {}).unwrap();
    sim.state().iter().map(|v| v.to_bits()).collect()
}

#[test]
fn the_same_seed_gives_the_same_losses_on_any_number_of_threads() {
    let text = paper_with_link(
        "(rate: 100.0, delay: Uniform(min: 0.005, max: 0.03), loss: GilbertElliott(enter_bad: 0.05, leave_bad: 0.3))",
        &[("duration: 20.0", "duration: 2.0")],
    );
    let seeded =
        |s: u64| text.replacen("name: \"paper_section5\",", &format!("name: \"paper_section5\", seed: {s},"), 1);
    let a = final_state(&seeded(5), 1);
    assert_eq!(a, final_state(&seeded(5), 1));
    assert_eq!(a, final_state(&seeded(5), 2));
    assert_ne!(a, final_state(&seeded(6), 1));
}

/// The largest formation error over [15, 20] s of a run that must reach 20 s (a run that stops
/// early is a failure here, not an infinite error that "grows").
fn steady_formation(text: &str) -> f64 {
    match util::steady_errors(text, 15.0) {
        Ok((_, formation)) => formation,
        Err((t, e)) => panic!("the run stopped at {t} s: {e}"),
    }
}

/// Whether `got` is within `share` of `want` (both relative).
fn near(got: f64, want: f64, share: f64) -> bool {
    (got - want).abs() <= share * want
}

/// Remark 5 on the paper's scenario: constant delays on every edge between agents (packets every
/// step). The steady formation error (largest over [15, 20] s, a switch at 15 s included) grows
/// with the delay: 1.0 mm without delay, 88 mm at 1 ms, 0.23 m at 2 ms, 0.54 m at 5 ms, 1.1 m at
/// 10 ms, 1.5 m at 20 ms and 3.7 m at 50 ms. So the paper's scenario forms within 0.1 m up to a
/// delay of 1 ms and not at 2 ms. What breaks is the range
/// observer: its identity (18) pairs the bearing measured now with the neighbour's velocity
/// received late, and the sliding term turns the mismatch into range error (the consensus laws
/// alone tolerate far more: see the chains below).
#[test]
fn remark_5_the_paper_scenario_under_delays() {
    let mut rows = Vec::new();
    for d in [0.0, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05] {
        let e = steady_formation(&paper_with_link(&format!("(delay: Constant({d:?}))"), &[]));
        println!("delay {:>4} ms: steady formation error {e:.4} m", d * 1e3);
        rows.push((d, e));
    }
    assert!(rows[0].1 < 2e-3, "{rows:?}");
    assert!(rows[1].1 < 0.1 && rows[2].1 > 0.1, "{rows:?}");
    for w in rows.windows(2) {
        assert!(w[1].1 > w[0].1, "the error grows with the delay: {rows:?}");
    }
    // and each is the measured value of docs/imperfections.md, within 10 %
    for (&(d, e), want) in rows.iter().zip([1.0e-3, 0.088, 0.23, 0.54, 1.14, 1.53, 3.65]) {
        assert!(near(e, want, 0.1), "delay {d}: {e} m, measured {want} m");
    }
}

/// Remark 5 for Theorem 1's chains (third order, generalized Slotine–Li, switching graphs,
/// step 2 ms): with delays of 0 to 50 ms on every edge the formation error stays bounded and
/// grows with the delay, roughly in proportion to it: 6.0e-6 m without delay, 18 mm at 5 ms,
/// 29 mm at 10 ms, 56 mm at 20 ms and 0.14 m at 50 ms (largest over [15, 20] s). With no
/// observer in the loop the consensus law tolerates delays thirty times longer than the paper's
/// vehicles do.
#[test]
fn remark_5_theorem_1_chains_under_delays() {
    let text = std::fs::read_to_string(util::root().join("specs/integrator_chains.ron")).unwrap();
    let mut rows = Vec::new();
    for d in [0.0, 0.005, 0.01, 0.02, 0.05] {
        let spec = text.replacen("    topology: (", &format!("    topology: (link: (delay: Constant({d:?})),"), 1);
        let e = steady_formation(&spec);
        println!("chains, delay {:>4} ms: steady formation error {e:.3e} m", d * 1e3);
        rows.push((d, e));
    }
    for w in rows.windows(2) {
        assert!(w[1].1 > w[0].1, "the error grows with the delay: {rows:?}");
    }
    assert!(rows.iter().all(|r| r.1 < 1.0), "bounded: {rows:?}");
    // and each is the measured value of docs/imperfections.md, within 10 %
    for (&(d, e), want) in rows.iter().zip([6.0e-6, 0.018, 0.029, 0.056, 0.14]) {
        assert!(near(e, want, 0.1), "delay {d}: {e} m, measured {want} m");
    }
}

/// Packet loss on the paper's scenario, packets every step: the steady formation error under
/// 5, 20 and 50 % Bernoulli loss and under bursts of the same mean loss (Gilbert–Elliott, mean
/// burst 10 packets): 88, 101 and 213 mm independently, 155, 256 and 406 mm in bursts. Loss
/// hurts less than delay (a lost packet is replaced one step later), bursts about twice as much.
#[test]
fn packet_loss_on_the_paper_scenario() {
    let mut rows = Vec::new();
    for p in [0.05f64, 0.2, 0.5] {
        let bernoulli = steady_formation(&paper_with_link(&format!("(loss: Bernoulli({p:?}))"), &[]));
        // stationary loss b/(b + g) = p with g = 0.1 (bursts of 10 packets)
        let (g, b) = (0.1, 0.1 * p / (1.0 - p));
        let bursts = steady_formation(&paper_with_link(
            &format!("(loss: GilbertElliott(enter_bad: {b:?}, leave_bad: {g:?}))"),
            &[],
        ));
        println!(
            "loss {:>2} %: steady formation error {bernoulli:.4} m (Bernoulli), {bursts:.4} m (bursts of 10)",
            p * 100.0
        );
        rows.push((p, bernoulli, bursts));
    }
    for w in rows.windows(2) {
        assert!(w[1].1 > w[0].1 && w[1].2 > w[0].2, "the error grows with the loss: {rows:?}");
    }
    for r in &rows {
        assert!(r.2 > r.1, "bursts hurt more than independent losses of the same rate: {rows:?}");
    }
    // and each is the measured value of docs/imperfections.md, within 10 %
    let measured = [(0.088, 0.155), (0.101, 0.256), (0.213, 0.406)];
    for (&(p, bernoulli, bursts), (want_b, want_g)) in rows.iter().zip(measured) {
        assert!(near(bernoulli, want_b, 0.1) && near(bursts, want_g, 0.1), "loss {p}: {bernoulli} m, {bursts} m");
    }
}

/// A link of its own for one edge: uav2 ← uav1 gets 50 ms, every other edge the network's link
/// (here the ideal one, which with links on means packets every step: one step old).
#[test]
fn one_edge_can_have_a_link_of_its_own() {
    let text = util::paper_variant(&[
        ("duration: 20.0", "duration: 1.0"),
        (
            "    topology: (",
            r#"    topology: (edge_links: [(agent: "uav2", neighbor: "uav1", delay: Constant(0.05))],"#,
        ),
    ]);
    let loaded = util::parse(&text);
    let net = Model::assemble(&loaded).unwrap();
    let slow = (0..net.edges().len())
        .find(|&e| net.node_name(net.edges()[e].receiver) == "uav2" && net.node_name(net.edges()[e].sender) == "uav1")
        .unwrap();
    let age = net.layouts().edge.find("message_age").unwrap().offset;
    struct Edges(usize, usize, Vec<(f64, f64, f64)>);
    impl Recorder for Edges {
        fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
            let others = (0..net.edges().len())
                .filter(|&e| e != self.0 && !net.edges()[e].from_reference && net.edge_active(e))
                .map(|e| net.edge_bus(e)[self.1])
                .fold(0.0, util::nan_max);
            self.2.push((t, net.edge_bus(self.0)[self.1], others));
            Ok(())
        }
    }
    let mut rec = Edges(slow, age, Vec::new());
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    sim.run(&mut [&mut rec], |_| {}).unwrap();
    let later: Vec<_> = rec.2.iter().filter(|r| r.0 > 0.06).collect();
    assert_eq!(later.len(), 94, "the samples from 0.07 s to 1 s");
    for &&(t, slow_age, others) in &later {
        assert!((slow_age - 0.05).abs() < 1e-9, "{slow_age} at {t}");
        assert!((others - 0.001).abs() < 1e-9, "{others} at {t}");
    }
}
