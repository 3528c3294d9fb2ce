//! How a body looks in a 3D view: shapes in its body frame, and arrows that follow its signals.
//!
//! A plant describes its looks once ([`crate::plant::Plant::visual`]); a recorder draws them
//! attached to the body's pose. The framework draws no vehicle of its own: it only knows boxes,
//! ellipsoids and arrows.

/// The colour of agent k, the same in every view and figure: matplotlib's tab10, then
/// evenly spread hues.
pub fn agent_color(k: usize) -> [u8; 3] {
    const TAB10: [[u8; 3]; 10] = [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [127, 127, 127],
        [188, 189, 34],
        [23, 190, 207],
    ];
    if let Some(c) = TAB10.get(k) {
        return *c;
    }
    // golden-ratio hue steps, fixed saturation and value
    let h = (k as f64 * 0.618_033_988_75).fract() * 6.0;
    let (s, v) = (0.65, 0.85);
    let c = v * s;
    let x = c * (1.0 - (h % 2.0 - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    let byte = |u: f64| ((u + m) * 255.0).round() as u8;
    [byte(r), byte(g), byte(b)]
}

/// A colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tint {
    /// The agent's own colour (one per agent, the same in every view and plot).
    Agent,
    /// A fixed sRGB colour.
    Rgb(u8, u8, u8),
}

/// A solid shape in the body frame (m).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A box with its centre and half sizes along the body axes.
    Box {
        /// Centre.
        center: [f64; 3],
        /// Half sizes.
        half_size: [f64; 3],
        /// Colour.
        tint: Tint,
    },
    /// An ellipsoid with its centre and semi-axes along the body axes.
    Ellipsoid {
        /// Centre.
        center: [f64; 3],
        /// Semi-axes.
        half_size: [f64; 3],
        /// Colour.
        tint: Tint,
    },
}

/// An arrow in the body frame whose length follows a number of the agent bus (a thrust).
#[derive(Clone, Debug, PartialEq)]
pub struct SignalArrow {
    /// The agent-bus signal.
    pub signal: String,
    /// Which of its numbers.
    pub component: usize,
    /// The arrow's direction in the body frame (a unit vector).
    pub direction: [f64; 3],
    /// Metres of arrow per unit of the signal.
    pub scale: f64,
    /// What it shows (`thrust`).
    pub label: String,
}

/// The looks of a body.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// Shapes, in the body frame.
    pub shapes: Vec<Shape>,
    /// Length of the body axes drawn at the origin, m.
    pub axis_length: f64,
    /// Arrows following signals.
    pub arrows: Vec<SignalArrow>,
}

impl Visual {
    /// A small sphere with short axes: what a body looks like when its plant says nothing.
    pub fn marker(radius: f64) -> Self {
        Visual {
            shapes: vec![Shape::Ellipsoid { center: [0.0; 3], half_size: [radius; 3], tint: Tint::Agent }],
            axis_length: 2.0 * radius,
            arrows: Vec::new(),
        }
    }
}

impl Default for Visual {
    fn default() -> Self {
        Visual::marker(0.2)
    }
}
