//! Where a run is on its time grid, kept with its state so that a run may stop at any time and
//! go on later (stepped from another program, or restored from a snapshot) exactly as if it had
//! not stopped.

/// The position of a run on its time grid.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Cursor {
    /// Whether x(0) has been computed.
    pub started: bool,
    /// Whether the first stage at t has been evaluated: the buses show (t, x), and the step
    /// from t may follow. (A first stage is not taken twice at one t: it moves the one-step
    /// delay of a cycle's edges and sends link packets.)
    pub evaluated: bool,
    /// Whether the graph switched at t (recorders hear of it after the first stage at t).
    pub just_switched: bool,
    /// The time the fixed-step grid last restarted (a boundary the run landed on), and the
    /// steps taken since: the next grid time is `grid_start + (grid_k + 1) · step`.
    pub grid_start: f64,
    pub grid_k: u64,
    /// Dormand–Prince: the next step to try (`None` before the first).
    pub h: Option<f64>,
    /// The last time the sampled laws were called at
    /// ([`crate::simulate::SampledLaw`]): they are not called twice at one t.
    pub laws_called_at: Option<f64>,
}
