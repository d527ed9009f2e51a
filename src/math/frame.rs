//! Orthonormal frames about a unit vector (Duff et al. 2017, "Building an orthonormal basis, revisited").

use glam::DVec3;

/// An orthonormal frame whose `z` axis is a given unit vector.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub x: DVec3,
    pub y: DVec3,
    pub z: DVec3,
}

impl Frame {
    /// Frame with `z = n` (`n` must be normalised).
    pub fn from_z(n: DVec3) -> Self {
        debug_assert!((n.length_squared() - 1.0).abs() < 1e-9);
        let sign = 1.0f64.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let x = DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let y = DVec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { x, y, z: n }
    }

    /// Local coordinates to world.
    #[inline]
    pub fn to_world(&self, v: DVec3) -> DVec3 {
        self.x * v.x + self.y * v.y + self.z * v.z
    }

    /// World coordinates to local.
    #[inline]
    pub fn to_local(&self, v: DVec3) -> DVec3 {
        DVec3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn frames_are_orthonormal(x in -1.0f64..1.0, y in -1.0f64..1.0, z in -1.0f64..1.0) {
            let v = DVec3::new(x, y, z);
            prop_assume!(v.length() > 1e-3);
            let n = v.normalize();
            let f = Frame::from_z(n);
            prop_assert!((f.x.length() - 1.0).abs() < 1e-12);
            prop_assert!((f.y.length() - 1.0).abs() < 1e-12);
            prop_assert!(f.x.dot(f.y).abs() < 1e-12);
            prop_assert!(f.x.dot(f.z).abs() < 1e-12);
            prop_assert!((f.x.cross(f.y) - f.z).length() < 1e-12);
        }
    }
}
