//! Which part of a sweep one process runs, counted from 1 as `--shard K/N` writes it.
//!
//! `--shard 1/3` is the first of three shards, as in Playwright, Jest and Vitest: it runs the
//! runs whose index modulo 3 is 0, and writes `shard-1-of-3.*`. `0/3` is refused with a
//! message (cohort once counted shards from 0): a script written for that count would
//! otherwise run the wrong shards without a word.

/// One shard of N: the runs with index % count == number − 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, from 1 to N.
    pub number: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// Reads `K/N` (1 ≤ K ≤ N); `what` names where it was written, for the message.
    pub fn parse(text: &str, what: &str) -> Result<Shard, String> {
        let bad =
            || format!("{what}: expected K/N with 1 <= K <= N (`1/3` is the first of three shards), got `{text}`");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (number, count) =
            (k.trim().parse::<usize>().map_err(|_| bad())?, n.trim().parse::<usize>().map_err(|_| bad())?);
        if count == 0 {
            return Err(bad());
        }
        if number == 0 {
            return Err(format!(
                "{what}: shards count from 1 (`1/{count}` is the first of {count}, as in Playwright, Jest and Vitest), so `{text}` names none; cohort counted from 0 before, so a script written for that count adds 1 to K"
            ));
        }
        if number > count {
            return Err(format!("{what}: shard {number} of {count} does not exist; K runs from 1 to {count}"));
        }
        Ok(Shard { number, count })
    }

    /// Whether run k belongs to this shard.
    pub fn holds(self, k: usize) -> bool {
        k % self.count == self.number - 1
    }

    /// `shard-K-of-N`.
    pub fn stem(self) -> String {
        format!("shard-{}-of-{}", self.number, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_count_from_one_and_zero_is_refused_with_a_reason() {
        let s = Shard::parse("1/3", "--shard").unwrap();
        assert_eq!((s.number, s.count, s.stem()), (1, 3, "shard-1-of-3".to_string()));
        assert_eq!((0..7).filter(|&k| s.holds(k)).collect::<Vec<_>>(), [0, 3, 6]);
        let last = Shard::parse(" 3 / 3 ", "--shard").unwrap();
        assert_eq!((0..7).filter(|&k| last.holds(k)).collect::<Vec<_>>(), [2, 5]);
        let e = Shard::parse("0/3", "--shard").unwrap_err();
        assert!(e.contains("shards count from 1") && e.contains("`1/3` is the first of 3"), "{e}");
        assert!(Shard::parse("4/3", "--shard").unwrap_err().contains("K runs from 1 to 3"));
        for bad in ["1/0", "x/3", "3", "-1/3"] {
            assert!(Shard::parse(bad, "--shard").unwrap_err().contains("expected K/N"), "{bad}");
        }
    }
}
