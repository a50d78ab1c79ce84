//! A compliant contact with a plane: a spring–damper normal force and optional
//! viscous friction, at chosen points of chosen frames (Hunt–Crossley-free
//! linear model, the usual penalty contact of simulators).
//!
//! With n the plane's unit normal (pointing out of the surface), p₀ a point of
//! it, and a contact point at p with velocity ṗ: the penetration δ = −(p − p₀)·n.
//! If δ > 0, the force on the robot is
//! `f = max(0, k δ − c ṗ·n) n − c_t (ṗ − (ṗ·n) n)` (no pull, friction only in contact);
//! else zero.

use crate::error::{Error, Result};
use crate::spatial::Vec3;

/// A plane the robot can touch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub point: Vec3,
    /// Unit normal, out of the surface.
    pub normal: Vec3,
    /// Normal stiffness k (N/m) and damping c (N s/m).
    pub stiffness: f64,
    pub damping: f64,
    /// Viscous tangential friction c_t (N s/m); 0 for a frictionless plane.
    pub friction: f64,
}

impl Plane {
    /// Validates and normalises: finite point, a non-zero normal, k > 0, c ≥ 0, c_t ≥ 0.
    pub fn new(point: Vec3, normal: Vec3, stiffness: f64, damping: f64, friction: f64) -> Result<Self> {
        if !point.iter().chain(normal.iter()).all(|x| x.is_finite()) {
            return Err(Error::invalid("plane", "point and normal must be finite"));
        }
        let nn = normal.norm();
        if nn < 1e-12 {
            return Err(Error::invalid("plane normal", "must be non-zero"));
        }
        crate::control::check_gain("plane stiffness", stiffness)?;
        crate::control::check_gain("plane damping", damping)?;
        crate::control::check_gain("plane friction", friction)?;
        if stiffness == 0.0 {
            return Err(Error::invalid("plane stiffness", "must be positive"));
        }
        Ok(Plane { point, normal: normal / nn, stiffness, damping, friction })
    }

    /// The force on the robot at a point p moving with ṗ (world).
    #[inline]
    pub fn force(&self, p: &Vec3, pdot: &Vec3) -> Vec3 {
        let depth = -(p - self.point).dot(&self.normal);
        if depth <= 0.0 {
            return Vec3::zeros();
        }
        let vn = pdot.dot(&self.normal);
        let fn_ = (self.stiffness * depth - self.damping * vn).max(0.0);
        let vt = pdot - self.normal * vn;
        self.normal * fn_ - vt * self.friction
    }
}

/// A contact point: a point (frame coordinates) of a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    pub frame: usize,
    pub point: Vec3,
}
