//! Gas-to-parcel momentum and heat in the free-molecular regime (Gallis, Torczynski & Rader 2001,
//! Phys. Fluids 13, 3482; physics.md 1.1-1.3), the Loth et al. (2021, AIAA J. 59(8))
//! transition-regime drag (physics.md 1.5), and the integrators of the parcel velocity and
//! temperature that stay exact and stable for any time step.
//!
//! The per-molecule Green's functions are pure functions of one molecule's velocity relative to
//! the parcel; the cell sum ([`cell_sum`]) runs over plain slices of the DSMC simulators of the
//! parcel's cell (velocity, mass, weight, rotational energy and degrees of freedom), so that the
//! DSMC phase only has to hand over its per-cell arrays.
#![allow(clippy::needless_range_loop)]

use crate::foam::mesh_io::Vec3;
use crate::math::erf;
use std::f64::consts::PI;

/// Boltzmann constant, J/K (CODATA 2018, exact).
pub const K_B: f64 = 1.380_649e-23;

/// The gas-surface interaction of the grains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Fraction of molecules reflected specularly, epsilon.
    pub specular: f64,
    /// Thermal accommodation of the diffusely reflected ones, alpha.
    pub accommodation: f64,
}

/// Force on a sphere of radius `r` at temperature `tp` from one molecule of mass `m` per unit
/// number density (N m3), `c` = molecule velocity minus parcel velocity (physics.md 1.1):
/// `F' = pi R^2 m c [ (1 + 4/9 (1-eps)(1-alpha)) |c| + (1-eps) alpha (sqrt(pi)/3) sqrt(2 k Tp/m) ]`.
/// The polyatomic form of rarefiedMultiphaseFoam (alpha = 1) is the same expression.
#[inline]
pub fn force_per_molecule(c: &Vec3, m: f64, r: f64, tp: f64, s: Surface) -> Vec3 {
    let cm = c.norm();
    let diffuse = 1.0 - s.specular;
    let k = 1.0 + 4.0 / 9.0 * diffuse * (1.0 - s.accommodation);
    let b = diffuse * s.accommodation * (PI.sqrt() / 3.0) * (2.0 * K_B * tp / m).sqrt();
    c * (PI * r * r * m * (k * cm + b))
}

/// Heat to the sphere from one molecule per unit number density (W m3), with the molecule's
/// rotational energy `e_rot` and rotational degrees of freedom `zeta` (0 for a monatomic gas):
/// `Q' = pi R^2 (1-eps) alpha |c| [ m |c|^2/2 + E_rot - (2 + zeta/2) k Tp ]`. Vibrational energy is
/// not exchanged (as in rarefiedMultiphaseFoam). Linear in Tp: see [`heat_split`].
#[inline]
pub fn heat_per_molecule(
    c: &Vec3,
    m: f64,
    r: f64,
    tp: f64,
    e_rot: f64,
    zeta: f64,
    s: Surface,
) -> f64 {
    let (a, b) = heat_split(c, m, r, e_rot, zeta, s);
    a - b * tp
}

/// `Q' = a - b Tp` for one molecule: returns (a, b).
#[inline]
pub fn heat_split(c: &Vec3, m: f64, r: f64, e_rot: f64, zeta: f64, s: Surface) -> (f64, f64) {
    let cm = c.norm();
    let f = PI * r * r * (1.0 - s.specular) * s.accommodation * cm;
    (
        f * (0.5 * m * cm * cm + e_rot),
        f * (2.0 + 0.5 * zeta) * K_B,
    )
}

/// Isotropic part of the Jacobian -dF'/dv_p (trace / 3) for one molecule, kg m3/s: the linear
/// relaxation rate of the parcel velocity times its mass per unit number density.
/// `-dF'_i/dv_j = pi R^2 m [ k (|c| d_ij + c_i c_j/|c|) + b d_ij ]`, trace/3 = pi R^2 m (4/3 k |c| + b).
#[inline]
pub fn relaxation_per_molecule(c: &Vec3, m: f64, r: f64, tp: f64, s: Surface) -> f64 {
    let diffuse = 1.0 - s.specular;
    let k = 1.0 + 4.0 / 9.0 * diffuse * (1.0 - s.accommodation);
    let b = diffuse * s.accommodation * (PI.sqrt() / 3.0) * (2.0 * K_B * tp / m).sqrt();
    PI * r * r * m * (4.0 / 3.0 * k * c.norm() + b)
}

/// The DSMC simulators of one cell, column-wise, as the gas engine stores them.
pub struct GasCell<'a> {
    pub velocity: &'a [Vec3],
    /// Species index of each simulator.
    pub species: &'a [u16],
    /// Rotational energy of each simulator, J.
    pub e_rot: &'a [f64],
    /// Molecular mass per species, kg.
    pub species_mass: &'a [f64],
    /// Rotational degrees of freedom per species.
    pub species_zeta: &'a [f64],
    /// Real molecules per simulator (nEquivalentParticles).
    pub weight: f64,
    /// Cell volume, m3.
    pub volume: f64,
}

/// The cell sum for one parcel (physics.md 1.2): force F, heat `Q = a - b Tp` and the linear
/// relaxation coefficient `beta_m` (F ~ F0 - beta_m (v - v0)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Exchange {
    pub force: Vec3,
    pub heat_a: f64,
    pub heat_b: f64,
    pub beta_m: f64,
}

pub fn cell_sum(gas: &GasCell, vp: &Vec3, d: f64, tp: f64, s: Surface) -> Exchange {
    let r = 0.5 * d;
    let w = gas.weight / gas.volume;
    let mut x = Exchange::default();
    for j in 0..gas.velocity.len() {
        let sp = gas.species[j] as usize;
        let c = gas.velocity[j] - vp;
        let m = gas.species_mass[sp];
        x.force += force_per_molecule(&c, m, r, tp, s);
        let (a, b) = heat_split(&c, m, r, gas.e_rot[j], gas.species_zeta[sp], s);
        x.heat_a += a;
        x.heat_b += b;
        x.beta_m += relaxation_per_molecule(&c, m, r, tp, s);
    }
    x.force *= w;
    x.heat_a *= w;
    x.heat_b *= w;
    x.beta_m *= w;
    x
}

/// Advance the parcel velocity over `dt` under the force `f0` (at velocity `v0`) with linear
/// relaxation coefficient `beta_m` (force units per velocity), parcel mass `mp`: the exact
/// solution of `m dv/dt = f0 - beta_m (v - v0)`, `v = v0 + f0/beta_m (1 - exp(-beta_m dt/m))`.
/// Stable for any `dt`: a parcel never passes the velocity where the linearised force vanishes
/// (no overshoot, no oscillation); with `beta_m = 0` it is the explicit kick `v0 + f0 dt/m`.
#[inline]
pub fn advance_velocity(v0: &Vec3, f0: &Vec3, beta_m: f64, mp: f64, dt: f64) -> Vec3 {
    let x = beta_m * dt / mp;
    if x < 1e-8 {
        return v0 + f0 * (dt / mp);
    }
    v0 + f0 * (-(-x).exp_m1() / beta_m)
}

/// Advance the parcel temperature under `mp cp dT/dt = a - b T` exactly over `dt`.
#[inline]
pub fn advance_temperature(t0: f64, a: f64, b: f64, mp: f64, cp: f64, dt: f64) -> f64 {
    let x = b * dt / (mp * cp);
    if x < 1e-8 {
        return t0 + (a - b * t0) * dt / (mp * cp);
    }
    let t_eq = a / b;
    t_eq + (t0 - t_eq) * (-x).exp()
}

// ------------------------------------------------------------------------------------------
// Closed forms in a drifting Maxwellian (physics.md 1.3), s = U / v_m, v_m = sqrt(2kT/m).

/// Specular-sphere drag coefficient C_spec(s).
pub fn c_spec(s: f64) -> f64 {
    let s2 = s * s;
    (2.0 * s2 + 1.0) * (-s2).exp() / (PI.sqrt() * s2 * s)
        + (4.0 * s2 * s2 + 4.0 * s2 - 1.0) * erf(s) / (2.0 * s2 * s2)
}

/// Drag coefficient `F = 1/2 rho U^2 pi R^2 C_D` for specular fraction eps, accommodation alpha
/// and Tp/T.
pub fn drag_coefficient(s: f64, surf: Surface, tp_over_t: f64) -> f64 {
    let diffuse = 1.0 - surf.specular;
    (1.0 + 4.0 / 9.0 * diffuse * (1.0 - surf.accommodation)) * c_spec(s)
        + diffuse * surf.accommodation * 2.0 * PI.sqrt() / (3.0 * s) * tp_over_t.sqrt()
}

/// `<|c|>/v_m` and `<|c|^3>/v_m^3` of the relative speed.
pub fn speed_moments(s: f64) -> (f64, f64) {
    let e = (-s * s).exp() / PI.sqrt();
    let er = erf(s);
    let m1 = e + (s + 0.5 / s) * er;
    let m3 = (s * s + 2.5) * e + (s * s * s + 3.0 * s + 0.75 / s) * er;
    (m1, m3)
}

/// Monatomic heat in units of `pi R^2 n m v_m^3 (1-eps) alpha`:
/// `Q^ = <|c|^3>/(2 v_m^3) - (Tp/T) <|c|>/v_m`.
pub fn heat_hat(s: f64, tp_over_t: f64) -> f64 {
    let (m1, m3) = speed_moments(s);
    0.5 * m3 - tp_over_t * m1
}

// ------------------------------------------------------------------------------------------
// Loth et al. 2021 (physics.md 1.5; constants as in jCODE's `compute_drag_correction`, LOTH).

/// The free-molecular limit Loth's model uses, diffuse with full accommodation:
/// `C_FM = C_spec(s) + 2 sqrt(pi)/(3 s) sqrt(Tp/T)`.
pub fn c_fm(s: f64, tp_over_t: f64) -> f64 {
    c_spec(s) + 2.0 * PI.sqrt() / (3.0 * s) * tp_over_t.sqrt()
}

/// Loth et al. 2021 drag coefficient at particle Reynolds number `re`, Mach number `mach`, ratio
/// of specific heats `gamma`, Tp/T.
pub fn loth_cd(re: f64, mach: f64, gamma: f64, tp_over_t: f64) -> f64 {
    let m = mach;
    if re <= 45.0 {
        let s = m * (gamma / 2.0).sqrt();
        let kn = (PI * gamma / 2.0).sqrt() * m / re;
        let f_kn = 1.0 / (1.0 + kn * (2.514 + 0.8 * (-0.55 / kn).exp()));
        let cd1 = 24.0 / re * (1.0 + 0.15 * re.powf(0.687)) * f_kn;
        let cfm = c_fm(s, tp_over_t);
        let jm = if m <= 1.0 {
            2.26 - 0.1 / m + 0.14 / m.powi(3)
        } else {
            1.6 + 0.25 / m + 0.11 / (m * m) + 0.44 / m.powi(3)
        };
        let cd2 = cfm / (1.0 + (cfm / jm - 1.0) * (re / 45.0).sqrt());
        let m4 = m.powi(4);
        cd1 / (1.0 + m4) + m4 * cd2 / (1.0 + m4)
    } else {
        let cm = if m < 1.5 {
            1.65 + 0.65 * (4.0 * m - 3.4).tanh()
        } else {
            2.18 - 0.13 * (0.9 * m - 2.7).tanh()
        };
        let gm = if m < 0.8 {
            166.0 * m.powi(3) + 3.29 * m * m - 10.9 * m + 20.0
        } else {
            5.0 + 40.0 / m.powi(3)
        };
        let hm = if m < 1.0 {
            0.0239 * m.powi(3) + 0.212 * m * m - 0.074 * m + 1.0
        } else {
            0.93 + 1.0 / (3.5 + m.powi(5))
        };
        24.0 / re * (1.0 + 0.15 * re.powf(0.687)) * hm
            + 0.42 * cm / (1.0 + 42500.0 / re.powf(1.16 * cm) + gm / re.sqrt())
    }
}

/// Particle Reynolds number from Kn_p and Mach (Loth's relation `Kn_p = sqrt(pi gamma/2) M/Re`).
pub fn reynolds_from_knudsen(kn: f64, mach: f64, gamma: f64) -> f64 {
    (PI * gamma / 2.0).sqrt() * mach / kn
}

/// Relative difference of the free-molecular drag from Loth's, `(C_FM - C_Loth)/C_Loth`, at
/// Kn_p, Mach and gamma, Tp = T (the paper's figure: 13.36 % at Kn_p = 1, 5.97 % at Kn_p = 3, M = 0.5,
/// reproduced with gamma = 1.3 for water vapour).
pub fn fm_vs_loth(kn: f64, mach: f64, gamma: f64) -> f64 {
    let s = mach * (gamma / 2.0).sqrt();
    let re = reynolds_from_knudsen(kn, mach, gamma);
    let l = loth_cd(re, mach, gamma, 1.0);
    (c_fm(s, 1.0) - l) / l
}

// ------------------------------------------------------------------------------------------
// Two-way coupling: the gas molecules deflected by the parcels (physics.md 2.1, 2.3).

/// Two unit vectors perpendicular to the unit vector `a`.
#[inline]
fn perpendiculars(a: &Vec3) -> (Vec3, Vec3) {
    let helper = if a.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let e1 = a.cross(&helper).normalize();
    (e1, a.cross(&e1))
}

/// The indirect method's deflection (physics.md 2.3) of one molecule with velocity `c` relative
/// to the sphere: a uniform impact point over the projected disc (b = R sqrt(U)), the surface
/// normal there; specular with probability eps (mirror in the normal); otherwise diffuse:
/// accommodated with probability alpha (flux-weighted Maxwellian at Tp: normal speed
/// sqrt(-ln U)/beta, tangential Rayleigh sqrt(-ln U')/beta, beta = sqrt(m/2kTp), and the rotational
/// energy re-sampled from Gamma(zeta/2, k Tp), the equilibrium of zeta degrees of freedom) or
/// re-emitted in a cosine-law direction with its incident speed and rotational energy. Returns the
/// new relative velocity.
pub fn deflect_indirect(
    c: &Vec3,
    m: f64,
    tp: f64,
    zeta: f64,
    e_rot: &mut f64,
    s: Surface,
    rng: &mut crate::rng::Rng,
) -> Vec3 {
    use rand::Rng as _;
    use rand_distr::{Distribution, Gamma};
    let cm = c.norm();
    if cm == 0.0 {
        return *c;
    }
    let ch = c / cm;
    let (e1, e2) = perpendiculars(&ch);
    let b = rng.gen::<f64>().sqrt();
    let phi = std::f64::consts::TAU * rng.gen::<f64>();
    // Outward normal at the impact point (facing the incoming molecule).
    let n = (e1 * phi.cos() + e2 * phi.sin()) * b - ch * (1.0 - b * b).max(0.0).sqrt();
    if rng.gen::<f64>() < s.specular {
        return c - n * (2.0 * c.dot(&n));
    }
    let beta = (m / (2.0 * K_B * tp)).sqrt();
    let (t1, t2) = perpendiculars(&n);
    let psi = std::f64::consts::TAU * rng.gen::<f64>();
    let vn = (-(1.0 - rng.gen::<f64>()).ln()).sqrt() / beta;
    let vt = (-(1.0 - rng.gen::<f64>()).ln()).sqrt() / beta;
    let out = n * vn + (t1 * psi.cos() + t2 * psi.sin()) * vt;
    if rng.gen::<f64>() < s.accommodation {
        if zeta > 0.0 {
            if let Ok(g) = Gamma::new(0.5 * zeta, K_B * tp) {
                *e_rot = g.sample(rng);
            }
        }
        out
    } else {
        out * (cm / out.norm())
    }
}

/// The Loth et al. (2021) transition-regime correction of the free-molecular drag (physics.md
/// 1.5) for a parcel of velocity `vp` and temperature `tp` in a cell's gas at particle Knudsen
/// number `kn`: `C_Loth(Re, M, gamma, Tp/T) / C_FM(s, Tp/T)`, from the cell's mean velocity,
/// translational temperature, mean molecular mass and gamma = (5 + zeta)/(3 + zeta) (number-mean
/// rotational degrees of freedom), `M = |u - v_p| / sqrt(gamma k T/m)`, `s = M sqrt(gamma/2)`,
/// `Re = sqrt(pi gamma/2) M/Kn_p` (Loth's relation). Both coefficients grow as 1/M at small M
/// with a finite ratio: M is floored at 1e-3. A cell of fewer than two simulators (no
/// temperature) gives 1.
pub fn loth_ratio(cell: &GasCell, vp: &Vec3, tp: f64, kn: f64) -> f64 {
    let n = cell.velocity.len();
    if n < 2 || kn.is_nan() || kn <= 0.0 {
        return 1.0;
    }
    let (mut m_sum, mut mom, mut zeta) = (0.0, Vec3::zeros(), 0.0);
    for j in 0..n {
        let s = cell.species[j] as usize;
        let m = cell.species_mass[s];
        m_sum += m;
        mom += cell.velocity[j] * m;
        zeta += cell.species_zeta[s];
    }
    let u = mom / m_sum;
    let e: f64 = (0..n)
        .map(|j| {
            cell.species_mass[cell.species[j] as usize] * (cell.velocity[j] - u).norm_squared()
        })
        .sum();
    let t = e / (3.0 * (n as f64 - 1.0) * K_B);
    let m_mean = m_sum / n as f64;
    let zeta = zeta / n as f64;
    let gamma = (5.0 + zeta) / (3.0 + zeta);
    if t.is_nan() || t <= 0.0 {
        return 1.0;
    }
    let mach = ((u - vp).norm() / (gamma * K_B * t / m_mean).sqrt()).max(1e-3);
    let s = mach * (gamma / 2.0).sqrt();
    let re = reynolds_from_knudsen(kn, mach, gamma);
    loth_cd(re, mach, gamma, tp / t) / c_fm(s, tp / t)
}
