//! The engine's side of imperfect links ([`crate::link`]): the packets each agent has sent,
//! kept until they arrive, and the message each linked edge holds.
//!
//! Every agent's whole message (its state- and input-derived parts) is copied into a ring of
//! H packets when it sends (at the end of the first stage of a step, so that the packet holds
//! what the sender published at t_m); H covers the largest delay. For each edge between agents
//! and each packet, the engine draws at sending time whether it is lost and when it arrives. At
//! the start of each step it gives every edge the newest packet that has arrived, copied into
//! the edge's own *held* message, which receivers read through the [`Mailbox`](super::mailbox::Mailbox)
//! in place of the sender's current message. So a packet arriving inside a step is used from the
//! next step on (the links' timing resolution is the step), and a packet sent at t_m with no
//! delay is used from the step after t_m. Nothing is allocated after assembly.

use crate::clock::SampleClock;
use crate::lane::Real;
use crate::link::LinkSpec;
use crate::random::purpose_key;

/// An edge that no link serves (a reference's edge, or every edge without links).
pub(crate) const NOT_LINKED: u32 = u32::MAX;

/// What a linked edge's traffic was over the run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinkStats {
    /// Packets sent on the edge.
    pub sent: u64,
    /// Packets lost.
    pub lost: u64,
    /// Packets that were still on their way when the ring of kept packets came round to them
    /// (zero unless steps are much shorter than the spec's step).
    pub expired: u64,
}

/// One edge that a link serves.
#[derive(Clone)]
struct LinkedEdge {
    sender: u32,
    /// Its model: 0 for the network's link, k for `overrides[k − 1]`.
    model: u16,
    key: u64,
    /// The Gilbert–Elliott state.
    bad: bool,
    /// The number of the packet held (its send time is in `LinkState::held_time`).
    current: u64,
    stats: LinkStats,
}

/// The links of a model: their laws, clock and the ring of packets they need.
pub(crate) struct LinkModel {
    /// The network's link, then the models of particular edges.
    models: Vec<LinkSpec>,
    /// (receiver, sender) → model, for the edges whose link is their own.
    model_of: std::collections::BTreeMap<(usize, usize), u16>,
    clock: Option<SampleClock>,
    ring: usize,
    /// For each model edge, its row among the linked edges, or [`NOT_LINKED`].
    row: Vec<u32>,
    agents: usize,
    ms: usize,
    is: usize,
}

/// What the links of one run hold: the packets sent, the fate of each on each edge, and the
/// message each edge holds.
#[derive(Clone)]
pub(crate) struct LinkState<R = f64> {
    /// Packets sent so far: the next packet's number.
    sent: u64,
    send_time: Vec<f64>,
    state_ring: Vec<R>,
    input_ring: Vec<R>,
    edges: Vec<LinkedEdge>,
    /// For each linked edge and ring slot: when the packet arrives (infinite: lost).
    arrival: Vec<f64>,
    held_state: Vec<R>,
    held_input: Vec<R>,
    /// One held time per linked edge: when the packet it holds was sent.
    held_time: Vec<f64>,
    /// 1 for each linked edge whose newest packet was lost (read by evaluations).
    lost_flags: Vec<f64>,
}

/// What an evaluation reads of the links: each edge's held message and its time.
pub(crate) struct LinkView<'a, R = f64> {
    pub row: &'a [u32],
    pub held_state: &'a [R],
    pub held_input: &'a [R],
    pub held_time: &'a [f64],
    /// 1 for each linked edge whose newest packet was lost, else 0.
    pub lost: &'a [f64],
    pub ms: usize,
    pub is: usize,
}

impl<R> Clone for LinkView<'_, R> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<R> Copy for LinkView<'_, R> {}

impl<'a, R> LinkView<'a, R> {
    /// The held message of linked row `r`: (state-derived part, packed input-derived part).
    #[inline]
    pub fn held(self, r: usize) -> (&'a [R], &'a [R]) {
        (&self.held_state[r * self.ms..(r + 1) * self.ms], &self.held_input[r * self.is..(r + 1) * self.is])
    }
}

/// The most numbers the packets kept may take (a 10 s delay at 10^6 packets per second on a
/// large network would not fit in memory).
pub(crate) const MAX_RING_NUMBERS: usize = 1 << 28;

impl LinkModel {
    /// Links for `edges` (receiver, sender, is a reference's edge) of a network of `agents`
    /// agents whose messages are `ms` numbers (`is` packed input-derived), sending at the
    /// spec's rate or once per step of length `step`; the edges (receiver, sender) of
    /// `overrides` have links of their own (the rate is the network's).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        spec: &LinkSpec,
        overrides: &[((usize, usize), LinkSpec)],
        edges: &[(usize, usize, bool)],
        agents: usize,
        ms: usize,
        is: usize,
        step: f64,
    ) -> Result<LinkModel, String> {
        let clock = spec.rate.map(SampleClock::from_rate);
        let period = clock.map_or(step, |c| c.period());
        let mut models = vec![spec.clone()];
        models.extend(overrides.iter().map(|(_, l)| LinkSpec { rate: spec.rate, ..l.clone() }));
        let model_of: std::collections::BTreeMap<(usize, usize), u16> =
            overrides.iter().enumerate().map(|(k, (ends, _))| (*ends, (k + 1) as u16)).collect();
        let max_delay = models.iter().map(LinkSpec::max_delay).fold(0.0, f64::max);
        // a step may be shortened to land on a sampling time: keep twice the packets a delay spans
        let ring = 2 * (max_delay / period).ceil() as usize + 4;
        let numbers = ring.saturating_mul(agents).saturating_mul(ms + is);
        if numbers > MAX_RING_NUMBERS {
            return Err(format!(
                "keeping the packets of a {max_delay} s delay at one per {period} s for {agents} agents takes {numbers} numbers, more than {MAX_RING_NUMBERS}: shorten the delay or give the link a lower `rate`"
            ));
        }
        let mut row = vec![NOT_LINKED; edges.len()];
        let mut linked = 0u32;
        for (e, &(_, _, reference)) in edges.iter().enumerate() {
            if !reference {
                row[e] = linked;
                linked += 1;
            }
        }
        Ok(LinkModel { models, model_of, clock, ring, row, agents, ms, is })
    }

    /// The state of the links as a run starts, for `edges` (receiver, sender, is a reference's
    /// edge) and the nodes' keys.
    pub fn start_state<R: Real>(&self, edges: &[(usize, usize, bool)], keys: &[u64]) -> LinkState<R> {
        let mut linked = Vec::new();
        for &(receiver, sender, reference) in edges {
            if reference {
                continue;
            }
            linked.push(LinkedEdge {
                sender: sender as u32,
                model: self.model_of.get(&(receiver, sender)).copied().unwrap_or(0),
                key: purpose_key(keys[receiver], keys[sender], "link"),
                bad: false,
                current: 0,
                stats: LinkStats::default(),
            });
        }
        let (n, ring) = (linked.len(), self.ring);
        LinkState {
            sent: 0,
            send_time: vec![0.0; ring],
            state_ring: vec![R::zero(); ring * self.agents * self.ms],
            input_ring: vec![R::zero(); ring * self.agents * self.is],
            edges: linked,
            arrival: vec![f64::INFINITY; n * ring],
            held_state: vec![R::zero(); n * self.ms],
            held_input: vec![R::zero(); n * self.is],
            held_time: vec![0.0; n],
            lost_flags: vec![0.0; n],
        }
    }

    /// The packet rate, Hz, when packets go at a rate.
    pub fn rate(&self) -> Option<f64> {
        self.models[0].rate
    }

    /// The next sending time after t, when packets go at a rate (the run lands on it).
    pub fn next_send(&self, t: f64) -> Option<f64> {
        self.clock.map(|c| c.next_after(t))
    }

    /// The row of a model edge among the linked ones.
    pub fn row(&self, edge: usize) -> Option<usize> {
        let r = self.row[edge];
        (r != NOT_LINKED).then_some(r as usize)
    }
}

impl<R: Real> LinkState<R> {
    /// What evaluations read.
    pub fn view<'a>(&'a self, model: &'a LinkModel) -> LinkView<'a, R> {
        LinkView {
            row: &model.row,
            held_state: &self.held_state,
            held_input: &self.held_input,
            held_time: &self.held_time,
            lost: &self.lost_flags,
            ms: model.ms,
            is: model.is,
        }
    }

    /// At t = 0, after x(0) is computed: every agent sends packet 0, and every edge holds it at
    /// once (the agents start knowing each other's initial messages).
    pub fn start(&mut self, model: &LinkModel, state_message: &[R], input_message: &[R]) {
        self.sent = 0;
        self.send(model, 0.0, state_message, input_message);
        for r in 0..self.edges.len() {
            self.hold(model, r, 0);
            self.edges[r].stats = LinkStats::default();
            self.lost_flags[r] = 0.0;
        }
    }

    /// Whether the senders send a packet at t (at the end of a first stage at t).
    pub fn due(&self, model: &LinkModel, t: f64) -> bool {
        match model.clock {
            None => true,
            Some(c) => c.index_at(t) >= self.sent,
        }
    }

    /// Every agent sends its current message as the next packet; each edge's fate is drawn.
    pub fn send(&mut self, model: &LinkModel, t: f64, state_message: &[R], input_message: &[R]) {
        let (m, h) = (self.sent, model.ring);
        let slot = (m % h as u64) as usize;
        // the packet that slot held is gone: count it where it had not arrived
        if m >= h as u64 {
            let old = m - h as u64;
            for (r, e) in self.edges.iter_mut().enumerate() {
                let a = self.arrival[r * h + slot];
                if a.is_finite() && old > e.current && a > t {
                    e.stats.expired += 1;
                }
            }
        }
        self.send_time[slot] = t;
        let (ms, is) = (model.ms, model.is);
        for node in 0..model.agents {
            let at = node * h + slot;
            self.state_ring[at * ms..(at + 1) * ms].copy_from_slice(&state_message[node * ms..(node + 1) * ms]);
            self.input_ring[at * is..(at + 1) * is].copy_from_slice(&input_message[node * is..(node + 1) * is]);
        }
        for (r, e) in self.edges.iter_mut().enumerate() {
            let law = &model.models[e.model as usize];
            let lost = law.lost(e.key, m, &mut e.bad);
            self.lost_flags[r] = lost as u8 as f64;
            e.stats.sent += 1;
            e.stats.lost += lost as u64;
            self.arrival[r * h + slot] = if lost { f64::INFINITY } else { t + law.delay_of(e.key, m) };
        }
        self.sent += 1;
    }

    /// At the start of a step at t: each edge takes the newest packet that has arrived.
    pub fn deliver(&mut self, model: &LinkModel, t: f64) {
        let h = model.ring as u64;
        let oldest = self.sent.saturating_sub(h);
        for r in 0..self.edges.len() {
            let current = self.edges[r].current;
            let mut newest = None;
            for m in (oldest.max(current + 1)..self.sent).rev() {
                if self.arrival[r * model.ring + (m % h) as usize] <= t + 1e-9 {
                    newest = Some(m);
                    break;
                }
            }
            if let Some(m) = newest {
                self.hold(model, r, m);
            }
        }
    }

    /// Edge row r now holds packet m (which must still be in the ring).
    fn hold(&mut self, model: &LinkModel, r: usize, m: u64) {
        let (ms, is, h) = (model.ms, model.is, model.ring);
        let slot = (m % h as u64) as usize;
        let e = &mut self.edges[r];
        let at = e.sender as usize * h + slot;
        self.held_state[r * ms..(r + 1) * ms].copy_from_slice(&self.state_ring[at * ms..(at + 1) * ms]);
        self.held_input[r * is..(r + 1) * is].copy_from_slice(&self.input_ring[at * is..(at + 1) * is]);
        e.current = m;
        self.held_time[r] = self.send_time[slot];
    }

    /// Edge `edge` now carries the packets of `sender` (an edge slot of a state-dependent
    /// schedule that takes a new sender): it holds that sender's newest packet.
    pub fn reassign(&mut self, model: &LinkModel, edge: usize, sender: usize, keys: &[u64], receiver: usize) {
        let Some(r) = model.row(edge) else { return };
        if self.sent == 0 {
            return;
        }
        let e = &mut self.edges[r];
        e.sender = sender as u32;
        e.model = model.model_of.get(&(receiver, sender)).copied().unwrap_or(0);
        e.key = purpose_key(keys[receiver], keys[sender], "link");
        e.bad = false;
        for a in &mut self.arrival[r * model.ring..(r + 1) * model.ring] {
            *a = f64::INFINITY;
        }
        self.hold(model, r, self.sent - 1);
    }

    /// The traffic of a model edge so far.
    pub fn stats(&self, model: &LinkModel, edge: usize) -> Option<LinkStats> {
        model.row(edge).map(|r| self.edges[r].stats)
    }

    /// Whether the newest packet sent on a model edge was lost.
    pub fn last_lost(&self, model: &LinkModel, edge: usize) -> bool {
        model.row(edge).is_some_and(|r| self.lost_flags[r] != 0.0)
    }
}
