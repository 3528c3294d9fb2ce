//! What a sweep varies: grids, zipped lists and random draws, and run k's values.
//!
//! The blocks of `vary` multiply: run k takes one point of each block, the first block
//! varying slowest (as nested loops). A grid is the product of its axes (the last fastest); a
//! zip takes the i-th value of every list; a random block draws `draws` points. The draws of
//! point j depend only on the sweep's seed, j and the path (a stream per path), so the same
//! draw j meets every point of the other blocks (common random numbers), and adding a path
//! leaves the others' draws alone.
//!
//! Run k's seed (the spec's `seed`) is the one the sweep writes at `seed`, if `set` or `vary`
//! writes one; otherwise it comes from the sweep's seed as [`Seeds`] says: with
//! [`Seeds::Common`] (the default) from the index of the run's draw in the `Random` blocks
//! only, so that runs that differ only in grid or zip coordinates draw the same noise (common
//! random numbers); with [`Seeds::PerRun`] from k.

use rand::Rng;

use super::path::{PathError, SpecPath};
use super::texts::SpecTexts;
use super::value::Value;
use crate::random::RunSeed;

/// The values of one grid axis.
#[derive(Clone, Debug, PartialEq)]
pub enum Axis {
    /// These values.
    Values(Vec<Value>),
    /// `n` evenly spaced numbers from `from` to `to`, both included.
    Linspace(f64, f64, usize),
    /// `n` numbers from `from` to `to` evenly spaced in logarithm, both included.
    Logspace(f64, f64, usize),
}

impl Axis {
    /// The axis's values.
    pub fn values(&self) -> Vec<Value> {
        let spaced = |a: f64, b: f64, n: usize| -> Vec<f64> {
            match n {
                0 => vec![],
                1 => vec![a],
                _ => (0..n).map(|k| if k == n - 1 { b } else { a + (b - a) * k as f64 / (n - 1) as f64 }).collect(),
            }
        };
        match self {
            Axis::Values(v) => v.clone(),
            Axis::Linspace(a, b, n) => spaced(*a, *b, *n).into_iter().map(Value::Float).collect(),
            Axis::Logspace(a, b, n) => spaced(a.log10(), b.log10(), *n)
                .into_iter()
                .enumerate()
                .map(|(k, l)| {
                    Value::Float(if k == 0 {
                        *a
                    } else if k + 1 == *n {
                        *b
                    } else {
                        10f64.powf(l)
                    })
                })
                .collect(),
        }
    }
}

/// A random draw.
#[derive(Clone, Debug, PartialEq)]
pub enum Draw {
    /// Uniform on [a, b).
    Uniform(f64, f64),
    /// Normal with this mean and standard deviation.
    Normal(f64, f64),
    /// log-uniform on [a, b), 0 < a < b.
    LogUniform(f64, f64),
    /// One of these values, each as likely.
    Choice(Vec<Value>),
    /// The value written in the spec plus a draw, per component (a perturbation).
    Offset(Box<Draw>),
    /// `n` independent draws (a vector).
    Vector(usize, Box<Draw>),
}

impl Draw {
    /// Checks the parameters; says what is wrong.
    pub fn check(&self) -> Result<(), String> {
        match self {
            Draw::Uniform(a, b) if !(a.is_finite() && b.is_finite() && a <= b) => {
                Err(format!("Uniform({a}, {b}) needs finite bounds with a <= b"))
            }
            Draw::Normal(m, s) if !(m.is_finite() && s.is_finite() && *s >= 0.0) => {
                Err(format!("Normal({m}, {s}) needs a finite mean and a standard deviation >= 0"))
            }
            Draw::LogUniform(a, b) if !(a.is_finite() && b.is_finite() && *a > 0.0 && a <= b) => {
                Err(format!("LogUniform({a}, {b}) needs 0 < a <= b"))
            }
            Draw::Choice(v) if v.is_empty() => Err("Choice([]) has nothing to choose".into()),
            Draw::Offset(d) | Draw::Vector(_, d) => d.check(),
            _ => Ok(()),
        }
    }

    fn number(&self, rng: &mut impl Rng) -> f64 {
        match self {
            Draw::Uniform(a, b) => a + (b - a) * rng.random::<f64>(),
            Draw::Normal(m, s) => {
                // Box–Muller
                let u1: f64 = 1.0 - rng.random::<f64>();
                let u2: f64 = rng.random::<f64>();
                m + s * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
            }
            Draw::LogUniform(a, b) => (a.ln() + (b.ln() - a.ln()) * rng.random::<f64>()).exp(),
            Draw::Choice(_) | Draw::Offset(_) | Draw::Vector(..) => f64::NAN,
        }
    }

    /// A value; `base` is what the spec writes at the path (for `Offset`).
    pub fn sample(&self, rng: &mut impl Rng, base: Option<&[f64]>, path: &SpecPath) -> Result<Value, PathError> {
        Ok(match self {
            Draw::Choice(v) => v[rng.random_range(0..v.len())].clone(),
            Draw::Vector(n, d) => Value::Seq((0..*n).map(|_| d.sample(rng, None, path)).collect::<Result<_, _>>()?),
            Draw::Offset(d) => {
                let (base, scalar) = match (base, d.as_ref()) {
                    (Some(b), _) => (b.to_vec(), b.len() == 1 && !matches!(d.as_ref(), Draw::Vector(..))),
                    (None, Draw::Vector(n, _)) => (vec![0.0; *n], false),
                    (None, _) => {
                        return Err(PathError {
                            path: path.to_string(),
                            message: "is not written in the spec, so there is nothing to offset; write it, or offset \
                                      from zero with `Offset(Vector(3, ...))`"
                                .into(),
                        });
                    }
                };
                let inner = match d.as_ref() {
                    Draw::Vector(_, d) => d.as_ref(),
                    d => d,
                };
                let v: Vec<f64> = base.iter().map(|b| b + inner.number(rng)).collect();
                if scalar { Value::Float(v[0]) } else { Value::Seq(v.into_iter().map(Value::Float).collect()) }
            }
            d => Value::Float(d.number(rng)),
        })
    }
}

/// How the runs of a sweep that does not write `seed` get theirs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Seeds {
    /// `RunSeed::for_run(sweep seed, j)`, j the run's point in the product of the `Random`
    /// blocks (0 without one): runs that differ only in `Grid` or `Zip` coordinates share a
    /// seed, and the draws of a `Random` block differ.
    #[default]
    Common,
    /// `RunSeed::for_run(sweep seed, k)`: every run its own.
    PerRun,
}

/// One block of `vary`.
#[derive(Clone, Debug, PartialEq)]
pub enum Block {
    /// The product of the axes.
    Grid(Vec<(SpecPath, Axis)>),
    /// The i-th value of every list (all of one length).
    Zip(Vec<(SpecPath, Vec<Value>)>),
    /// `draws` random points.
    Random {
        /// How many.
        draws: usize,
        /// What is drawn at each path.
        per: Vec<(SpecPath, Draw)>,
    },
}

impl Block {
    /// How many points the block has.
    pub fn len(&self) -> usize {
        match self {
            Block::Grid(axes) => axes.iter().map(|(_, a)| a.values().len()).product(),
            Block::Zip(lists) => lists.first().map(|(_, l)| l.len()).unwrap_or(0),
            Block::Random { draws, .. } => *draws,
        }
    }

    /// Whether the block has no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Run k of a sweep: its seed and the values it writes.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedRun {
    /// Its index in the sweep.
    pub index: usize,
    /// Its seed (the spec's `seed`).
    pub seed: RunSeed,
    /// The paths and values it writes, in order (the fixed `set` first).
    pub writes: Vec<(SpecPath, Value)>,
    /// The varied values, by column (a sequence gives one column per component).
    pub varied: Vec<(String, Value)>,
}

/// The runs of a sweep.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The sweep's seed.
    pub seed: u64,
    /// How runs that do not write `seed` get theirs.
    pub seeds: Seeds,
    /// The fixed values.
    pub set: Vec<(SpecPath, Value)>,
    /// The blocks.
    pub blocks: Vec<Block>,
}

impl Plan {
    /// How many runs.
    pub fn len(&self) -> usize {
        self.blocks.iter().map(Block::len).product()
    }

    /// Whether the plan has no run.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Run k. `base` is the base spec with the fixed values written (for `[*]` and `Offset`).
    pub fn run(&self, k: usize, base: &SpecTexts) -> Result<PlannedRun, PathError> {
        let mut writes = Vec::new();
        for (path, v) in &self.set {
            write_all(base, path, v, &mut writes)?;
        }
        let mut varied = Vec::new();
        let sizes: Vec<usize> = self.blocks.iter().map(Block::len).collect();
        let mut rest = k;
        let mut point = vec![0; sizes.len()];
        for b in (0..sizes.len()).rev() {
            point[b] = rest % sizes[b].max(1);
            rest /= sizes[b].max(1);
        }
        for (b, block) in self.blocks.iter().enumerate() {
            let j = point[b];
            match block {
                Block::Grid(axes) => {
                    let values: Vec<Vec<Value>> = axes.iter().map(|(_, a)| a.values()).collect();
                    let mut rest = j;
                    let mut picks = vec![0; axes.len()];
                    for a in (0..axes.len()).rev() {
                        picks[a] = rest % values[a].len().max(1);
                        rest /= values[a].len().max(1);
                    }
                    for (a, (path, _)) in axes.iter().enumerate() {
                        let v = values[a][picks[a]].clone();
                        write_all(base, path, &v, &mut writes)?;
                        varied.push((path.to_string(), v));
                    }
                }
                Block::Zip(lists) => {
                    for (path, list) in lists {
                        write_all(base, path, &list[j], &mut writes)?;
                        varied.push((path.to_string(), list[j].clone()));
                    }
                }
                Block::Random { per, .. } => {
                    let draw_seed = RunSeed::for_run(self.seed, j as u64);
                    for (path, draw) in per {
                        for p in base.expand(path)? {
                            let name = p.to_string();
                            let mut rng = draw_seed.stream(&format!("vary {name}"), b as u64);
                            let old = base.numbers(&p)?;
                            let v = draw.sample(&mut rng, old.as_deref(), &p)?;
                            writes.push((p, v.clone()));
                            varied.push((name, v));
                        }
                    }
                }
            }
        }
        // the run's point in the product of the Random blocks (the first varying slowest)
        let mut draw = 0u64;
        for (b, block) in self.blocks.iter().enumerate() {
            if let Block::Random { draws, .. } = block {
                draw = draw * (*draws).max(1) as u64 + point[b] as u64;
            }
        }
        let written = writes.iter().rev().find(|(p, _)| p.is_seed()).map(|(_, v)| v);
        let seed = match (written, self.seeds) {
            (Some(Value::Int(s)), _) if *s >= 0 => RunSeed(*s as u64),
            (_, Seeds::Common) => RunSeed::for_run(self.seed, draw),
            (_, Seeds::PerRun) => RunSeed::for_run(self.seed, k as u64),
        };
        Ok(PlannedRun { index: k, seed, writes, varied })
    }
}

fn write_all(
    base: &SpecTexts,
    path: &SpecPath,
    v: &Value,
    writes: &mut Vec<(SpecPath, Value)>,
) -> Result<(), PathError> {
    for p in base.expand(path)? {
        writes.push((p, v.clone()));
    }
    Ok(())
}
