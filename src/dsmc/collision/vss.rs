//! Variable soft sphere (VSS) scattering (Koura & Matsumoto, Phys. Fluids A 3, 2459, 1991; Bird 1994
//! eqs. 2.22 and 3.64): the cross-section is the VHS one, the deflection angle chi of the relative
//! velocity follows `b = d cos^alpha(chi/2)`, i.e. for an impact parameter uniform over the disc
//! `cos chi = 2 U^(1/alpha) - 1` (alpha = 1: isotropic, the hard sphere). Dsmcfoam has no VSS.

use super::Vec3;
use crate::rng::Rng;
use rand::Rng as _;

/// The post-collision relative velocity direction: `g_hat` (the unit pre-collision relative
/// velocity) deflected by chi, `cos chi = 2 U^(1/alpha) - 1`, about a uniform azimuth.
#[inline]
pub fn scatter(g_hat: Vec3, alpha_inv: f64, rng: &mut Rng) -> Vec3 {
    let u: f64 = rng.gen();
    let cos_x = 2.0 * u.powf(alpha_inv) - 1.0;
    let sin_x = (1.0 - cos_x * cos_x).max(0.0).sqrt();
    let eps = std::f64::consts::TAU * rng.gen::<f64>();
    let (se, ce) = eps.sin_cos();
    let (e1, e2) = orthonormal_pair(g_hat);
    g_hat * cos_x + (e1 * ce + e2 * se) * sin_x
}

/// Two unit vectors that make a right-handed orthonormal basis with the unit vector `n`
/// (Duff et al., "Building an orthonormal basis, revisited", JCGT 6(1), 2017).
#[inline]
pub fn orthonormal_pair(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_orthonormal() {
        for n in [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 2.0, -3.0).normalize(),
            Vec3::new(-0.3, 0.1, 0.2).normalize(),
        ] {
            let (a, b) = orthonormal_pair(n);
            for (x, y) in [(a, b), (a, n), (b, n)] {
                assert!(x.dot(&y).abs() < 1e-14);
            }
            assert!((a.norm() - 1.0).abs() < 1e-14 && (b.norm() - 1.0).abs() < 1e-14);
        }
    }
}
