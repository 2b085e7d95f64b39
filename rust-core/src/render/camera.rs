//! Pinhole and parallel cameras: one ray per pixel centre (the image-order raycasting of
//! 3.4.3, "a ray through the viewpoint and the pixel location").

use glam::DVec3;

use crate::Error;

/// How the view volume maps to the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Perspective with the vertical field of view in degrees, in (0, 180).
    Perspective { fov_y_deg: f64 },
    /// Parallel projection; `parallel_scale` is half the view height in world units (VTK's
    /// ParallelScale).
    Orthographic { parallel_scale: f64 },
}

/// A camera looking from `eye` towards `target`, `up` giving the image's vertical direction
/// (it need not be orthogonal to the view direction, only not parallel to it). Pixel (x, y)
/// has its centre at ((x + ½)/width, (y + ½)/height) of the image, row 0 at the top.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: [f64; 3],
    pub target: [f64; 3],
    pub up: [f64; 3],
    pub projection: Projection,
    pub width: usize,
    pub height: usize,
}

/// Largest image accepted, in pixels (8192², 1 GiB of f32 RGBA): a size from input must
/// not be able to request an allocation the machine cannot make.
pub(crate) const MAX_PIXELS: usize = 1 << 26;

impl Camera {
    pub fn perspective(
        eye: [f64; 3],
        target: [f64; 3],
        up: [f64; 3],
        fov_y_deg: f64,
        width: usize,
        height: usize,
    ) -> Camera {
        Camera {
            eye,
            target,
            up,
            projection: Projection::Perspective { fov_y_deg },
            width,
            height,
        }
    }

    pub fn orthographic(
        eye: [f64; 3],
        target: [f64; 3],
        up: [f64; 3],
        parallel_scale: f64,
        width: usize,
        height: usize,
    ) -> Camera {
        Camera {
            eye,
            target,
            up,
            projection: Projection::Orthographic { parallel_scale },
            width,
            height,
        }
    }

    /// The validated orthonormal frame the rays are generated from.
    pub(crate) fn frame(&self) -> Result<Frame, Error> {
        let bad = |m: String| Err(Error::InvalidArgument(m));
        if self.width == 0 || self.height == 0 {
            return bad(format!(
                "image size {}×{} has no pixels",
                self.width, self.height
            ));
        }
        if self
            .width
            .checked_mul(self.height)
            .is_none_or(|n| n > MAX_PIXELS)
        {
            return bad(format!(
                "image size {}×{} exceeds {MAX_PIXELS} pixels",
                self.width, self.height
            ));
        }
        let all = [self.eye, self.target, self.up];
        if all.iter().flatten().any(|v| !v.is_finite()) {
            return bad(format!(
                "camera eye {:?}, target {:?}, up {:?} must be finite",
                self.eye, self.target, self.up
            ));
        }
        let (eye, target, up) = (
            DVec3::from(self.eye),
            DVec3::from(self.target),
            DVec3::from(self.up),
        );
        let fwd = (target - eye).normalize_or_zero();
        if fwd == DVec3::ZERO || !fwd.is_finite() {
            return bad("camera eye and target coincide".into());
        }
        let right = fwd.cross(up).normalize_or_zero();
        if right == DVec3::ZERO || !right.is_finite() || fwd.cross(up).length() < 1e-9 * up.length()
        {
            return bad(format!(
                "camera up {:?} is zero or parallel to the view direction",
                self.up
            ));
        }
        let up = right.cross(fwd);
        let half_h = match self.projection {
            Projection::Perspective { fov_y_deg } => {
                if !(fov_y_deg.is_finite() && fov_y_deg > 0.0 && fov_y_deg < 180.0) {
                    return bad(format!(
                        "perspective field of view {fov_y_deg}° is not in (0, 180)"
                    ));
                }
                (fov_y_deg.to_radians() * 0.5).tan()
            }
            Projection::Orthographic { parallel_scale } => {
                if !(parallel_scale.is_finite() && parallel_scale > 0.0) {
                    return bad(format!(
                        "parallel scale {parallel_scale} must be finite and positive"
                    ));
                }
                parallel_scale
            }
        };
        Ok(Frame {
            eye,
            fwd,
            right,
            up,
            perspective: matches!(self.projection, Projection::Perspective { .. }),
            half_h,
            aspect: self.width as f64 / self.height as f64,
            pixel_x: 2.0 / self.width as f64,
            pixel_y: 2.0 / self.height as f64,
            width: self.width,
            height: self.height,
        })
    }
}

/// A validated camera: orthonormal basis and the half height of the view at unit depth
/// (perspective, tan(fov/2)) or in world units (parallel).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    pub eye: DVec3,
    pub fwd: DVec3,
    pub right: DVec3,
    pub up: DVec3,
    pub perspective: bool,
    pub half_h: f64,
    pub aspect: f64,
    /// Pixel size in normalised device coordinates (multiplied, not divided, per ray).
    pixel_x: f64,
    pixel_y: f64,
    pub width: usize,
    pub height: usize,
}

impl Frame {
    /// Origin and unit direction of the ray through the centre of pixel (x, y). Parallel rays
    /// start in the plane through the eye orthogonal to the view direction.
    #[inline]
    pub fn ray(&self, x: usize, y: usize) -> (DVec3, DVec3) {
        let sx = ((x as f64 + 0.5) * self.pixel_x - 1.0) * self.aspect * self.half_h;
        let sy = (1.0 - (y as f64 + 0.5) * self.pixel_y) * self.half_h;
        if self.perspective {
            let d = (self.fwd + self.right * sx + self.up * sy).normalize();
            (self.eye, d)
        } else {
            (self.eye + self.right * sx + self.up * sy, self.fwd)
        }
    }

    /// Pixels covered by a length of 1 seen at point `p` (projection of a ball of that
    /// diameter, 5.5.4); infinite at or behind the eye plane.
    pub fn pixels_per_unit(&self, p: DVec3) -> f64 {
        let scale = self.height as f64 / (2.0 * self.half_h);
        if !self.perspective {
            return scale;
        }
        let z = (p - self.eye).dot(self.fwd);
        if z <= 0.0 {
            f64::INFINITY
        } else {
            scale / z
        }
    }
}
