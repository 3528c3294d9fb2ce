//! The sweep file: a base spec, the values to fix and to vary, the runs to keep whole.
//!
//! ```ron
//! (
//!     base: "../paper_section5.ron",   // relative to this file
//!     seed: 7,
//!     seeds: Common,                   // or PerRun: how runs that do not write `seed` get theirs
//!     set: {"time.duration": 10.0},
//!     vary: [
//!         Grid({"templates.quadrotor.observer.RangeObserver.gamma": [2.0, 5.0, 10.0]}),
//!         Random(draws: 100, per: {"agents[*].initial.position": Offset(Uniform(-0.5, 0.5))}),
//!     ],
//!     keep: Worst("formation_settle_0.05", 3),   // or a list of run indices: [0, 17]
//!     // each run's exact derivatives of a smooth metric, one column per path (optional)
//!     sensitivity: (of: "formation_integrated_error", wrt: ["templates.quadrotor.protocol.SlotineLiFormation.k_1"]),
//! )
//! ```

use std::path::{Path, PathBuf};

use super::path::{PathError, SpecPath};
use super::ron_tree::{Kind, Node, parse_number, parse_tree};
use super::texts::SpecTexts;
use super::value::Value;
use super::vary::{Axis, Block, Draw, Plan, Seeds};
use crate::error::Location;
use crate::sensitivity::SensitivityMetric;
use crate::spec::Locator;

/// Which runs keep their full outputs (time histories, summary).
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Keep {
    /// None.
    #[default]
    Nothing,
    /// These run indices.
    Runs(Vec<usize>),
    /// The `k` runs with the largest value of a metric column (a failed run counts as worst).
    Worst(String, usize),
}

/// A sweep as its file writes it.
#[derive(Clone, Debug)]
pub struct SweepFile {
    /// The sweep file.
    pub file: PathBuf,
    /// Its text.
    pub text: String,
    /// Its name (`name`, else the file's stem).
    pub name: String,
    /// The base spec's path (resolved against the sweep file's folder).
    pub base: PathBuf,
    /// The runs.
    pub plan: Plan,
    /// What to keep.
    pub keep: Keep,
    /// The derivatives each run adds to its row, if asked ([`crate::sensitivity`]).
    pub sensitivity: Option<SweepSensitivity>,
}

/// `sensitivity: (of: "metric", wrt: ["path", ...])`: each run's ∂metric/∂p for each path.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSensitivity {
    /// The metric.
    pub of: SensitivityMetric,
    /// The parameters' paths.
    pub wrt: Vec<SpecPath>,
}

/// A sweep file that cannot be read, located in it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}:{}:{}: {message}", file.display(), location.line, location.column)]
pub struct SweepFileError {
    /// The sweep file.
    pub file: PathBuf,
    /// Where.
    pub location: Location,
    /// What is wrong and what is valid.
    pub message: String,
}

struct Reader<'t> {
    file: &'t Path,
    text: &'t str,
}

impl Reader<'_> {
    fn error(&self, node: &Node, message: impl Into<String>) -> SweepFileError {
        self.error_at(node.span.start, message)
    }

    fn error_at(&self, offset: usize, message: impl Into<String>) -> SweepFileError {
        SweepFileError {
            file: self.file.to_path_buf(),
            location: Locator::new(self.text).location(offset),
            message: message.into(),
        }
    }

    fn number(&self, node: &Node, what: &str) -> Result<f64, SweepFileError> {
        node.scalar_text(self.text).and_then(parse_number).ok_or_else(|| {
            self.error(node, format!("{what} must be a number, got `{}`", &self.text[node.span.clone()]))
        })
    }

    fn count(&self, node: &Node, what: &str) -> Result<usize, SweepFileError> {
        node.scalar_text(self.text).and_then(|s| s.replace('_', "").parse().ok()).ok_or_else(|| {
            self.error(node, format!("{what} must be a whole number >= 0, got `{}`", &self.text[node.span.clone()]))
        })
    }

    fn string(&self, node: &Node, what: &str) -> Result<String, SweepFileError> {
        match (&node.kind, &self.text[node.span.clone()]) {
            (Kind::Scalar, s) if s.starts_with('"') => Ok(s.trim_matches('"').to_string()),
            (_, s) => Err(self.error(node, format!("{what} must be a string in quotes, got `{s}`"))),
        }
    }

    fn path(&self, node: &Node) -> Result<SpecPath, SweepFileError> {
        let s = self.string(node, "a path")?;
        SpecPath::parse(&s).map_err(|e| self.error(node, e.to_string()))
    }

    /// `{"path": value, ...}` in order.
    fn map<T>(
        &self,
        node: &Node,
        what: &str,
        mut each: impl FnMut(&Node) -> Result<T, SweepFileError>,
    ) -> Result<Vec<(SpecPath, T)>, SweepFileError> {
        let Kind::Map(entries) = &node.kind else {
            return Err(self.error(node, format!("{what} must be a map `{{\"path\": ..., ...}}`")));
        };
        let mut out: Vec<(SpecPath, T)> = Vec::new();
        for (k, v) in entries {
            let path = self.path(k)?;
            if out.iter().any(|(p, _)| *p == path) {
                return Err(self.error(k, format!("`{path}` is written twice")));
            }
            out.push((path, each(v)?));
        }
        Ok(out)
    }

    fn args<'n>(&self, node: &'n Node, name: &str, n: usize) -> Result<&'n [Node], SweepFileError> {
        match &node.kind {
            Kind::Tuple { items, .. } if items.len() == n => Ok(items),
            _ => Err(self.error(node, format!("`{name}` takes {n} values: {}", usage(name)))),
        }
    }

    fn axis(&self, node: &Node) -> Result<Axis, SweepFileError> {
        match &node.kind {
            Kind::List(items) if !items.is_empty() => {
                Ok(Axis::Values(items.iter().map(|n| Value::from_node(n, self.text)).collect()))
            }
            Kind::Tuple { name: Some(name), .. } if name == "Linspace" || name == "Logspace" => {
                let a = self.args(node, name, 3)?;
                let (from, to, n) = (self.number(&a[0], "from")?, self.number(&a[1], "to")?, self.count(&a[2], "n")?);
                if name == "Logspace" && !(from > 0.0 && to > 0.0) {
                    return Err(self.error(node, "Logspace needs positive bounds"));
                }
                if n == 0 {
                    return Err(self.error(&a[2], "an axis needs at least one value"));
                }
                Ok(if name == "Linspace" { Axis::Linspace(from, to, n) } else { Axis::Logspace(from, to, n) })
            }
            _ => Err(self.error(
                node,
                "a grid axis is a non-empty list `[1.0, 2.0]`, `Linspace(from, to, n)` or `Logspace(from, to, n)`",
            )),
        }
    }

    fn draw(&self, node: &Node) -> Result<Draw, SweepFileError> {
        let Kind::Tuple { name: Some(name), items } = &node.kind else {
            return Err(self.error(node, format!("a draw is one of {}", DRAWS)));
        };
        let two = |f: fn(f64, f64) -> Draw| -> Result<Draw, SweepFileError> {
            let a = self.args(node, name, 2)?;
            Ok(f(self.number(&a[0], "a bound")?, self.number(&a[1], "a bound")?))
        };
        let draw = match name.as_str() {
            "Uniform" => two(Draw::Uniform)?,
            "Normal" => two(Draw::Normal)?,
            "LogUniform" => two(Draw::LogUniform)?,
            "Offset" => Draw::Offset(Box::new(self.draw(&self.args(node, name, 1)?[0])?)),
            "Vector" => {
                let a = self.args(node, name, 2)?;
                Draw::Vector(self.count(&a[0], "the size")?, Box::new(self.draw(&a[1])?))
            }
            "Choice" => match items.as_slice() {
                [Node { kind: Kind::List(values), .. }] => {
                    Draw::Choice(values.iter().map(|n| Value::from_node(n, self.text)).collect())
                }
                _ => return Err(self.error(node, format!("`Choice` takes a list: {}", usage("Choice")))),
            },
            other => return Err(self.error(node, format!("`{other}` is not a draw; the draws are {DRAWS}"))),
        };
        draw.check().map_err(|m| self.error(node, m))?;
        Ok(draw)
    }

    fn block(&self, node: &Node) -> Result<Block, SweepFileError> {
        let bad =
            || self.error(node, "a block of `vary` is `Grid({...})`, `Zip({...})` or `Random(draws: N, per: {...})`");
        match &node.kind {
            Kind::Tuple { name: Some(name), items } if name == "Grid" && items.len() == 1 => {
                Ok(Block::Grid(self.map(&items[0], "Grid", |v| self.axis(v))?))
            }
            Kind::Tuple { name: Some(name), items } if name == "Zip" && items.len() == 1 => {
                let lists = self.map(&items[0], "Zip", |v| match &v.kind {
                    Kind::List(values) => Ok(values.iter().map(|n| Value::from_node(n, self.text)).collect::<Vec<_>>()),
                    _ => Err(self.error(v, "a zipped value is a list `[...]`")),
                })?;
                if let Some((_, first)) = lists.first()
                    && let Some((p, l)) = lists.iter().find(|(_, l)| l.len() != first.len())
                {
                    return Err(self.error(
                        &items[0],
                        format!(
                            "zipped lists must have one length: the first has {}, `{p}` has {}",
                            first.len(),
                            l.len()
                        ),
                    ));
                }
                Ok(Block::Zip(lists))
            }
            Kind::Struct { name: Some(name), fields, .. } if name == "Random" => {
                let mut draws = None;
                let mut per = None;
                for (f, span, v) in fields {
                    match f.as_str() {
                        "draws" => draws = Some(self.count(v, "draws")?),
                        "per" => per = Some(self.map(v, "per", |d| self.draw(d))?),
                        other => {
                            return Err(self.error_at(
                                span.start,
                                format!("`Random` has no field `{other}`; it has `draws` and `per`"),
                            ));
                        }
                    }
                }
                match (draws, per) {
                    (Some(draws), Some(per)) => Ok(Block::Random { draws, per }),
                    _ => Err(self.error(node, "`Random` needs `draws: N` and `per: {\"path\": draw, ...}`")),
                }
            }
            _ => Err(bad()),
        }
    }
}

impl Reader<'_> {
    /// `(of: "metric", wrt: ["path", ...])`.
    fn sensitivity(&self, node: &Node) -> Result<SweepSensitivity, SweepFileError> {
        let usage = "`sensitivity` is `(of: \"formation_integrated_error\", wrt: [\"path\", ...])`";
        let Kind::Struct { fields, .. } = &node.kind else { return Err(self.error(node, usage)) };
        let (mut of, mut wrt) = (None, None);
        for (f, span, v) in fields {
            match f.as_str() {
                "of" => {
                    let name = self.string(v, "the metric")?;
                    of = Some(SensitivityMetric::parse(&name).map_err(|e| self.error(v, e.to_string()))?);
                }
                "wrt" => match &v.kind {
                    Kind::List(items) if !items.is_empty() => {
                        wrt = Some(items.iter().map(|p| self.path(p)).collect::<Result<Vec<_>, _>>()?)
                    }
                    _ => return Err(self.error(v, "`wrt` is a non-empty list of paths `[\"path\", ...]`")),
                },
                other => {
                    return Err(self.error_at(span.start, format!("`sensitivity` has no field `{other}`; {usage}")));
                }
            }
        }
        match (of, wrt) {
            (Some(of), Some(wrt)) => Ok(SweepSensitivity { of, wrt }),
            _ => Err(self.error(node, format!("{usage}: both fields are needed"))),
        }
    }
}

const DRAWS: &str =
    "`Uniform(a, b)`, `Normal(mean, sd)`, `LogUniform(a, b)`, `Choice([...])`, `Vector(n, draw)`, `Offset(draw)`";

fn usage(name: &str) -> &'static str {
    match name {
        "Linspace" => "`Linspace(from, to, n)`",
        "Logspace" => "`Logspace(from, to, n)`",
        "Uniform" => "`Uniform(a, b)`",
        "Normal" => "`Normal(mean, sd)`",
        "LogUniform" => "`LogUniform(a, b)`",
        "Offset" => "`Offset(Uniform(-0.5, 0.5))`",
        "Vector" => "`Vector(3, Normal(0.0, 0.1))`",
        "Choice" => "`Choice([1.0, 2.0])`",
        "Worst" => "`Worst(\"metric\", k)`",
        _ => "",
    }
}

/// The keys of every map in a tree (the paths of `set`, `Grid`, `Zip` and `per`), in order.
fn map_keys<'n>(node: &'n Node, out: &mut Vec<&'n Node>) {
    match &node.kind {
        Kind::Map(entries) => {
            for (k, v) in entries {
                out.push(k);
                map_keys(v, out);
            }
        }
        Kind::Struct { fields, .. } => fields.iter().for_each(|(_, _, v)| map_keys(v, out)),
        Kind::Tuple { items, .. } | Kind::List(items) => items.iter().for_each(|v| map_keys(v, out)),
        Kind::Scalar => {}
    }
}

impl SweepFile {
    /// Reads a sweep file.
    pub fn read(file: &Path) -> Result<SweepFile, SweepFileError> {
        let text = std::fs::read_to_string(file).map_err(|e| SweepFileError {
            file: file.to_path_buf(),
            location: Location { line: 1, column: 1 },
            message: format!("cannot read the sweep file: {e}"),
        })?;
        Self::parse(text, file)
    }

    /// Reads a sweep from its text; `file` names it and locates its base.
    pub fn parse(text: String, file: &Path) -> Result<SweepFile, SweepFileError> {
        let r = Reader { file, text: &text };
        let root = parse_tree(&text).map_err(|e| r.error_at(e.offset, e.message))?;
        let Kind::Struct { fields, .. } = &root.kind else {
            return Err(r.error(&root, "a sweep is a struct `(base: \"spec.ron\", vary: [...], ...)`"));
        };
        let (mut base, mut name, mut seed, mut set, mut blocks, mut keep) =
            (None, None, 0u64, Vec::new(), Vec::new(), Keep::Nothing);
        let mut seeds = Seeds::default();
        let mut sensitivity = None;
        for (f, span, v) in fields {
            match f.as_str() {
                "base" => base = Some(r.string(v, "base")?),
                "name" => name = Some(r.string(v, "name")?),
                "seed" => seed = r.count(v, "seed")? as u64,
                "seeds" => {
                    seeds = match v.scalar_text(&text) {
                        Some("Common") => Seeds::Common,
                        Some("PerRun") => Seeds::PerRun,
                        _ => {
                            return Err(r.error(
                                v,
                                format!(
                                    "`seeds` is `Common` (runs that differ only in Grid or Zip values share a seed; the default) or `PerRun` (every run its own), got `{}`",
                                    &text[v.span.clone()]
                                ),
                            ));
                        }
                    }
                }
                "set" => set = r.map(v, "set", |n| Ok(Value::from_node(n, &text)))?,
                "vary" => match &v.kind {
                    Kind::List(items) => blocks = items.iter().map(|b| r.block(b)).collect::<Result<_, _>>()?,
                    _ => return Err(r.error(v, "`vary` is a list of blocks `[Grid({...}), ...]`")),
                },
                "keep" => {
                    keep = match &v.kind {
                        Kind::List(items) => {
                            Keep::Runs(items.iter().map(|n| r.count(n, "a run index")).collect::<Result<_, _>>()?)
                        }
                        Kind::Tuple { name: Some(n), .. } if n == "Worst" => {
                            let a = r.args(v, "Worst", 2)?;
                            Keep::Worst(r.string(&a[0], "the metric")?, r.count(&a[1], "k")?)
                        }
                        _ => {
                            return Err(
                                r.error(v, "`keep` is a list of run indices `[0, 17]` or `Worst(\"metric\", k)`")
                            );
                        }
                    }
                }
                "sensitivity" => sensitivity = Some(r.sensitivity(v)?),
                other => {
                    return Err(r.error_at(
                        span.start,
                        format!(
                            "unknown field `{other}`; a sweep has `base`, `name`, `seed`, `seeds`, `set`, `vary`, `keep`, `sensitivity`"
                        ),
                    ));
                }
            }
        }
        let base =
            base.ok_or_else(|| r.error(&root, "a sweep needs `base: \"spec.ron\"` (relative to the sweep file)"))?;
        let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
        let name = name.unwrap_or_else(|| {
            file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "sweep".into())
        });
        let plan = Plan { seed, seeds, set, blocks };
        Ok(SweepFile { file: file.to_path_buf(), name, base: dir.join(base), plan, keep, sensitivity, text })
    }

    /// The place of a path's text in the sweep file, for messages: the path as written, or
    /// the path with `*` that stands for it (`templates.*.observer` for
    /// `templates.quadrotor.observer`).
    pub fn locate_path(&self, path: &str) -> Option<Location> {
        let wanted = SpecPath::parse(path).ok()?;
        let root = parse_tree(&self.text).ok()?;
        let mut keys = Vec::new();
        map_keys(&root, &mut keys);
        let text_of = |n: &Node| n.scalar_text(&self.text).and_then(|s| SpecPath::parse(s).ok());
        let exact = keys.iter().find(|k| text_of(k).is_some_and(|p| p == wanted));
        let key = exact.or_else(|| keys.iter().find(|k| text_of(k).is_some_and(|p| p.covers(&wanted))))?;
        Some(Locator::new(&self.text).location(key.span.start))
    }

    /// The place of a top-level field's value in the sweep file (`base`), for messages.
    pub fn locate_field(&self, field: &str) -> Option<Location> {
        let root = parse_tree(&self.text).ok()?;
        root.field(field).map(|v| Locator::new(&self.text).location(v.span.start))
    }
}

impl SweepFile {
    /// The sensitivity's metric and its paths expanded against the base spec (`[*]`), each
    /// checked to name one number; `None` without `sensitivity`.
    pub fn sensitivity_paths(&self, base: &SpecTexts) -> Result<Option<(SensitivityMetric, Vec<SpecPath>)>, PathError> {
        let Some(asked) = &self.sensitivity else { return Ok(None) };
        let mut paths = Vec::new();
        for p in &asked.wrt {
            for q in base.expand(p)? {
                crate::sensitivity::seeds::number_at(base, &q)
                    .map_err(|e| PathError { path: q.to_string(), message: e.to_string() })?;
                paths.push(q);
            }
        }
        Ok(Some((asked.of, paths)))
    }
}
