//! The 3D view: bodies, trails, the graph, bearings and the observers' estimates.

use std::collections::VecDeque;

use nalgebra::Vector3;
use rerun::{
    Arrows3D, Boxes3D, Color, Ellipsoids3D, LineStrips3D, Points3D, Quaternion, RecordingStream, RecordingStreamResult,
    TimeColumn, Transform3D, TransformAxes3D, ViewCoordinates,
};

use crate::build::{Access, Part};
use crate::run::RunView;
use crate::signal::{Bus, Role};
use crate::spec::RecordingSpec;
use crate::visual::{Shape, Tint, agent_color};

use super::framing::{Bounds, Framing};
use super::uncertainty::Ellipsoids;

fn f3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn color(rgb: [u8; 3], alpha: u8) -> Color {
    Color::from_unmultiplied_rgba(rgb[0], rgb[1], rgb[2], alpha)
}

/// Rows of instances of varying count: one row per sample.
#[derive(Default)]
struct Rows {
    lengths: Vec<usize>,
    a: Vec<[f32; 3]>,
    b: Vec<[f32; 3]>,
    colors: Vec<Color>,
}

impl Rows {
    fn clear(&mut self) {
        self.lengths.clear();
        self.a.clear();
        self.b.clear();
        self.colors.clear();
    }
}

/// An arrow of an agent that follows one of its agent-bus numbers.
struct SignalArrowBuf {
    path: String,
    offset: usize,
    direction: Vector3<f64>,
    scale: f64,
    vectors: Vec<[f32; 3]>,
}

/// The pose of one agent drawn as its own entity.
struct AgentBuf {
    path: String,
    translations: Vec<[f32; 3]>,
    quaternions: Vec<Quaternion>,
    arrows: Vec<SignalArrowBuf>,
}

/// An observed edge drawn with its bearing and estimate.
struct ObservedEdge {
    edge: usize,
    receiver: usize,
    direction: Option<usize>,
    estimate: Option<usize>,
    covariance: Option<usize>,
}

/// Trails: a ring of past positions per drawn agent.
#[derive(Default)]
struct Trails {
    period: f64,
    capacity: usize,
    next: f64,
    agents: Vec<usize>,
    history: Vec<VecDeque<[f32; 3]>>,
    times: Vec<f64>,
    strips: Vec<Vec<[f32; 3]>>,
}

/// What the 3D view holds, buffered between sends.
#[derive(Default)]
pub(super) struct Scene {
    agents: Vec<AgentBuf>,
    swarm: bool,
    swarm_rows: Rows,
    references: Rows,
    slots: Option<(usize, Rows)>,
    graph: Rows,
    bearings: Rows,
    estimates: Rows,
    uncertainty: Option<Ellipsoids>,
    observed: Vec<ObservedEdge>,
    bearing_length: f64,
    trails: Trails,
    scale: f64,
    /// Where everything drawn that moves was over the samples so far (and the references' paths).
    bounds: Bounds,
    /// Where it is expected to go, at the start: the agents' starting points, the references'
    /// paths and the formation's slots along them.
    expected: Bounds,
}

/// The offset of the first recorded edge signal with this role that the receiver's edge parts
/// write.
fn edge_signal(net: &RunView<'_>, receiver: usize, role: Role) -> Option<usize> {
    let entry = net.layouts().edge.entries().iter().find(|e| matches!(e.record, Some((_, r)) if r == role))?;
    net.ports(receiver)
        .iter()
        .any(|p| {
            p.bus == Bus::Edge
                && p.access == Access::Write
                && p.name == entry.name
                && matches!(p.part, Part::EdgeSensor(_) | Part::EdgeObserver)
        })
        .then_some(entry.offset)
}

impl Scene {
    pub(super) fn new(net: &RunView<'_>, spec: &RecordingSpec, duration: f64) -> Scene {
        let n = net.agent_count();
        let swarm = n > spec.max_agent_entities;
        let mut scene = Scene { swarm, bearing_length: spec.bearing_length.get(), ..Default::default() };
        scene.scale = marker_scale(net);
        let mut scratch = Vec::new();
        for r in 0..net.reference_names().len() {
            for k in 0..=100 {
                let t = duration * k as f64 / 100.0;
                let at = net.reference_body(r, t, &mut scratch).position;
                scene.bounds.add(&at);
                if r == 0 && k % 5 == 0 {
                    for i in 0..n {
                        scene.expected.add(&(at + net.formation_offset(i, t)));
                    }
                }
            }
        }
        scene.expected.add(&scene.bounds.lo);
        scene.expected.add(&scene.bounds.hi);
        for i in 0..n {
            scene.expected.add(&net.body(i).position);
        }
        if !swarm {
            for i in 0..n {
                let path = format!("world/agents/{}", net.agent_names()[i]);
                let arrows = net
                    .visual(i)
                    .arrows
                    .iter()
                    .filter_map(|a| {
                        let entry = net.layouts().agent.find(&a.signal)?;
                        (a.component < entry.dim && net.agent_writes(i, &a.signal)).then(|| SignalArrowBuf {
                            path: format!("{path}/{}", a.label),
                            offset: entry.offset + a.component,
                            direction: Vector3::from(a.direction),
                            scale: a.scale,
                            vectors: Vec::new(),
                        })
                    })
                    .collect();
                scene.agents.push(AgentBuf { path, translations: Vec::new(), quaternions: Vec::new(), arrows });
            }
            for e in 0..net.edge_count() {
                let info = net.edge_info(e);
                if info.has_observer && !info.from_reference {
                    scene.observed.push(ObservedEdge {
                        edge: e,
                        receiver: info.receiver,
                        direction: edge_signal(net, info.receiver, Role::Direction),
                        estimate: edge_signal(net, info.receiver, Role::RelativePosition),
                        covariance: edge_signal(net, info.receiver, Role::PositionCovariance),
                    });
                }
            }
            if scene.observed.iter().any(|o| o.estimate.is_some() && o.covariance.is_some()) {
                scene.uncertainty = Some(Ellipsoids::default());
            }
        }
        if !net.reference_names().is_empty() {
            scene.slots = Some((n, Rows::default()));
        }
        let trail = &spec.trail;
        let length = trail.length.get();
        if length > 0.0 && trail.period > 0.0 && length < 10.0 * duration.max(length) {
            let stride = if swarm { n.div_ceil(spec.max_series.max(1)) } else { 1 };
            scene.trails = Trails {
                period: trail.period,
                capacity: (length / trail.period).ceil() as usize + 1,
                next: 0.0,
                agents: (0..n).step_by(stride.max(1)).collect(),
                ..Default::default()
            };
            scene.trails.history = vec![VecDeque::new(); scene.trails.agents.len()];
        }
        scene
    }

    /// The camera for what is expected at the start (`framing::Framing`).
    pub(super) fn expected_framing(&self) -> Framing {
        Framing::of(&self.expected)
    }

    /// The camera for everything drawn so far: every agent at every sample, the references'
    /// paths.
    pub(super) fn framing(&self) -> Framing {
        Framing::of(&self.bounds)
    }

    /// What does not change: coordinates, reference paths, shapes, colours, sizes.
    pub(super) fn log_static(
        &self,
        rec: &RecordingStream,
        net: &RunView<'_>,
        duration: f64,
    ) -> RecordingStreamResult<()> {
        rec.log_static("world", &ViewCoordinates::RIGHT_HAND_Z_UP())?;
        let n = net.agent_count();
        let s = self.scale as f32;
        let mut scratch = Vec::new();
        for (r, name) in net.reference_names().iter().enumerate() {
            let path: Vec<[f32; 3]> = (0..=400)
                .map(|k| f3(&net.reference_body(r, duration * k as f64 / 400.0, &mut scratch).position))
                .collect();
            rec.log_static(
                format!("world/references/{name}/path"),
                &LineStrips3D::new([path]).with_colors([Color::from_rgb(120, 120, 120)]).with_radii([0.01 * s]),
            )?;
        }
        rec.log_static(
            "world/references",
            &Points3D::update_fields().with_radii([0.2 * s]).with_colors([Color::from_rgb(40, 40, 40)]),
        )?;
        if self.slots.is_some() {
            rec.log_static(
                "world/formation/slots",
                &Boxes3D::update_fields()
                    .with_half_sizes([[0.6f32 * s; 3]])
                    .with_colors((0..n).map(|i| color(agent_color(i), 160)))
                    .with_fill_mode(rerun::components::FillMode::MajorWireframe)
                    .with_radii([0.01f32]),
            )?;
        }
        for (i, a) in self.agents.iter().enumerate() {
            let visual = net.visual(i);
            let tint = |t: &Tint| match t {
                Tint::Agent => color(agent_color(i), 255),
                Tint::Rgb(r, g, b) => Color::from_rgb(*r, *g, *b),
            };
            let (mut boxes, mut ellipsoids) = (Vec::new(), Vec::new());
            for shape in &visual.shapes {
                match shape {
                    Shape::Box { center, half_size, tint: t } => boxes.push((*center, *half_size, tint(t))),
                    Shape::Ellipsoid { center, half_size, tint: t } => ellipsoids.push((*center, *half_size, tint(t))),
                }
            }
            let cast = |v: [f64; 3]| [v[0] as f32, v[1] as f32, v[2] as f32];
            if !boxes.is_empty() {
                rec.log_static(
                    format!("{}/body/boxes", a.path),
                    &Boxes3D::from_centers_and_half_sizes(
                        boxes.iter().map(|b| cast(b.0)),
                        boxes.iter().map(|b| cast(b.1)),
                    )
                    .with_colors(boxes.iter().map(|b| b.2))
                    .with_fill_mode(rerun::components::FillMode::Solid),
                )?;
            }
            if !ellipsoids.is_empty() {
                rec.log_static(
                    format!("{}/body/ellipsoids", a.path),
                    &Ellipsoids3D::from_centers_and_half_sizes(
                        ellipsoids.iter().map(|b| cast(b.0)),
                        ellipsoids.iter().map(|b| cast(b.1)),
                    )
                    .with_colors(ellipsoids.iter().map(|b| b.2))
                    .with_fill_mode(rerun::components::FillMode::Solid),
                )?;
            }
            rec.log_static(a.path.as_str(), &TransformAxes3D::new(visual.axis_length as f32))?;
            for arrow in &a.arrows {
                rec.log_static(
                    arrow.path.as_str(),
                    &Arrows3D::update_fields()
                        .with_origins([[0.0f32; 3]])
                        .with_colors([Color::from_rgb(230, 60, 30)])
                        .with_radii([0.03f32]),
                )?;
            }
        }
        if self.swarm {
            rec.log_static(
                "world/swarm",
                &Points3D::update_fields()
                    .with_radii([0.5 * s])
                    .with_colors((0..n).map(|i| color(agent_color(i), 255))),
            )?;
            rec.log_static(
                "world/swarm/headings",
                &Arrows3D::update_fields()
                    .with_colors((0..n).map(|i| color(agent_color(i), 255)))
                    .with_radii([0.1 * s]),
            )?;
        }
        rec.log_static(
            "world/graph",
            &Arrows3D::update_fields()
                .with_colors([Color::from_unmultiplied_rgba(235, 235, 200, if self.swarm { 60 } else { 255 })])
                .with_radii([0.05 * s]),
        )?;
        rec.log_static("world/bearings", &Arrows3D::update_fields().with_radii([0.012f32]))?;
        rec.log_static("world/estimates", &Points3D::update_fields().with_radii([0.12f32]))?;
        rec.log_static("world/estimate_errors", &LineStrips3D::update_fields().with_radii([0.01f32]))?;
        if self.uncertainty.is_some() {
            Ellipsoids::log_static(rec)?;
        }
        rec.log_static(
            "world/trails",
            &LineStrips3D::update_fields()
                .with_colors(self.trails.agents.iter().map(|&i| color(agent_color(i), 200)))
                .with_radii([0.02f32]),
        )?;
        Ok(())
    }

    /// Buffers one sample.
    pub(super) fn sample(&mut self, t: f64, net: &RunView<'_>) {
        let n = net.agent_count();
        for i in 0..n {
            self.bounds.add(&net.body(i).position);
        }
        for (i, a) in self.agents.iter_mut().enumerate() {
            let b = net.body(i);
            a.translations.push(f3(&b.position));
            let q = b.attitude().coords;
            a.quaternions.push(Quaternion::from_xyzw([q.x as f32, q.y as f32, q.z as f32, q.w as f32]));
            let bus = net.agent_bus(i);
            for arrow in &mut a.arrows {
                arrow.vectors.push(f3(&(arrow.direction * (bus[arrow.offset] * arrow.scale))));
            }
        }
        if self.swarm {
            let rows = &mut self.swarm_rows;
            rows.lengths.push(n);
            for i in 0..n {
                let b = net.body(i);
                rows.a.push(f3(&b.position));
                rows.b.push(f3(&(b.rotation.column(0) * (2.0 * self.scale))));
            }
        }
        let refs = net.reference_names().len();
        self.references.lengths.push(refs);
        for r in 0..refs {
            self.references.a.push(f3(&net.body(n + r).position));
        }
        if let Some((origin, rows)) = &mut self.slots {
            rows.lengths.push(n);
            let o = net.body(*origin).position;
            for i in 0..n {
                rows.a.push(f3(&(o + net.formation_offset(i, t))));
            }
        }
        push_graph(&mut self.graph, net, self.scale);
        let before = (self.bearings.a.len(), self.estimates.a.len());
        for oe in &self.observed {
            if !net.edge_active(oe.edge) {
                continue;
            }
            let body = net.body(oe.receiver);
            let bus = net.edge_bus(oe.edge);
            let c = color(agent_color(oe.receiver), 255);
            if let Some(o) = oe.direction {
                let sigma = Vector3::new(bus[o], bus[o + 1], bus[o + 2]);
                self.bearings.a.push(f3(&body.position));
                self.bearings.b.push(f3(&(body.rotation * sigma * self.bearing_length)));
                self.bearings.colors.push(c);
            }
            if let Some(o) = oe.estimate {
                let zeta = Vector3::new(bus[o], bus[o + 1], bus[o + 2]);
                let at = body.position + body.rotation * zeta;
                if let (Some(ellipsoids), Some(k)) = (&mut self.uncertainty, oe.covariance) {
                    let sigma = nalgebra::Matrix3::from_column_slice(&bus[k..k + 9]);
                    ellipsoids.push(&at, &sigma, &body.rotation, c);
                }
                self.estimates.a.push(f3(&at));
                self.estimates.b.push(f3(&net.body(net.edge_info(oe.edge).sender).position));
                self.estimates.colors.push(c);
            }
        }
        self.bearings.lengths.push(self.bearings.a.len() - before.0);
        self.estimates.lengths.push(self.estimates.a.len() - before.1);
        if let Some(ellipsoids) = &mut self.uncertainty {
            ellipsoids.end_row();
        }
        let tr = &mut self.trails;
        if !tr.agents.is_empty() && t >= tr.next - 1e-9 * tr.period.max(1e-12) {
            tr.next = t + tr.period;
            tr.times.push(t);
            for (h, &i) in tr.history.iter_mut().zip(&tr.agents) {
                if h.len() == tr.capacity {
                    h.pop_front();
                }
                h.push_back(f3(&net.body(i).position));
                tr.strips.push(h.iter().copied().collect());
            }
        }
    }

    /// Logs the graph at a switching time, at once.
    pub(super) fn log_graph_now(&self, rec: &RecordingStream, t: f64, net: &RunView<'_>) -> RecordingStreamResult<()> {
        let mut fresh = Rows::default();
        push_graph(&mut fresh, net, self.scale);
        rec.set_duration_secs("sim_time", t);
        let arrows = Arrows3D::from_vectors(fresh.b).with_origins(fresh.a);
        if fresh.colors.is_empty() {
            rec.log("world/graph", &arrows)
        } else {
            rec.log("world/graph", &arrows.with_colors(fresh.colors))
        }
    }

    /// Sends the buffered samples with their time column.
    pub(super) fn send(&mut self, rec: &RecordingStream, time: &dyn Fn() -> TimeColumn) -> RecordingStreamResult<()> {
        for a in &mut self.agents {
            rec.send_columns(
                a.path.as_str(),
                [time()],
                Transform3D::update_fields()
                    .with_many_translation(a.translations.drain(..))
                    .with_many_quaternion(a.quaternions.drain(..))
                    .columns_of_unit_batches()?,
            )?;
            for arrow in &mut a.arrows {
                rec.send_columns(
                    arrow.path.as_str(),
                    [time()],
                    Arrows3D::update_fields().with_vectors(arrow.vectors.drain(..)).columns_of_unit_batches()?,
                )?;
            }
        }
        if self.swarm {
            let r = &mut self.swarm_rows;
            rec.send_columns(
                "world/swarm",
                [time()],
                Points3D::update_fields().with_positions(r.a.iter().copied()).columns(r.lengths.iter().copied())?,
            )?;
            rec.send_columns(
                "world/swarm/headings",
                [time()],
                Arrows3D::update_fields()
                    .with_origins(r.a.iter().copied())
                    .with_vectors(r.b.iter().copied())
                    .columns(r.lengths.iter().copied())?,
            )?;
            r.clear();
        }
        let r = &mut self.references;
        if r.lengths.iter().any(|&l| l > 0) {
            rec.send_columns(
                "world/references",
                [time()],
                Points3D::update_fields().with_positions(r.a.iter().copied()).columns(r.lengths.iter().copied())?,
            )?;
        }
        r.clear();
        if let Some((_, r)) = &mut self.slots {
            rec.send_columns(
                "world/formation/slots",
                [time()],
                Boxes3D::update_fields().with_centers(r.a.iter().copied()).columns(r.lengths.iter().copied())?,
            )?;
            r.clear();
        }
        let g = &mut self.graph;
        let mut arrows = Arrows3D::update_fields().with_origins(g.a.iter().copied()).with_vectors(g.b.iter().copied());
        if !g.colors.is_empty() {
            arrows = arrows.with_colors(g.colors.iter().copied());
        }
        rec.send_columns("world/graph", [time()], arrows.columns(g.lengths.iter().copied())?)?;
        g.clear();
        if !self.observed.is_empty() {
            let b = &mut self.bearings;
            rec.send_columns(
                "world/bearings",
                [time()],
                Arrows3D::update_fields()
                    .with_origins(b.a.iter().copied())
                    .with_vectors(b.b.iter().copied())
                    .with_colors(b.colors.iter().copied())
                    .columns(b.lengths.iter().copied())?,
            )?;
            b.clear();
            let e = &mut self.estimates;
            rec.send_columns(
                "world/estimates",
                [time()],
                Points3D::update_fields()
                    .with_positions(e.a.iter().copied())
                    .with_colors(e.colors.iter().copied())
                    .columns(e.lengths.iter().copied())?,
            )?;
            rec.send_columns(
                "world/estimate_errors",
                [time()],
                LineStrips3D::update_fields()
                    .with_strips(e.a.iter().zip(&e.b).map(|(p, q)| vec![*p, *q]))
                    .with_colors(e.colors.iter().copied())
                    .columns(e.lengths.iter().copied())?,
            )?;
            e.clear();
            if let Some(ellipsoids) = &mut self.uncertainty {
                ellipsoids.send(rec, time())?;
            }
        }
        Ok(())
    }

    /// Sends the buffered trail rows (they have their own times).
    pub(super) fn send_trails(&mut self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        let tr = &mut self.trails;
        if tr.times.is_empty() {
            return Ok(());
        }
        let rows = tr.times.len();
        rec.send_columns(
            "world/trails",
            [TimeColumn::new_duration_secs("sim_time", tr.times.drain(..))],
            LineStrips3D::update_fields()
                .with_strips(tr.strips.drain(..))
                .columns(std::iter::repeat_n(tr.agents.len(), rows))?,
        )?;
        Ok(())
    }
}

/// A length scale for markers: a sixth of the median distance from an agent to its nearest
/// neighbour at the start (sampled over at most 200 agents, so it stays cheap for large networks).
fn marker_scale(net: &RunView<'_>) -> f64 {
    let n = net.agent_count();
    if n < 2 {
        return 0.5;
    }
    let stride = n.div_ceil(200);
    let mut nearest: Vec<f64> = (0..n)
        .step_by(stride)
        .map(|i| {
            let p = net.body(i).position;
            (0..n).filter(|&j| j != i).map(|j| (net.body(j).position - p).norm()).fold(f64::INFINITY, f64::min)
        })
        .filter(|d| d.is_finite())
        .collect();
    if nearest.is_empty() {
        return 0.5;
    }
    nearest.sort_by(f64::total_cmp);
    (nearest[nearest.len() / 2] / 6.0).clamp(0.02, 10.0)
}

/// Appends one row: the arrows of the active graph, sender to receiver, shortened to leave the
/// bodies clear.
fn push_graph(rows: &mut Rows, net: &RunView<'_>, scale: f64) {
    let topo = net.active_topology();
    let before = rows.a.len();
    let gap = 1.5 * scale;
    for i in 0..net.agent_count() {
        let to = net.body(i).position;
        for e in topo.in_edges(i) {
            let from = net.body(e.sender as usize).position;
            let d = to - from;
            let len = d.norm();
            if len <= 2.0 * gap {
                continue;
            }
            let u = d / len;
            rows.a.push(f3(&(from + u * gap)));
            rows.b.push(f3(&(u * (len - 2.0 * gap))));
            // with imperfect links, an edge whose newest packet was lost is drawn dim
            if net.has_links() {
                let lost = net.packet_lost(e.edge as usize);
                rows.colors.push(if lost { color([200, 200, 200], 40) } else { color([200, 200, 200], 255) });
            }
        }
    }
    rows.lengths.push(rows.a.len() - before);
}
