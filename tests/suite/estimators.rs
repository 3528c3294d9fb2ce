//! Range estimators against the paper's observer when the bearings come from a camera
//! (issue 25): the pseudo-linear Kalman filter (`plugins/src/observers/pseudo_linear_kalman.rs`),
//! with discrete updates at the frames.

use crate::util;

/// The paper scenario with bearings sampled at `rate` Hz and every range observer replaced by
/// `observer`.
fn paper_with(rate: f64, observer: &str) -> String {
    util::paper_variant(&[
        (
            "edge_sensors: [{\"Bearing\": ()}]",
            &format!("edge_sensors: [{{\"Noisy\": (sensor: {{\"Bearing\": ()}}, rate: {rate:?})}}]"),
        ),
        (
            "observer: {\"RangeObserver\": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}",
            observer,
        ),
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
        "observer: {\"RangeObserver\": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}",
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
