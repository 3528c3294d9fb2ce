//! Where the 3D view's camera stands: so that the whole team and its trajectories are in sight.
//!
//! The recorder keeps the bounding box of everything it draws that moves (every agent's
//! position at every sample, the references' paths). The camera looks at the box's centre c
//! from the south-east and above, at the distance D = R / sin α from c, R the radius of the
//! sphere around the box (half its diagonal) and α = [`HALF_ANGLE`]: every point of the sphere,
//! so every point of the box, is then within α of the line of sight, inside a cone narrower
//! than the viewer's field of view. The layout is sent at the end of the run with the box of
//! the whole run (and, to a live viewer, at the start with a guess: the starting points, the
//! references' paths and the formation's slots along them), so a team that travels is framed
//! where it went.

use nalgebra::Vector3;

/// The half-angle of the cone the camera keeps everything in, rad (20°): the Rerun viewer's 3D
/// eye sees about 55° vertically, and the 3D view of the layout is about as wide as it is tall,
/// so a 40° cone fits in it with a margin.
pub const HALF_ANGLE: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// The direction from the target to the eye: from the south-east (−y, +x) and above.
const VIEW_FROM: [f64; 3] = [0.45, -0.9, 0.7];

/// The bounding box of points (empty until one is added).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// The smallest coordinates.
    pub lo: Vector3<f64>,
    /// The largest coordinates.
    pub hi: Vector3<f64>,
}

impl Default for Bounds {
    fn default() -> Self {
        Bounds { lo: Vector3::repeat(f64::INFINITY), hi: Vector3::repeat(f64::NEG_INFINITY) }
    }
}

impl Bounds {
    /// Adds a point (a point with a coordinate that is not finite is left out).
    pub fn add(&mut self, p: &Vector3<f64>) {
        if p.iter().all(|v| v.is_finite()) {
            self.lo = self.lo.inf(p);
            self.hi = self.hi.sup(p);
        }
    }

    /// Whether no point was added.
    pub fn is_empty(&self) -> bool {
        self.lo.x > self.hi.x
    }
}

/// A camera: where the eye is and the point it looks at, z up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    /// The eye.
    pub eye: Vector3<f64>,
    /// The point it looks at.
    pub target: Vector3<f64>,
}

impl Framing {
    /// The camera that keeps all of `bounds` within [`HALF_ANGLE`] of its line of sight (a
    /// camera 10 m from the origin for empty bounds).
    pub fn of(bounds: &Bounds) -> Framing {
        let from = Vector3::from(VIEW_FROM).normalize();
        if bounds.is_empty() {
            return Framing { eye: from * 10.0, target: Vector3::zeros() };
        }
        let target = 0.5 * (bounds.lo + bounds.hi);
        // a box smaller than a metre is shown as one a metre wide
        let radius = (0.5 * (bounds.hi - bounds.lo).norm()).max(0.5);
        // a hair more than R / sin α, so that rounding leaves the sphere's edge inside
        let distance = 1.01 * radius / HALF_ANGLE.sin();
        Framing { eye: target + from * distance, target }
    }

    /// The angle between the line of sight and the direction from the eye to p, rad.
    pub fn angle_to(&self, p: &Vector3<f64>) -> f64 {
        let (sight, to) = (self.target - self.eye, p - self.eye);
        sight.angle(&to)
    }

    /// Whether p is within [`HALF_ANGLE`] of the line of sight, in front of the eye.
    pub fn sees(&self, p: &Vector3<f64>) -> bool {
        self.angle_to(p) <= HALF_ANGLE
    }

    /// The eye and the target in the viewer's numbers.
    pub fn as_f32(&self) -> ([f32; 3], [f32; 3]) {
        let f = |v: &Vector3<f64>| [v.x as f32, v.y as f32, v.z as f32];
        (f(&self.eye), f(&self.target))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every corner of the box, and its centre, is seen; a point beside the target just outside
    /// the cone is not.
    #[test]
    fn the_whole_box_is_in_sight() {
        let mut b = Bounds::default();
        assert!(b.is_empty());
        b.add(&Vector3::new(-1.0, 1.0, 3.0));
        b.add(&Vector3::new(14.0, 10.0, 10.0));
        b.add(&Vector3::new(f64::NAN, 0.0, 0.0));
        assert_eq!((b.lo, b.hi), (Vector3::new(-1.0, 1.0, 3.0), Vector3::new(14.0, 10.0, 10.0)));
        let f = Framing::of(&b);
        for k in 0..8 {
            let corner = Vector3::new(
                if k & 1 == 0 { b.lo.x } else { b.hi.x },
                if k & 2 == 0 { b.lo.y } else { b.hi.y },
                if k & 4 == 0 { b.lo.z } else { b.hi.z },
            );
            assert!(f.sees(&corner), "corner {corner:?} at {} rad", f.angle_to(&corner));
        }
        assert!(f.sees(&f.target));
        // beside the target, a little outside the cone: not seen
        let sight = f.target - f.eye;
        let side = sight.cross(&Vector3::z()).normalize();
        let edge = sight.norm() * HALF_ANGLE.tan();
        assert!(f.sees(&(f.target + 0.99 * edge * side)) && !f.sees(&(f.target + 1.01 * edge * side)));
        // the target is the box's centre, seen from above and the south-east
        assert!(f.eye.z > f.target.z && f.eye.x > f.target.x && f.eye.y < f.target.y);
    }
}
