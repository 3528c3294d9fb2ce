//! The 3D view's uncertainty ellipsoids: where an estimator puts the sender of an edge, the
//! ellipsoid {x : (x − ζ̂)ᵀ Σ⁻¹ (x − ζ̂) ≤ 2²} of its covariance Σ (a [`Role::PositionCovariance`]
//! signal), drawn in the world frame as R Σ Rᵀ around ξ_i + R ζ̂.
//!
//! [`Role::PositionCovariance`]: crate::signal::Role::PositionCovariance

use nalgebra::{Matrix3, SymmetricEigen, UnitQuaternion, Vector3};
use rerun::{Color, Ellipsoids3D, FillMode, Quaternion, RecordingStream, RecordingStreamResult, TimeColumn};

/// How many standard deviations the ellipsoid's half-axes are.
const SIGMAS: f64 = 2.0;

/// The ellipsoids of the samples buffered since the last send, row by row.
#[derive(Default)]
pub(super) struct Ellipsoids {
    lengths: Vec<usize>,
    row_start: usize,
    centers: Vec<[f32; 3]>,
    half_sizes: Vec<[f32; 3]>,
    rotations: Vec<Quaternion>,
    colors: Vec<Color>,
}

impl Ellipsoids {
    /// The entity's static look.
    pub(super) fn log_static(rec: &RecordingStream) -> RecordingStreamResult<()> {
        rec.log_static(
            "world/uncertainty",
            &Ellipsoids3D::update_fields().with_fill_mode(FillMode::MajorWireframe).with_line_radii([0.006f32]),
        )
    }

    /// One ellipsoid: centre (world), covariance Σ in the body frame of `rotation` (body to
    /// world), colour. A covariance that is not a number or not positive draws nothing.
    pub(super) fn push(
        &mut self,
        center: &Vector3<f64>,
        covariance: &Matrix3<f64>,
        rotation: &Matrix3<f64>,
        color: Color,
    ) {
        let world = rotation * covariance * rotation.transpose();
        if !world.iter().all(|v| v.is_finite()) {
            return;
        }
        let eigen = SymmetricEigen::new(0.5 * (world + world.transpose()));
        if eigen.eigenvalues.iter().any(|&l| l < 0.0) {
            return;
        }
        let mut axes = eigen.eigenvectors;
        if axes.determinant() < 0.0 {
            axes.set_column(2, &(-axes.column(2)));
        }
        let q = UnitQuaternion::from_matrix(&axes).coords;
        let half = eigen.eigenvalues.map(|l| (SIGMAS * l.sqrt()) as f32);
        self.centers.push([center.x as f32, center.y as f32, center.z as f32]);
        self.half_sizes.push([half.x, half.y, half.z]);
        self.rotations.push(Quaternion::from_xyzw([q.x as f32, q.y as f32, q.z as f32, q.w as f32]));
        self.colors.push(color);
    }

    /// Ends the current sample's row.
    pub(super) fn end_row(&mut self) {
        self.lengths.push(self.centers.len() - self.row_start);
        self.row_start = self.centers.len();
    }

    /// Sends the buffered rows at `times` (one per row) and empties the buffer.
    pub(super) fn send(&mut self, rec: &RecordingStream, times: TimeColumn) -> RecordingStreamResult<()> {
        rec.send_columns(
            "world/uncertainty",
            [times],
            Ellipsoids3D::update_fields()
                .with_centers(self.centers.iter().copied())
                .with_half_sizes(self.half_sizes.iter().copied())
                .with_quaternions(self.rotations.iter().copied())
                .with_colors(self.colors.iter().copied())
                .columns(self.lengths.iter().copied())?,
        )?;
        *self = Ellipsoids::default();
        Ok(())
    }
}
