//! The colour range of a heat map, which a lone outlier does not swamp.
//!
//! The colours span the values within Tukey's far fences, three interquartile ranges beyond
//! the quartiles; a value beyond them (one run's 1521 among values near 0.5) is drawn at the
//! end of the scale and marked, so that the other cells keep their contrast. Without such a
//! value the colours span the smallest to the largest.

/// Where the colours of a heat map begin and end.
#[derive(Clone, Debug, PartialEq)]
pub struct ColourScale {
    /// The value of the first colour.
    pub lo: f64,
    /// The value of the last colour.
    pub hi: f64,
    /// Values above `hi` (drawn in the last colour, marked ▲).
    pub above: usize,
    /// Values below `lo` (drawn in the first colour, marked ▼).
    pub below: usize,
}

impl ColourScale {
    /// The scale of these values (finite ones; an empty list gives [0, 1]).
    pub fn of(values: &[f64]) -> ColourScale {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let Some((&min, &max)) = v.first().zip(v.last()) else {
            return ColourScale { lo: 0.0, hi: 1.0, above: 0, below: 0 };
        };
        let quantile = |p: f64| {
            let x = (v.len() - 1) as f64 * p;
            let (k, f) = (x.floor() as usize, x - x.floor());
            v[k] + (v[(k + 1).min(v.len() - 1)] - v[k]) * f
        };
        let (q1, q3) = (quantile(0.25), quantile(0.75));
        let iqr = q3 - q1;
        if v.len() < 4 || iqr <= 0.0 {
            return ColourScale { lo: min, hi: max, above: 0, below: 0 };
        }
        let (fence_lo, fence_hi) = (q1 - 3.0 * iqr, q3 + 3.0 * iqr);
        let inside: Vec<f64> = v.iter().copied().filter(|x| (fence_lo..=fence_hi).contains(x)).collect();
        let (lo, hi) = (inside[0], inside[inside.len() - 1]);
        ColourScale {
            lo,
            hi,
            above: v.iter().filter(|x| **x > hi).count(),
            below: v.iter().filter(|x| **x < lo).count(),
        }
    }

    /// Where `v` falls on the scale, in [0, 1] (0.5 when the scale is one value).
    pub fn position(&self, v: f64) -> f64 {
        if self.hi > self.lo { ((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0) } else { 0.5 }
    }

    /// `▲` above the scale, `▼` below it, nothing within.
    pub fn mark(&self, v: f64) -> &'static str {
        if v > self.hi {
            " ▲"
        } else if v < self.lo {
            " ▼"
        } else {
            ""
        }
    }

    /// Whether some values lie beyond the scale.
    pub fn clipped(&self) -> bool {
        self.above + self.below > 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_outlier_does_not_swamp_the_colours() {
        let mut values: Vec<f64> = (0..48).map(|k| 0.3 + 0.005 * k as f64).collect();
        values.push(1521.0);
        let s = ColourScale::of(&values);
        assert_eq!((s.lo, s.above, s.below), (0.3, 1, 0));
        assert!((s.hi - 0.535).abs() < 1e-12, "{s:?}");
        assert_eq!(s.position(1521.0), 1.0);
        assert_eq!(s.mark(1521.0), " ▲");
        assert!((s.position(0.4175) - 0.5).abs() < 1e-9);
        // without an outlier: the smallest to the largest
        let s = ColourScale::of(&values[..48]);
        assert_eq!((s.lo, s.above, s.below, s.clipped()), (0.3, 0, 0, false));
        let s = ColourScale::of(&[2.0, 2.0, 2.0, 9.0]);
        assert_eq!((s.lo, s.hi), (2.0, 9.0), "no spread between the quartiles: the whole range");
        assert_eq!(ColourScale::of(&[]), ColourScale { lo: 0.0, hi: 1.0, above: 0, below: 0 });
    }
}
