//! The fill of `dsmcInitialise` (the command is [`crate::apps::dsmc_initialise`]), as Debian's
//! dsmcInitialise fills the mesh (`DSMCCloud::initialise`): for every tet of every cell (the
//! tracker's decomposition) and every species of `numberDensities`, `n V / nEquivalentParticles`
//! particles (the fractional part inserted with that probability), uniformly in the tet,
//! Maxwellian at `temperature` drifting with `velocity`, internal energy in equilibrium;
//! `dsmcSigmaTcRMax` = sigma_T of the most abundant species times its most probable speed (Bird
//! 1994 pp. 222-223), and the NTC remainders uniform in [0, 1) as dsmcFoam starts them.

use super::models::{CellCollisionState, KB};
use super::particles::Particles;
use crate::config::gas::initialise::InitialiseDict;
use crate::config::gas::DsmcProperties;
use crate::foam::mesh_io::Vec3;
use crate::mesh::locate::Tet;
use crate::mesh::track::TrackMesh;
use crate::rng::{stream, Purpose};
use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;

/// A uniformly distributed point in the tet (a, b, c, d): OpenFOAM's `tetrahedron::randomPoint`
/// (Rocchini & Cignoni 2000, "Generating random points in a tetrahedron").
pub fn random_point_in_tet(
    a: &Vec3,
    b: &Vec3,
    c: &Vec3,
    d: &Vec3,
    rng: &mut crate::rng::Rng,
) -> Vec3 {
    let mut s: f64 = rng.gen();
    let mut t: f64 = rng.gen();
    let mut u: f64 = rng.gen();
    if s + t > 1.0 {
        s = 1.0 - s;
        t = 1.0 - t;
    }
    if t + u > 1.0 {
        let tmp = u;
        u = 1.0 - s - t;
        t = 1.0 - tmp;
    } else if s + t + u > 1.0 {
        let tmp = u;
        u = s + t + u - 1.0;
        s = 1.0 - t - tmp;
    }
    a * (1.0 - s - t - u) + b * s + c * t + d * u
}

/// The gas to put into one cell: number densities per species (m^-3, in insertion order), the
/// translational temperature of the velocities, the temperature of the internal energy
/// (rotational and vibrational) and the drift velocity.
#[derive(Clone, Debug, Default)]
pub struct CellState {
    pub densities: Vec<(usize, f64)>,
    pub temperature: f64,
    pub internal_temperature: f64,
    pub velocity: Vec3,
}

/// Fill the mesh; returns the particles and the per-cell collision state.
pub fn fill(
    mesh: &TrackMesh,
    props: &DsmcProperties,
    init: &InitialiseDict,
    seed: u64,
    step: u64,
) -> (Particles, Vec<CellCollisionState>) {
    let n_cells = mesh.n_cells();
    let p = fill_cells(mesh, props, seed, step, |_, st| {
        st.densities.clear();
        st.densities.extend_from_slice(&init.densities);
        st.temperature = init.temperature;
        st.internal_temperature = init.temperature;
        st.velocity = init.velocity;
    });
    // sigmaTcRMax: the most abundant species (first of equals, as findMax).
    let mut best = 0;
    for (k, &(_, n)) in init.densities.iter().enumerate() {
        if n > init.densities[best].1 {
            best = k;
        }
    }
    let sp = &props.species.species[init.densities[best].0];
    let sigma =
        std::f64::consts::PI * sp.d_ref * sp.d_ref * (2.0 * KB * init.temperature / sp.mass).sqrt();
    let coll = (0..n_cells)
        .map(|c| CellCollisionState {
            sigma_tc_r_max: sigma,
            remainder: stream(seed, step, Purpose::Initialise, (n_cells + c) as u64).gen(),
        })
        .collect();
    (p, coll)
}

/// The loop of [`fill`] with a per-cell state: `state(c, &mut st)` sets what cell `c` gets
/// (called once per cell, `st` reused). For every tet of the cell and every species,
/// `n V / nEquivalentParticles` particles (the fractional part with that probability), uniform in
/// the tet, Maxwellian at `st.temperature` drifting with `st.velocity`, internal energy in
/// equilibrium at `st.internal_temperature`; cell c draws from `stream(seed, step, Initialise, c)`.
pub fn fill_cells<F>(
    mesh: &TrackMesh,
    props: &DsmcProperties,
    seed: u64,
    step: u64,
    state: F,
) -> Particles
where
    F: Fn(usize, &mut CellState) + Sync,
{
    let n_cells = mesh.n_cells();
    let stride = props.species.vib_stride;
    const BLOCK: usize = 256;
    let blocks: Vec<Particles> = (0..n_cells.div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| {
            let mut out = Particles::new(stride);
            let mut vib = vec![0u16; stride];
            let mut st = CellState::default();
            for c in b * BLOCK..((b + 1) * BLOCK).min(n_cells) {
                state(c, &mut st);
                let mut rng = stream(seed, step, Purpose::Initialise, c as u64);
                let cc = mesh.geom.cell_centres[c];
                // Axisymmetric mode: each tet holds n V_rev(tet) / (Fn w_c) simulators, V_rev(tet)
                // = the cell's volume of revolution shared by the tets' y moments (exact:
                // int y dV = vol ybar), placed with a density proportional to y.
                let axi = mesh.axi.as_ref().map(|a| {
                    let mut moment = 0.0;
                    for &f in mesh.cells.get(c) {
                        let fc = mesh.geom.face_centres[f as usize];
                        let pts = mesh.mesh.faces.get(f as usize);
                        let n = pts.len();
                        for i in 0..n {
                            let pa = mesh.mesh.points[pts[i] as usize];
                            let pb = mesh.mesh.points[pts[(i + 1) % n] as usize];
                            let vol = ((fc - cc).cross(&(pa - cc))).dot(&(pb - cc)).abs() / 6.0;
                            moment += super::axisym::tet_y_moment(&cc, &fc, &pa, &pb, vol);
                        }
                    }
                    let scale = if moment > 0.0 {
                        a.cell_volumes[c] / moment
                    } else {
                        0.0
                    };
                    (scale, props.n_equivalent * mesh.radial_weight(c))
                });
                for &f in mesh.cells.get(c) {
                    let fc = mesh.geom.face_centres[f as usize];
                    let pts = mesh.mesh.faces.get(f as usize);
                    let n = pts.len();
                    for i in 0..n {
                        let pa = mesh.mesh.points[pts[i] as usize];
                        let pb = mesh.mesh.points[pts[(i + 1) % n] as usize];
                        let vol = ((fc - cc).cross(&(pa - cc))).dot(&(pb - cc)).abs() / 6.0;
                        let ymax = cc.y.max(fc.y).max(pa.y).max(pb.y);
                        let vol_rev = axi.map(|(scale, _)| {
                            scale * super::axisym::tet_y_moment(&cc, &fc, &pa, &pb, vol)
                        });
                        for &(s, nd) in &st.densities {
                            let sp = &props.species.species[s];
                            let required = match (axi, vol_rev) {
                                (Some((_, fw)), Some(vr)) => nd / fw * vr,
                                _ => nd / props.n_equivalent * vol,
                            };
                            let mut k = required.floor();
                            if required - k > rng.gen::<f64>() {
                                k += 1.0;
                            }
                            let sig = (KB * st.temperature / sp.mass).sqrt();
                            for _ in 0..k as u64 {
                                let x = loop {
                                    let x = random_point_in_tet(&cc, &fc, &pa, &pb, &mut rng);
                                    // Axisymmetric: keep with probability y / y_max(tet).
                                    if axi.is_none() || rng.gen::<f64>() * ymax < x.y {
                                        break x;
                                    }
                                };
                                let g: [f64; 3] = [
                                    StandardNormal.sample(&mut rng),
                                    StandardNormal.sample(&mut rng),
                                    StandardNormal.sample(&mut rng),
                                ];
                                let u = Vec3::new(g[0], g[1], g[2]) * sig + st.velocity;
                                let erot =
                                    sp.sample_rotational_energy(st.internal_temperature, &mut rng);
                                sp.sample_vibrational_levels(
                                    st.internal_temperature,
                                    &mut rng,
                                    &mut vib,
                                );
                                out.push(
                                    x,
                                    u,
                                    Tet {
                                        cell: c as u32,
                                        face: f,
                                        pt: i as u32,
                                    },
                                    s as u16,
                                    erot,
                                    &vib,
                                );
                            }
                        }
                    }
                }
            }
            out
        })
        .collect();
    let mut p = Particles::new(stride);
    p.reserve(blocks.iter().map(|b| b.len()).sum());
    for b in &blocks {
        p.append(b);
    }
    p
}
